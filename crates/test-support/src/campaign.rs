//! What the campaign tests share: the shipped campaign written for a test,
//! and campaign folders compared file for file.

use std::fs;
use std::path::{Path, PathBuf};

use super::path;

/// The shipped one-hour campaign with `runs` runs and its scenario found
/// from this checkout, `edit` applied to its text, written into `dir`.
pub fn campaign_in(dir: &Path, runs: u64, edit: impl Fn(String) -> String) -> PathBuf {
    let shipped = include_str!("../../../campaigns/taiji-closed-loop-hour.toml");
    let scenario = super::root().join("scenarios/taiji-closed-loop.toml");
    let text = shipped
        .replace("runs = 200", &format!("runs = {runs}"))
        .replace(
            "scenario = \"../scenarios/taiji-closed-loop.toml\"",
            &format!("scenario = {:?}", path(&scenario)),
        );
    let file = dir.join("campaign.toml");
    fs::write(&file, edit(text)).expect("campaign written");
    file
}

/// Each file of a campaign folder's `runs/` and its two summaries, by name.
pub fn folder_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = fs::read_dir(dir.join("runs"))
        .expect("runs/")
        .map(|e| {
            let p = e.expect("entry").path();
            let name = p.file_name().expect("name").to_string_lossy().into_owned();
            (format!("runs/{name}"), fs::read(&p).expect("run file"))
        })
        .collect();
    out.sort();
    for name in ["summary.csv", "campaign.json"] {
        out.push((name.to_owned(), fs::read(dir.join(name)).expect(name)));
    }
    out
}

/// That two campaign folders hold the same `runs` runs and summaries,
/// byte for byte; `what` names the comparison.
pub fn assert_same_folders(a: &Path, b: &Path, runs: usize, what: &str) {
    let (a, b) = (folder_files(a), folder_files(b));
    assert_eq!(a.len(), runs + 2, "{what}: {} files", a.len());
    assert_eq!(
        a.len(),
        b.len(),
        "{what}: {} and {} files",
        a.len(),
        b.len()
    );
    for ((name, x), (other, y)) in a.iter().zip(&b) {
        assert_eq!(name, other, "{what}");
        assert!(x == y, "{name} differs: {what}");
    }
}
