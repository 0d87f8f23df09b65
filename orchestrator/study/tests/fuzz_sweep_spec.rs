//! Property-based tests of the sweep spec reader on hostile input (issue 15 item 7): random
//! text, the shipped specs of `sweeps/` mutated (bytes flipped, cut short, fragments spliced in:
//! huge counts and numbers, infinities, tables repeated), and grids of random shapes. The reader
//! never panics; it returns an error naming the file, or a spec within the limits: at most
//! `MAX_RUNS` runs, counted exactly, finite numbers and laws whose draws are finite.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use ce150_study::sweep::SweepSpec;
use ce150_study::sweep::spec::{Law, MAX_RUNS};
use proptest::prelude::*;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sample(which: usize) -> String {
    let file = [
        "sweeps/01-quick-grid.toml",
        "sweeps/02-monte-carlo-plant.toml",
        "sweeps/03-design-grid-step-size.toml",
    ][which % 3];
    std::fs::read_to_string(workspace().join(file)).unwrap()
}

const FRAGMENTS: &[&str] = &[
    "samples = 1000000000000\n",
    "samples = 9223372036854775807\n",
    "seed = -1\n",
    "stop_time = 1e300\n",
    "stop_time = inf\n",
    "step_size = nan\n",
    "low = -1.7e308\nhigh = 1.7e308\n",
    "std_dev = 1e308\n",
    "[grid]\n",
    "[monte_carlo]\n",
    "\"plant.a1\" = [1.0, 2.0, 3.0]\n",
    "\"x\" = []\n",
    "[[grid]]\n",
    "= = =\n",
    "\"\\u0000\"",
    "'''",
    "\u{feff}",
];

/// Parses `text`; whatever is accepted is within the limits.
fn check(text: &str) {
    match SweepSpec::parse(text, Path::new("fuzz.toml")) {
        Ok(spec) => {
            let product = spec
                .grid
                .iter()
                .map(|axis| axis.values.len() as u128)
                .product::<u128>()
                * spec.samples() as u128;
            assert!(product <= MAX_RUNS as u128, "{product} runs accepted");
            assert_eq!(spec.runs() as u128, product);
            assert!(spec.runs() >= 1);
            for value in spec.grid.iter().flat_map(|axis| &axis.values) {
                assert!(value.is_finite());
            }
            for h in spec.stop_time.iter().chain(&spec.step_size) {
                assert!(h.is_finite() && *h > 0.0);
            }
            for variable in spec.monte_carlo.iter().flat_map(|mc| &mc.variables) {
                let (low, high) = variable.law.extremes();
                assert!(low.is_finite() && high.is_finite() && (high - low).is_finite());
                if let Law::Normal { std_dev, .. } = variable.law {
                    assert!(std_dev >= 0.0);
                }
            }
        }
        Err(e) => {
            assert!(e.0.contains("fuzz.toml"), "unlocated error: {}", e.0);
            assert!(!e.0.contains('\n'), "more than one line: {}", e.0);
        }
    }
}

fn mutate(text: &str, edits: &[(usize, u8, usize)]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(position, kind, amount) in edits {
        if bytes.is_empty() {
            break;
        }
        let at = position % bytes.len();
        match kind % 4 {
            0 => {
                let end = (at + amount % 64).min(bytes.len());
                bytes.drain(at..end);
            }
            1 => {
                let fragment = FRAGMENTS[amount % FRAGMENTS.len()].as_bytes();
                bytes.splice(at..at, fragment.iter().copied());
            }
            2 => bytes[at] ^= 1 << (amount % 8),
            _ => bytes.truncate(at),
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(text in "\\PC{0,400}") {
        check(&text);
    }

    #[test]
    fn mutated_shipped_specs_are_read_or_refused(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<usize>()), 1..8),
        which in 0usize..3,
    ) {
        check(&mutate(&sample(which), &edits));
    }

    /// Grids of random shapes (up to 13 axes of up to 299 values) with or without samples:
    /// accepted exactly when the product is at most `MAX_RUNS`.
    #[test]
    fn grids_of_any_shape_are_counted_exactly(
        lengths in proptest::collection::vec(1usize..300, 1..14),
        samples in proptest::option::of(1i64..2_000_000),
    ) {
        let mut text = "scenario = \"step\"\n[grid]\n".to_string();
        for (a, n) in lengths.iter().enumerate() {
            let values = (0..*n).map(|v| format!("{v}.5")).collect::<Vec<_>>().join(",");
            text.push_str(&format!("\"c.p{a}\" = [{values}]\n"));
        }
        if let Some(samples) = samples {
            text.push_str(&format!(
                "[monte_carlo]\nsamples = {samples}\nseed = 3\n[monte_carlo.vary.\"c.q\"]\n\
                 distribution = \"normal\"\nmean = 0.0\nstd_dev = 1.0\n"
            ));
        }
        let product = lengths.iter().map(|&n| n as u128).product::<u128>()
            * samples.unwrap_or(1) as u128;
        let parsed = SweepSpec::parse(&text, Path::new("fuzz.toml"));
        prop_assert_eq!(parsed.is_ok(), product <= MAX_RUNS as u128, "{} runs", product);
        check(&text);
    }
}

#[test]
fn the_shipped_specs_read() {
    for which in 0..3 {
        let spec = SweepSpec::parse(&sample(which), Path::new("fuzz.toml")).unwrap();
        assert!(spec.runs() >= 1);
    }
}
