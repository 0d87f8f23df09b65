//! Our FMI 3.0 system through the orchestrator (issue 17, "done when"): `orchestrator run
//! target/fmu/fmi3/ce150-fisc.ssp` with references from an input file gives the FMI 2.0
//! system's results, byte for byte, under Co-Simulation and under Model Exchange (Dormand-Prince:
//! the default BDF's Newton matrix comes from the FMI 2.0 FMUs' exact directional derivatives
//! but from differences for the FMI 3.0 ones, which do not provide them yet).
//! Skipped, saying why, without `cargo xtask fmus`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod support;

use std::path::Path;
use std::process::Command;

use support::{packaged, text};

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");

#[test]
fn the_fmi3_closed_loop_gives_the_fmi2_results_byte_for_byte() {
    let test = "the_fmi3_closed_loop_gives_the_fmi2_results_byte_for_byte";
    let (Some(fmi2), Some(fmi3)) = (
        packaged("ce150-fisc.ssp", test),
        packaged("fmi3/ce150-fisc.ssp", test),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let refs = dir.path().join("refs.csv");
    std::fs::write(
        &refs,
        "time,controller.psi_ref,controller.phi_ref\n0,0,0\n1,0.5,0.3\n5,0.5,0.3\n",
    )
    .unwrap();
    let run = |system: &Path, interface: &str, name: &str| {
        let out = dir.path().join(format!("{name}-{interface}.csv"));
        let solver: &[&str] = if interface == "me" {
            &["--solver", "dopri5"]
        } else {
            &[]
        };
        let output = Command::new(BINARY)
            .args([
                "run",
                text(system),
                "--interface-type",
                interface,
                "--stop-time",
                "5",
                "--input-file",
                text(&refs),
                "--output-file",
                text(&out),
            ])
            .args(solver)
            .output()
            .unwrap();
        assert!(
            output.status.success(),
            "{name} {interface}: {}",
            String::from_utf8_lossy(&output.stderr)
        );
        std::fs::read(&out).unwrap()
    };
    for interface in ["cs", "me"] {
        let (two, three) = (run(&fmi2, interface, "fmi2"), run(&fmi3, interface, "fmi3"));
        // The references move the helicopter: the run is not the trivial one at rest.
        let last = String::from_utf8_lossy(&two)
            .lines()
            .last()
            .unwrap()
            .to_owned();
        let x1: f64 = last.split(',').nth(1).unwrap().parse().unwrap();
        assert!(x1 > 0.1, "{interface}: plant.x[1] at the end: {last}");
        assert!(
            two == three,
            "{interface}: the FMI 3.0 system's results differ"
        );
    }
}
