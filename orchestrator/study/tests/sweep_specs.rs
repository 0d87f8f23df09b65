//! The example specs in `sweeps/` parse, and the first in name order is a quick one (20 to 200
//! runs), as the README promises.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

use ce150_study::sweep::SweepSpec;

#[test]
fn every_example_spec_parses_and_the_first_is_quick() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../sweeps");
    let mut specs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    specs.sort();
    assert!(specs.len() >= 2, "{specs:?}");
    let runs: Vec<usize> = specs
        .iter()
        .map(|p| {
            SweepSpec::read(p)
                .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
                .runs()
        })
        .collect();
    assert!((20..=200).contains(&runs[0]), "{runs:?}");
    assert!(runs.contains(&1000), "the 1000-run Monte Carlo: {runs:?}");
}
