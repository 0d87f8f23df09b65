//! Hostile input to the batch commands and the run outputs, as a user runs the binary (issue 15
//! item 7, the findings outside Model Exchange and the C ABI): sweep specs that are devices,
//! FIFOs or too large; run counts that overflow or exceed the maximum; stop times and laws that
//! cannot be run; a sweep whose every run fails; `--jobs` out of range in every command; an FMU
//! override for no component; a report folder with symbolic links; an SSP version this reader
//! does not implement; refused runs that must leave no output file.
//!
//! Each case ends in one line `orchestrator: error: ...` (or the documented exit code) within a
//! time limit: a case that hangs or grows is killed and fails. The cases that run a system need
//! the packaged FMUs (`cargo xtask fmus`); without them they print a note, unless
//! ORCHESTRATOR_REQUIRE_FMUS is set (as `cargo xtask test` does), then they fail.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");
const PREFIX: &str = "orchestrator: error: ";
/// Far more than any case needs; reaching it means the command hangs (or reads without end).
const TIME_LIMIT: Duration = Duration::from_secs(60);

fn packaged_dir(test: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu");
    let ready = [
        "CE150.fmu",
        "FISC.fmu",
        "PID.fmu",
        "ce150-fisc.ssp",
        "ce150-pid.ssp",
    ]
    .iter()
    .all(|f| dir.join(f).exists());
    if ready {
        return Some(dir);
    }
    if std::env::var_os("ORCHESTRATOR_REQUIRE_FMUS").is_some() {
        panic!("{test}: the packaged FMUs are missing in {}", dir.display());
    }
    println!("note: {test} skipped: run `cargo xtask fmus`");
    None
}

fn spawn(binary: &Path, args: &[&str], cwd: &Path) -> Child {
    // A binary this test process has just copied can be "busy" for a moment (another test
    // thread's fork holds its write descriptor until it execs): try again briefly.
    for _ in 0..100 {
        match Command::new(binary)
            .args(args)
            .current_dir(cwd)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
        {
            Err(e) if e.kind() == std::io::ErrorKind::ExecutableFileBusy => {
                std::thread::sleep(Duration::from_millis(20));
            }
            result => return result.expect("the orchestrator binary runs"),
        }
    }
    panic!("{} stayed busy for 2 s", binary.display());
}

/// Runs the binary in `cwd`; kills it and fails if it takes longer than [`TIME_LIMIT`].
fn run_in(binary: &Path, args: &[&str], cwd: &Path) -> Output {
    let mut child = spawn(binary, args, cwd);
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?}: no end within {TIME_LIMIT:?} (a hang, or reading without end)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn run(args: &[&str], cwd: &Path) -> Output {
    run_in(Path::new(BINARY), args, cwd)
}

/// Expects the one-line failure (exit code 1) and returns the message after the prefix.
fn refused(output: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{what}: panicked:\n{stderr}");
    assert_eq!(output.status.code(), Some(1), "{what}: stderr:\n{stderr}");
    let last = stderr.lines().last().unwrap_or_default();
    last.strip_prefix(PREFIX)
        .unwrap_or_else(|| panic!("{what}: {stderr}"))
        .to_string()
}

fn assert_mentions(message: &str, words: &[&str]) {
    for word in words {
        assert!(message.contains(word), "'{word}' not in: {message}");
    }
}

