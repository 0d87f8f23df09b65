//! Build tooling, run as `cargo xtask <command>` (alias in .cargo/config.toml).
//!
//! - `fmus`: build the FMU libraries in release mode and package `target/fmu/CE150.fmu`,
//!   `target/fmu/FISC.fmu` and `target/fmu/PID.fmu` (modelDescription.xml and documentation
//!   generated from the models' Rust declarations), and the bundled system
//!   `target/fmu/ce150-fisc.ssp`.
//! - `demo`: the README's main job: `fmus`, then the `step` scenario with the paper preset,
//!   writing CSV, plot and metrics under `out/`.
//! - `test`: the README's test command: formatting, clippy, every Rust test, then the
//!   cross-tool tests under `tests/` in a Python venv it creates (pinned FMPy and friends).
//! - `wheel`: `fmus`, then the Python package's wheel (`target/wheels/`) with the FMUs and
//!   systems inside.
//! - `bench`: the benchmark of issue 4 (orchestrator vs FMPy master vs ecos vs monolithic loop).
//! - `describe FMU_NAME`: print a generated modelDescription.xml (CE150, FISC or PID).
#![forbid(unsafe_code)]
#![allow(clippy::print_stdout, clippy::print_stderr)]

mod package;
mod python;
mod run;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("fmus") => package::fmus().map(|_| ()),
        Some("demo") => run::demo(&args[1..]),
        Some("test") => run::test(&args[1..]),
        Some("bench") => run::bench(&args[1..]),
        Some("wheel") => python::wheel(),
        Some("describe") => package::describe(args.get(1).map(String::as_str)),
        _ => Err(format!(
            "usage: cargo xtask <fmus | demo | test [--skip-python] | bench | wheel | describe {}>\n\
             got: {}",
            package::identifiers().join("|"),
            args.join(" ")
        )),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: error: {message}");
            ExitCode::FAILURE
        }
    }
}
