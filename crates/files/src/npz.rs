//! `.npz` archives of f64, complex and text arrays, as `numpy.savez` writes them:
//! an uncompressed zip of `.npy` files, one per named array, read back by
//! `numpy.load` (text as numpy's fixed-width unicode, `<U`, no pickles).
//! Shared by every command that writes arrays.

use std::io::{self, Seek, Write};

use nalgebra::Complex;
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

/// The number of entries of `shape`, which must be `len`.
fn check_shape(name: &str, shape: &[u64], len: usize) -> io::Result<u64> {
    let count: u64 = shape.iter().product();
    if usize::try_from(count).ok() == Some(len) {
        Ok(count)
    } else {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("array `{name}` has {len} values for shape {shape:?}"),
        ))
    }
}

/// One named complex array (numpy's `complex128`): C order, `data.len()`
/// the product of `shape`.
pub struct ComplexArray<'a> {
    pub name: &'a str,
    pub shape: &'a [u64],
    pub data: &'a [Complex<f64>],
}

/// One named text array: C order, `values.len()` the product of `shape`
/// (`&[]` for a single string).
pub struct Text<'a> {
    pub name: &'a str,
    pub shape: &'a [u64],
    pub values: &'a [String],
}

/// The `.npy` header of an array of numpy type `descr` and `shape`,
/// padded so that the data starts 64-aligned.
fn npy_header(descr: &str, shape: &[u64]) -> io::Result<Vec<u8>> {
    let shape = match shape {
        [] => "()".to_owned(),
        [n] => format!("({n},)"),
        dims => format!(
            "({})",
            dims.iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    // Magic (6), version (2), header length (2): the data starts 64-aligned.
    let total = (10 + header.len() + 1).next_multiple_of(64);
    header.push_str(&" ".repeat(total - 10 - header.len() - 1));
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    let header_len = u16::try_from(header.len()).map_err(io::Error::other)?;
    out.extend_from_slice(&header_len.to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    Ok(out)
}

/// The `.npy` bytes of a complex array: `<c16`, real and imaginary parts
/// interleaved.
fn complex_npy(array: &ComplexArray<'_>) -> io::Result<Vec<u8>> {
    check_shape(array.name, array.shape, array.data.len())?;
    let mut out = npy_header("<c16", array.shape)?;
    for v in array.data {
        out.extend_from_slice(&v.re.to_le_bytes());
        out.extend_from_slice(&v.im.to_le_bytes());
    }
    Ok(out)
}

/// The `.npy` bytes of a text array: numpy's `<U{width}`, UTF-32LE code
/// points padded with zeros to the longest string.
fn text_npy(text: &Text<'_>) -> io::Result<Vec<u8>> {
    check_shape(text.name, text.shape, text.values.len())?;
    let width = text
        .values
        .iter()
        .map(|v| v.chars().count())
        .max()
        .unwrap_or(0)
        .max(1);
    let mut out = npy_header(&format!("<U{width}"), text.shape)?;
    for value in text.values {
        let mut chars = value.chars().map(u32::from).collect::<Vec<_>>();
        chars.resize(width, 0);
        out.extend(chars.iter().flat_map(|c| c.to_le_bytes()));
    }
    Ok(out)
}

/// Writes `arrays` and `texts` as an `.npz` archive to `out`.
pub fn write<W: Write + Seek>(out: W, arrays: &[Array<'_>], texts: &[Text<'_>]) -> io::Result<W> {
    write_with_complex(out, arrays, &[], texts)
}

/// Writes `arrays`, `complex` and `texts` as an `.npz` archive to `out`.
pub fn write_with_complex<W: Write + Seek>(
    out: W,
    arrays: &[Array<'_>],
    complex: &[ComplexArray<'_>],
    texts: &[Text<'_>],
) -> io::Result<W> {
    let mut zip = ZipWriter::new(out);
    for array in arrays {
        let count = check_shape(array.name, array.shape, array.data.len())?;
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
    let encoded = complex
        .iter()
        .map(|c| (c.name, complex_npy(c)))
        .chain(texts.iter().map(|t| (t.name, text_npy(t))));
    for (name, bytes) in encoded {
        let bytes = bytes?;
        let options = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);
        zip.start_file(format!("{name}.npy"), options)
            .map_err(io::Error::other)?;
        zip.write_all(&bytes)?;
    }
    zip.finish().map_err(io::Error::other)
}