fn text(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The files in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const QUICK: &str = "scenario = \"step\"\ncontroller = \"fisc\"\nstop_time = 0.05\n\
                     [grid]\n\"controller.W_h\" = [0.5, 1.0]\n";

/// `axes` grid axes of `values` values each (every name is checked only after the count).
fn grid_spec(axes: usize, values: usize) -> String {
    let list = (0..values)
        .map(|v| format!("{v}.0"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut spec = "scenario = \"step\"\ncontroller = \"fisc\"\n[grid]\n".to_string();
    for a in 0..axes {
        spec.push_str(&format!("\"plant.p{a:02}\" = [{list}]\n"));
    }
    spec
}

// ---------------------------------------------------------------------------------------------
// The spec reader

/// `sweep /dev/zero` and `/dev/urandom` grew past 3 GB, a FIFO blocked for ever: the reader
/// opens only regular files, of at most 16 MiB.
#[cfg(unix)]
#[test]
fn a_spec_that_is_a_device_a_fifo_or_too_large_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for device in ["/dev/zero", "/dev/urandom"] {
        let message = refused(&run(&["sweep", device], dir.path()), device);
        assert_mentions(
            &message,
            &[device, "character device", "only regular files"],
        );
    }
    let fifo = dir.path().join("spec.toml");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let message = refused(&run(&["sweep", "spec.toml"], dir.path()), "FIFO");
    assert_mentions(&message, &["spec.toml", "FIFO", "only regular files"]);
    std::fs::remove_file(&fifo).unwrap();
    let large = dir.path().join("large.toml");
    std::fs::File::create(&large)
        .unwrap()
        .set_len((16 << 20) + 1)
        .unwrap();
    let message = refused(&run(&["sweep", "large.toml"], dir.path()), "large spec");
    assert_mentions(&message, &["large.toml", "larger than 16 MiB"]);
    assert_eq!(listing(dir.path()), ["large.toml"], "nothing written");
}

// ---------------------------------------------------------------------------------------------
// Run counts, stop times, laws

/// 16 axes of 16 values reported "0 runs" (the product wrapped), 8 axes of 1000 became 2e18
/// runs, 10^12 samples were accepted: refused, before the system is opened.
#[test]
fn run_counts_beyond_the_maximum_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let samples = format!(
        "{QUICK}[monte_carlo]\nsamples = 1000000000000\nseed = 1\n\
         [monte_carlo.vary.\"plant.a1\"]\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 1.0\n"
    );
    for (name, spec, words) in [
        (
            "16x16.toml",
            grid_spec(16, 16),
            vec!["more than 1000000 runs", "16 x 16 x 16"],
        ),
        (
            "8x1000.toml",
            grid_spec(8, 1000),
            vec!["more than 1000000 runs", "1000 x 1000"],
        ),
        (
            "samples.toml",
            samples,
            vec!["monte_carlo.samples", "1000000000000", "at most 1000000"],
        ),
    ] {
        std::fs::write(dir.path().join(name), spec).unwrap();
        let message = refused(&run(&["sweep", name], dir.path()), name);
        assert_mentions(&message, &words);
        assert!(!dir.path().join("runs.csv").exists(), "{name}: a table");
    }
}

/// `stop_time = 1e300` made every row `failed` (exit 0); uniform bounds of -1.7e308/1.7e308
/// made the sampler draw inf (every row `failed`, exit 0). Both are refused with the key.
#[test]
fn a_stop_time_or_a_law_that_cannot_be_run_is_refused() {
    let Some(fmus) = packaged_dir("a_stop_time_or_a_law_that_cannot_be_run") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let far = QUICK.replace("stop_time = 0.05", "stop_time = 1e300");
    std::fs::write(d.join("far.toml"), far).unwrap();
    let args = ["sweep", "far.toml", "--system-dir", text(&fmus)];
    let message = refused(&run(&args, d), "stop_time 1e300");
    assert_mentions(&message, &["far.toml: stop_time:", "1e300", "too many"]);
    assert!(message.len() < 300, "{message}");
    let wide = format!(
        "{QUICK}[monte_carlo]\nsamples = 2\nseed = 1\n[monte_carlo.vary.\"plant.a1\"]\n\
         distribution = \"uniform\"\nlow = -1.7e308\nhigh = 1.7e308\n"
    );
    std::fs::write(d.join("wide.toml"), wide).unwrap();
    let args = ["sweep", "wide.toml", "--system-dir", text(&fmus)];
    let message = refused(&run(&args, d), "uniform -1.7e308..1.7e308");
    assert_mentions(
        &message,
        &[
            "monte_carlo.vary.\"plant.a1\"",
            "not be finite",
            "high - low",
        ],
    );
    // A relative law whose value overflows with its nominal (a1 set to 1e10 for every run).
    let relative = format!(
        "{QUICK}[set]\n\"plant.a1\" = 1e10\n[monte_carlo]\nsamples = 2\nseed = 1\n\
         [monte_carlo.vary.\"plant.a1\"]\ndistribution = \"uniform\"\nlow = 0.0\n\
         high = 1e300\nrelative = true\n"
    );
    std::fs::write(d.join("relative.toml"), relative).unwrap();
    let args = ["sweep", "relative.toml", "--system-dir", text(&fmus)];
    let message = refused(&run(&args, d), "relative overflow");
    assert_mentions(
        &message,
        &["monte_carlo.vary.\"plant.a1\"", "not a finite number"],
    );
    assert_eq!(listing(d), ["far.toml", "relative.toml", "wide.toml"]);
}

/// A sweep whose every run fails exits 1 with the first failure (the table, which says why for
/// each run, is kept); one failed run among good ones is a row, exit 0.
#[test]
fn a_sweep_whose_every_run_fails_exits_non_zero() {
    let Some(fmus) = packaged_dir("a_sweep_whose_every_run_fails") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // A plant rate of 1e300 rad/s: the FISC refuses the step that would make its state inf.
    let failing = "scenario = \"step\"\ncontroller = \"fisc\"\nstop_time = 0.05\n\
                   [grid]\n\"plant.x[2]\" = [1e300, 1e301]\n";
    std::fs::write(d.join("fail.toml"), failing).unwrap();
    let args = ["sweep", "fail.toml", "--system-dir", text(&fmus), "-q"];
    let message = refused(&run(&args, d), "every run fails");
    assert_mentions(
        &message,
        &["every run failed (2 of 2", "runs.csv", "run 0:"],
    );
    let table = std::fs::read_to_string(d.join("runs.csv")).unwrap();
    assert_eq!(table.lines().count(), 3, "{table}");
    assert_eq!(table.matches(",failed,").count(), 2, "{table}");
    let mixed = failing.replace("[1e300, 1e301]", "[0.0, 1e300]");
    std::fs::write(d.join("mixed.toml"), mixed).unwrap();
    let args = ["sweep", "mixed.toml", "--system-dir", text(&fmus), "-q"];
    let output = run(&args, d);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

// ---------------------------------------------------------------------------------------------
// --jobs, --fmu

/// `--jobs` is capped and 0 refused the same way in `sweep` and `report` (`sweep --jobs 100000`
/// started threads without bound; `report --jobs 0` ran while `sweep` refused it).
#[test]
fn jobs_out_of_range_are_refused_by_every_command() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("quick.toml"), QUICK).unwrap();
    for command in [
        &["sweep", "quick.toml"][..],
        &["report", "--output-dir", "report"][..],
    ] {
        for (jobs, words) in [
            ("0", &["--jobs 0: at least 1 worker thread"][..]),
            (
                "100000",
                &["--jobs 100000: at most 1024 worker threads"][..],
            ),
        ] {
            let mut args = command.to_vec();
            args.extend(["--jobs", jobs]);
            let message = refused(&run(&args, d), &format!("{command:?} --jobs {jobs}"));
            assert_mentions(&message, words);
        }
    }
    assert_eq!(listing(d), ["quick.toml"], "nothing written");
}

