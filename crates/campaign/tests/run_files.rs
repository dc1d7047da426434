//! Rule 3 (nothing lost, nothing silently wrong in a folder): every run
//! file a campaign writes is read back by the campaign's own reader,
//! whatever its numbers: a drawn infinity or NaN (a lognormal's overflow)
//! round-trips through `runs/NNNNNN.json`, so the summary, `--resume`
//! (the pending runs) and `merge` take the folder.
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    reason = "a test fails by panicking"
)]

use std::fs;
use std::path::Path;

use dfacs_campaign::{AxisMetric, CampaignFolder, CampaignRun, Identity, Metrics, merge};

fn identity() -> Identity {
    serde_json::from_value(serde_json::json!({
        "name": "non-finite",
        "campaign_sha256": "c",
        "scenario_sha256": "s",
        "runs": 2,
        "dispersions": [
            {"target": "params.m_S", "unit": "kg", "entries": ["params.m_S"]},
            {"target": "initial.r_M1", "unit": "m",
             "entries": ["initial.r_M1[0]", "initial.r_M1[1]", "initial.r_M1[2]"]},
        ],
        "requirement": {"band": [1e-4, 3e-2], "test_masses": [1], "axes": ["x"]},
        "program_version": "",
        "model_derive_sha256": "",
    }))
    .expect("an identity")
}

/// Run 0 failed on an infinite draw; run 1 finished, with a NaN pole
/// modulus and an infinite saturation share among its metrics.
fn runs() -> [CampaignRun; 2] {
    let failed = CampaignRun {
        index: 0,
        values: vec![vec![f64::INFINITY], vec![f64::NEG_INFINITY, f64::NAN, 1e-6]],
        error: Some("params.m_S: must be finite".to_owned()),
        metrics: None,
    };
    let finished = CampaignRun {
        index: 1,
        values: vec![vec![400.0], vec![0.0, 1e-6, -1e-6]],
        error: None,
        metrics: Some(Metrics {
            excursion: vec![[1e-6, 0.0, 0.0]],
            gap_share: vec![[1e-3, 0.0, 0.0]],
            axes: vec![AxisMetric {
                test_mass: 1,
                axis: 0,
                worst_ratio: 0.5,
                worst_at_hz: 1e-2,
                pass: true,
                frequency: vec![2e-3, 1e-2],
                asd: vec![1e-15, 2e-15],
            }],
            saturation: vec![("F_T_1".to_owned(), f64::INFINITY)],
            effort: vec![f64::NAN],
            loop_largest_modulus: Some(f64::NAN),
            requirement_met: true,
            pass: true,
        }),
    };
    [failed, finished]
}

/// Two runs the same, bit for bit in their values (NaN equal to NaN), and
/// in their metrics as the file writes them.
fn assert_same_run(got: &CampaignRun, want: &CampaignRun) {
    let bits = |r: &CampaignRun| -> Vec<Vec<u64>> {
        r.values
            .iter()
            .map(|v| v.iter().map(|x| x.to_bits()).collect())
            .collect()
    };
    assert_eq!(bits(got), bits(want), "run {}", want.index);
    let text = |r: &CampaignRun| serde_json::to_string(&r.metrics).expect("JSON");
    assert_eq!(text(got), text(want), "run {}", want.index);
    assert_eq!((got.index, &got.error), (want.index, &want.error));
}

fn run_file(dir: &Path, index: u64) -> String {
    fs::read_to_string(dir.join(format!("runs/{index:06}.json"))).expect("a run file")
}

#[test]
fn a_run_file_with_non_finite_values_is_read_back_by_summary_resume_and_merge() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("campaign");
    let folder = CampaignFolder::open(&dir, identity(), false).expect("a new folder");
    let runs = runs();
    for run in &runs {
        folder.record(run).expect("recorded");
    }
    assert!(
        run_file(&dir, 0).contains("\"inf\""),
        "{}",
        run_file(&dir, 0)
    );
    let read = folder.finished().expect("the runs read back");
    for run in &runs {
        assert_same_run(&read[&run.index], run);
    }
    let brief = folder.summarise().expect("summarised");
    assert!(brief.contains("1 of 2 runs pass"), "{brief}");
    drop(folder);

    // --resume: both runs are in, none is flown again.
    let resumed = CampaignFolder::open(&dir, identity(), true).expect("resumed");
    assert!(resumed.pending().is_empty(), "{:?}", resumed.pending());
    drop(resumed);

    let merged = tmp.path().join("merged");
    merge(std::slice::from_ref(&dir), &merged).expect("merged");
    for index in 0..2 {
        assert_eq!(run_file(&merged, index), run_file(&dir, index));
    }
}

/// A run file an earlier version wrote, with `null` for a non-finite
/// value, is read back with NaN there (its sign is lost).
#[test]
fn a_null_written_by_an_earlier_version_reads_as_nan() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("campaign");
    let folder = CampaignFolder::open(&dir, identity(), false).expect("a new folder");
    fs::write(
        dir.join("runs/000000.json"),
        r#"{"index": 0, "values": [[null], [null, 1.0, 2.0]], "error": "overflow", "metrics": null}"#,
    )
    .expect("written");
    let read = folder.finished().expect("read back");
    assert!(read[&0].values[0][0].is_nan() && read[&0].values[1][2] == 2.0);
    assert_eq!(folder.pending(), [1]);
}
