//! The README's commands: `demo` (main job), `test` (every test), `bench`.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{package, python};

/// The workspace root (xtask lives one level below it).
pub fn workspace_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().unwrap_or(manifest).to_path_buf()
}

/// Runs a command in the workspace root, echoing it; an unsuccessful exit is an error.
pub fn run(command: &mut Command) -> Result<(), String> {
    command.current_dir(workspace_root());
    let shown = format!("{command:?}").replace('"', "");
    println!("xtask: $ {shown}");
    let status = command
        .status()
        .map_err(|e| format!("cannot start {shown}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{shown} failed ({status})"))
    }
}

pub fn cargo(args: &[&str]) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    run(Command::new(cargo).args(args))
}

/// `cargo xtask demo`: package the FMUs, then fly the `step` scenario with the paper preset.
pub fn demo(extra: &[String]) -> Result<(), String> {
    package::fmus()?;
    let mut args: Vec<&str> = vec![
        "run",
        "--release",
        "--quiet",
        "-p",
        "orchestrator",
        "--",
        "scenario",
        "step",
        "--preset",
        "paper",
        "--output-file",
        "out/step.csv",
        "--plot",
        "out/step.png",
        "--metrics",
        "out/step.json",
    ];
    args.extend(extra.iter().map(String::as_str));
    std::fs::create_dir_all(workspace_root().join("out"))
        .map_err(|e| format!("creating out/: {e}"))?;
    cargo(&args)
}

/// `cargo xtask test`: everything CI runs.
pub fn test(options: &[String]) -> Result<(), String> {
    let skip_python = options.iter().any(|o| o == "--skip-python");
    cargo(&["fmt", "--all", "--", "--check"])?;
    cargo(&[
        "clippy",
        "--workspace",
        "--all-targets",
        "--release",
        "--",
        "-D",
        "warnings",
    ])?;
    let packaged = package::fmus()?;
    let venv = if skip_python {
        None
    } else {
        Some(python::ensure_venv()?)
    };
    let pythonfmu_dir = match &venv {
        Some(venv) => Some(python::build_pythonfmu_fmus(venv)?),
        None => None,
    };
    let mut command = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string()));
    command.args(["test", "--workspace", "--release"]);
    // The FMUs were just packaged: a test that needs them must not skip.
    command.env("ORCHESTRATOR_REQUIRE_FMUS", "1");
    // Property tests draw from one fixed seed here, so a CI run repeats the run that passed
    // (a plain `cargo test` explores new cases with proptest's random seed).
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        command.env("PROPTEST_RNG_SEED", "20261217");
    }
    if let Some(dir) = &pythonfmu_dir {
        command.env("ORCHESTRATOR_TEST_PYTHONFMU_DIR", dir);
    }
    if let Some(venv) = &venv {
        python::add_runtime_env(&mut command, venv);
    }
    run(&mut command)?;
    if let Some(venv) = &venv {
        let wheel = python::build_wheel(venv, &packaged)?;
        python::install_wheel(venv, &wheel)?;
        python::pytest(venv, pythonfmu_dir.as_deref(), &wheel)?;
    }
    Ok(())
}

/// `cargo xtask bench`: package the FMUs, build the release orchestrator and the monolithic
/// baseline (`orchestrator/study/examples/monolithic.rs`), then time every contender
/// (`tests/bench/bench.py`; `extra` is passed on, e.g. `--repeat 5`), then the sweep benchmark
/// (`tests/bench/sweep_bench.py`).
pub fn bench(extra: &[String]) -> Result<(), String> {
    let packaged = package::fmus()?;
    cargo(&["build", "--release", "-p", "orchestrator", "--bins"])?;
    cargo(&["build", "--release", "-p", "ce150-study", "--examples"])?;
    let venv = python::ensure_venv()?;
    python::install_wheel(&venv, &python::build_wheel(&venv, &packaged)?)?;
    let mut command = Command::new(venv.python());
    command.arg("tests/bench/bench.py").args(extra);
    python::add_runtime_env(&mut command, &venv);
    run(&mut command)?;
    // The sweep benchmark: sweeps/02 on 1 job, every core, Dask and an FMPy pool; the
    // 10,000-run Monte Carlo.
    let mut command = Command::new(venv.python());
    command.arg("tests/bench/sweep_bench.py");
    python::add_runtime_env(&mut command, &venv);
    run(&mut command)?;
    // Criterion: one master step against the monolithic loop, the sweep's per-run path.
    cargo(&["bench", "-p", "ce150-study", "--bench", "master_step"])
}