/// `sweep --fmu nocomp=x` ignored the unknown component (exit 0); `run` and `scenario` did too.
#[test]
fn an_fmu_for_an_unknown_component_is_refused() {
    let Some(fmus) = packaged_dir("an_fmu_for_an_unknown_component") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("quick.toml"), QUICK).unwrap();
    let ssp = fmus.join("ce150-fisc.ssp");
    let system_dir = text(&fmus);
    for args in [
        vec![
            "sweep",
            "quick.toml",
            "--system-dir",
            system_dir,
            "--fmu",
            "nocomp=x",
        ],
        vec![
            "run",
            text(&ssp),
            "--stop-time",
            "0.01",
            "--fmu",
            "nocomp=x",
        ],
        vec![
            "scenario",
            "step",
            "--system-dir",
            system_dir,
            "--stop-time",
            "0.01",
            "--fmu",
            "nocomp=x",
        ],
    ] {
        let message = refused(&run(&args, d), args[0]);
        assert_mentions(
            &message,
            &["'nocomp'", "does not have", "plant, controller"],
        );
    }
    assert_eq!(listing(d), ["quick.toml"], "nothing written");
}

// ---------------------------------------------------------------------------------------------
// SSP version, output files of refused runs

/// An .ssd with `version="7.3"` ran (exit 0): refused, naming the attribute.
#[test]
fn an_unsupported_ssp_version_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let ssd = Path::new(env!("CARGO_MANIFEST_DIR")).join("../systems/ce150-fisc.ssd");
    let text_73 = std::fs::read_to_string(ssd).unwrap().replace(
        "version=\"1.0\" name=\"ce150_fisc\"",
        "version=\"7.3\" name=\"ce150_fisc\"",
    );
    assert!(text_73.contains("version=\"7.3\""));
    std::fs::write(dir.path().join("v73.ssd"), text_73).unwrap();
    let message = refused(
        &run(&["run", "v73.ssd", "--output-file", "out.csv"], dir.path()),
        "version 7.3",
    );
    assert_mentions(&message, &["v73.ssd:", "version=\"7.3\"", "SSP 1.0"]);
    assert_eq!(listing(dir.path()), ["v73.ssd"]);
}

