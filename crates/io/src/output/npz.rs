//! `.npz` archives of f64 arrays, as `numpy.savez` writes them: an
//! uncompressed zip of `.npy` files, one per named array, read back by
//! `numpy.load`. Shared by every command that writes arrays.

use std::io::{self, Seek, Write};

use npyz::WriterBuilder;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// One named array: C order (row-major), `data.len()` the product of `shape`.
pub struct Array<'a> {
    /// The key in the archive (`numpy.load(f)[name]`).
    pub name: &'a str,
    pub shape: &'a [u64],
    pub data: &'a [f64],
}

/// Writes `arrays` as an `.npz` archive to `out`.
pub fn write<W: Write + Seek>(out: W, arrays: &[Array<'_>]) -> io::Result<W> {
    let mut zip = ZipWriter::new(out);
    for array in arrays {
        let count: u64 = array.shape.iter().product();
        if usize::try_from(count).ok() != Some(array.data.len()) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "array `{}` has {} values for shape {:?}",
                    array.name,
                    array.data.len(),
                    array.shape
                ),
            ));
        }
        // Zip64 only where an entry needs it (4 GiB and more).
        let bytes = count.saturating_mul(8);
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Stored)
            .large_file(bytes >= u64::from(u32::MAX));
        zip.start_file(format!("{}.npy", array.name), options)
            .map_err(io::Error::other)?;
        let mut npy = npyz::WriteOptions::<f64>::new()
            .default_dtype()
            .shape(array.shape)
            .writer(&mut zip)
            .begin_nd()?;
        npy.extend(array.data.iter().copied())?;
        npy.finish()?;
    }
    zip.finish().map_err(io::Error::other)
}
