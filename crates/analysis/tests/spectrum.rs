//! Welch spectra agree with `scipy.signal.welch` on the same samples
//! (periodic Hann, half overlap, constant detrend, density scaling).
#![allow(
    clippy::expect_used,
    reason = "a test fails by panicking, with what broke"
)]

use dfacs_test_support as common;

use dfacs_analysis::spectrum::welch;
use rand::{Rng, SeedableRng};

#[test]
fn welch_matches_scipy() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    // Coloured, with a mean and a line: everything the estimate treats.
    let mut previous = 0.0;
    let x: Vec<f64> = (0..5000)
        .map(|k| {
            previous = 0.9 * previous + rng.sample::<f64, _>(rand_distr::StandardNormal);
            3.0 + previous + (0.37 * f64::from(k)).sin()
        })
        .collect();
    let (fs, segment) = (4.0, 512);
    let ours = welch(&x, fs, segment).expect("a spectrum");
    let script = r#"
import json, sys
import numpy as np
from scipy.signal import welch
x = np.array(json.load(sys.stdin))
f, p = welch(x, fs=4.0, window="hann", nperseg=512, noverlap=256, detrend="constant", scaling="density")
print(json.dumps({"f": f.tolist(), "asd": np.sqrt(p).tolist()}))
"#;
    let input = serde_json::to_string(&x).expect("json");
    let out = common::python(script, &input);
    let scipy: serde_json::Value = serde_json::from_slice(&out).expect("json");
    let as_vec =
        |v: &serde_json::Value| -> Vec<f64> { serde_json::from_value(v.clone()).expect("numbers") };
    let (f, asd) = (as_vec(&scipy["f"]), as_vec(&scipy["asd"]));
    assert_eq!(f.len(), ours.frequency.len());
    assert_eq!(ours.segments, (5000 - 512) / 256 + 1);
    let mut worst = 0.0f64;
    for ((fo, ao), (fs_, as_)) in ours.frequency.iter().zip(&ours.asd).zip(f.iter().zip(&asd)) {
        assert!((fo - fs_).abs() <= 1e-15 * fs_.max(1.0), "{fo} vs {fs_}");
        worst = worst.max((ao - as_).abs() / as_);
    }
    println!("largest relative ASD difference {worst:e}");
    // Both sum the same products in different orders (FFT algorithms).
    assert!(worst < 1e-10, "{worst:e}");
}