/// 46 refused runs left an empty `out.csv` behind: the output file is created by the run's
/// first row, so a run refused before (at the recording, the time grid, a start value the FMU
/// refuses) leaves none, and an existing file is left as it was.
#[test]
fn a_refused_run_leaves_no_output_file() {
    let Some(fmus) = packaged_dir("a_refused_run_leaves_no_output_file") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ssp = fmus.join("ce150-fisc.ssp");
    let ssp = text(&ssp);
    let ce150 = fmus.join("CE150.fmu");
    let ce150 = text(&ce150);
    let cases: [&[&str]; 7] = [
        &["run", ssp, "--output-variables", "nothing"],
        &["run", ssp, "--stop-time", "1e300"],
        &["run", ssp, "--start-value", "controller.gamma_h=-1"],
        &[
            "scenario",
            "step",
            "--system",
            ssp,
            "--output-variables",
            "nothing",
        ],
        &[
            "scenario",
            "step",
            "--system",
            ssp,
            "--start-value",
            "controller.gamma_h=-1",
        ],
        &["simulate", ce150, "--output-variables", "nothing"],
        &[
            "simulate",
            ce150,
            "--stop-time",
            "1e300",
            "--output-interval",
            "1e-3",
        ],
    ];
    for case in cases {
        let mut args = case.to_vec();
        args.extend(["--output-file", "out/new.csv", "-q"]);
        refused(&run(&args, d), &format!("{case:?}"));
        assert_eq!(listing(d), Vec::<String>::new(), "{case:?} left a file");
    }
    // An existing file is not truncated by a refused run.
    std::fs::write(d.join("old.csv"), "time\n0\n").unwrap();
    for case in cases {
        let mut args = case.to_vec();
        args.extend(["--output-file", "old.csv", "-q"]);
        refused(&run(&args, d), &format!("{case:?}"));
        assert_eq!(
            std::fs::read_to_string(d.join("old.csv")).unwrap(),
            "time\n0\n"
        );
    }
    // The accepted run writes it.
    let args = [
        "run",
        ssp,
        "--stop-time",
        "0.01",
        "--output-file",
        "old.csv",
        "-q",
    ];
    assert!(run(&args, d).status.success());
    assert_eq!(
        std::fs::read_to_string(d.join("old.csv"))
            .unwrap()
            .lines()
            .count(),
        12
    );
}

// ---------------------------------------------------------------------------------------------
// The report: symbolic links, exit codes

/// `report --output-dir DIR` with `DIR/index.html` a symbolic link overwrote the link's target.
/// No file of the report is written through a link: `index.html`, `metrics.json` and `figures/`
/// are refused before the work, and a figure file at the moment it is written.
#[cfg(unix)]
#[test]
fn the_report_never_writes_through_a_symbolic_link() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let target = d.join("precious.txt");
    std::fs::write(&target, "keep me").unwrap();
    for name in ["index.html", "metrics.json", "figures"] {
        let out = d.join(format!("out-{name}"));
        std::fs::create_dir(&out).unwrap();
        std::os::unix::fs::symlink(&target, out.join(name)).unwrap();
        let args = ["report", "--output-dir", text(&out), "--jobs", "1"];
        let message = refused(&run(&args, d), name);
        assert_mentions(
            &message,
            &[name, "is a symbolic link", "not written through"],
        );
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
    }
}

/// The report of the PID's system alone (10 runs), from a binary copied next to its files:
/// the paper preset diverges on `track-square`; by default that is a finding (exit 0, on the
/// page and in metrics.json), with `--fail-on-divergence` exit code 3. A figure file that is a
/// symbolic link is not written through (the run that owns it is a failure, exit 1).
#[cfg(unix)]
#[test]
fn the_report_exits_3_on_divergence_only_when_asked_and_never_follows_a_figure_link() {
    let Some(fmus) = packaged_dir("the_report_exits_3_on_divergence_only_when_asked") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let binary = d.join("orchestrator");
    std::fs::copy(BINARY, &binary).unwrap();
    for file in ["CE150.fmu", "PID.fmu", "ce150-pid.ssp"] {
        std::fs::copy(fmus.join(file), d.join(file)).unwrap();
    }
    let output = run_in(
        &binary,
        &["report", "--output-dir", "out", "--fail-on-divergence"],
        d,
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(3), "{stderr}");
    assert!(
        stderr.contains("track-square pid paper diverged") && stderr.contains("exit code 3"),
        "{stderr}"
    );
    let html = std::fs::read_to_string(d.join("out/index.html")).unwrap();
    assert!(
        html.contains("Diverged runs: track-square pid paper"),
        "diverged runs listed"
    );
    assert_eq!(html.matches("<details>").count(), 10);
    let metrics = std::fs::read_to_string(d.join("out/metrics.json")).unwrap();
    assert!(metrics.contains("\"diverged\": true"), "{metrics}");

    // A figure of the report is a link now.
    let figure = d.join("out/figures/step-pid-paper.png");
    assert!(figure.is_file(), "{:?}", listing(&d.join("out/figures")));
    let target = d.join("precious.png");
    std::fs::write(&target, "keep me").unwrap();
    std::fs::remove_file(&figure).unwrap();
    std::os::unix::fs::symlink(&target, &figure).unwrap();
    let output = run_in(&binary, &["report", "--output-dir", "out", "-q"], d);
    let message = refused(&output, "a figure link");
    assert_mentions(&message, &["step-pid-paper.png is a symbolic link"]);
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep me");
}
