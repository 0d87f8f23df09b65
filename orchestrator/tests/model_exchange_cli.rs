//! Model Exchange from the command line (issue 15 items 5 and 7, issue 18 item 4): the output
//! selection exactly as under Co-Simulation, results streamed on the memory bound (a run of 10^12
//! output points starts at once and streams until it is stopped), the fixed-step solvers' step
//! limits, and non-finite states refused naming the state and the time. Each child runs with
//! `TMPDIR` pointed at a fresh directory, which must be empty again when it ends.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod support;

use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use support::{packaged, reference_fmu, text};

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");
/// Far more than any of these commands needs; reaching it means the command hangs.
const TIME_LIMIT: Duration = Duration::from_secs(60);

/// Runs the binary with `TMPDIR` set to a fresh directory (checked empty afterwards).
fn run(args: &[&str]) -> Output {
    let tmp = tempfile::tempdir().unwrap();
    let child = spawn(args, tmp.path());
    let output = wait(child, &format!("{args:?}"));
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "{args:?} left {left:?} behind");
    output
}

fn spawn(args: &[&str], tmp: &Path) -> Child {
    Command::new(BINARY)
        .args(args)
        .env("TMPDIR", tmp)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn wait(mut child: Child, what: &str) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: did not finish within {TIME_LIMIT:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The one `orchestrator: error: ` line of a refused command (exit 1).
fn refused(args: &[&str]) -> String {
    let output = run(args);
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{args:?}: {message}");
    assert_eq!(message.lines().count(), 1, "{args:?}: {message}");
    assert!(message.starts_with("orchestrator: error: "), "{message}");
    message
}

/// `--output-variables` under `--interface-type me` selects the columns Co-Simulation selects,
/// in the same order, for `simulate` and `run`; a name that is no variable, or a pattern that
/// matches nothing, is refused with the same message.
#[test]
fn model_exchange_output_variables_are_those_of_co_simulation() {
    let test = "model_exchange_output_variables_are_those_of_co_simulation";
    let (Some(ce150), Some(ssp)) = (
        packaged("CE150.fmu", test),
        packaged("ce150-fisc.ssp", test),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let header = |args: &[&str], csv: &Path| {
        let output = run(args);
        assert!(output.status.success(), "{args:?}: {}", stderr(&output));
        let content = std::fs::read_to_string(csv).unwrap();
        assert!(content.lines().count() > 2, "{content}");
        content.lines().next().unwrap().to_owned()
    };
    let selections: [&[&str]; 3] = [&["x[*]", "psi"], &["phi", "x[1]", "x[?]"], &["*"]];
    for selection in selections {
        let mut headers = Vec::new();
        for mode in ["cs", "me"] {
            let csv = dir.path().join(format!("{mode}.csv"));
            let mut args = vec![
                "simulate",
                text(&ce150),
                "--stop-time",
                "0.1",
                "--interface-type",
                mode,
                "--output-file",
                text(&csv),
                "--output-variables",
            ];
            args.extend_from_slice(selection);
            headers.push(header(&args, &csv));
        }
        assert_eq!(headers[0], headers[1], "{selection:?}");
    }
    let mut headers = Vec::new();
    for mode in ["cs", "me"] {
        let csv = dir.path().join(format!("run-{mode}.csv"));
        let args = [
            "run",
            text(&ssp),
            "--stop-time",
            "0.1",
            "--step-size",
            "0.01",
            "--interface-type",
            mode,
            "--output-file",
            text(&csv),
            "--output-variables",
            "plant.x[?]",
            "controller.u1",
        ];
        headers.push(header(&args, &csv));
    }
    assert_eq!(headers[0], headers[1]);
    assert_eq!(headers[0].split(',').count(), 11);
    for bad in ["nope", "zz*"] {
        let mut messages = Vec::new();
        for mode in ["cs", "me"] {
            let csv = dir.path().join("bad.csv");
            messages.push(refused(&[
                "simulate",
                text(&ce150),
                "--interface-type",
                mode,
                "--output-file",
                text(&csv),
                "--output-variables",
                bad,
            ]));
        }
        assert_eq!(messages[0], messages[1], "{bad}");
        assert!(messages[0].contains(bad), "{}", messages[0]);
    }
}

/// `simulate CE150.fmu --interface-type me --stop-time 1e9 --output-interval 1e-3` (10^12
/// output points) starts at once and streams its rows (the run used to allocate 8 TB and
/// abort); stopped by SIGTERM it exits with 128 + 15 and leaves no extraction folder.
#[cfg(unix)]
#[test]
fn a_model_exchange_run_of_ten_to_the_twelve_points_streams() {
    let test = "a_model_exchange_run_of_ten_to_the_twelve_points_streams";
    let Some(ce150) = packaged("CE150.fmu", test) else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("long.csv");
    let child = spawn(
        &[
            "-q",
            "simulate",
            text(&ce150),
            "--interface-type",
            "me",
            "--stop-time",
            "1e9",
            "--output-interval",
            "1e-3",
            "--output-file",
            text(&csv),
        ],
        tmp.path(),
    );
    let start = Instant::now();
    // 100,000 rows are about 18 MB: streamed, not kept.
    while std::fs::metadata(&csv).map_or(0, |m| m.len()) < 4_000_000 {
        assert!(
            start.elapsed() < TIME_LIMIT,
            "the run wrote {} bytes in {TIME_LIMIT:?}",
            std::fs::metadata(&csv).map_or(0, |m| m.len())
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let output = wait(child, "the long run");
    assert_eq!(output.status.code(), Some(128 + 15), "{}", stderr(&output));
    let left: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
    let content = std::fs::read_to_string(&csv).unwrap();
    let mut lines = content.lines();
    assert!(lines.next().unwrap().starts_with("time,x[1],"));
    assert_eq!(lines.next().unwrap().split(',').next(), Some("0.0"));
    assert_eq!(lines.next().unwrap().split(',').next(), Some("0.001"));
}

/// Euler and RK4 have the step limits of Co-Simulation: a step of 1e-300, 10^12 steps, a step
/// below the time's resolution and a step that is not positive are refused in one line, before
/// anything runs or is written.
#[test]
fn fixed_step_solvers_beyond_their_limits_are_refused() {
    let test = "fixed_step_solvers_beyond_their_limits_are_refused";
    let Some(ce150) = packaged("CE150.fmu", test) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("refused.csv");
    let cases: [(&[&str], &str); 5] = [
        (
            &["--solver", "euler", "--solver-step", "1e-300"],
            "euler with the fixed step 1e-300: ",
        ),
        (
            &[
                "--solver",
                "rk4",
                "--stop-time",
                "1",
                "--solver-step",
                "1e-12",
            ],
            "rk4 with the fixed step 1e-12: 1e12 steps from 0 to 1: too many",
        ),
        (
            &[
                "--solver",
                "rk4",
                "--stop-time",
                "1e9",
                "--output-interval",
                "1e-3",
            ],
            "rk4 with the fixed step 1e-3: 1e12 steps",
        ),
        (
            &[
                "--solver",
                "euler",
                "--start-time",
                "1e15",
                "--stop-time",
                "1.000000000000001e15",
                "--solver-step",
                "1e-3",
                "--output-interval",
                "1",
            ],
            "does not advance the time",
        ),
        (
            &["--solver", "euler", "--solver-step=-1"],
            "must be finite and positive",
        ),
    ];
    for (options, says) in cases {
        let mut args = vec![
            "simulate",
            text(&ce150),
            "--interface-type",
            "me",
            "--output-file",
            text(&csv),
        ];
        args.extend_from_slice(options);
        let message = refused(&args);
        assert!(message.contains(says), "{options:?}: {message}");
        assert!(
            !csv.exists(),
            "{options:?}: a refused run wrote {}",
            csv.display()
        );
    }
}

/// A fixed-step solver whose state leaves the finite numbers stops with a non-zero exit and a
/// message naming the solver, the state and the time (issue 18 item 4): the Reference Dahlquist
/// with k = 1e7 and VanDerPol with mu = 1e5, stiff for these steps.
#[test]
fn fixed_step_solvers_refuse_non_finite_states() {
    let test = "fixed_step_solvers_refuse_non_finite_states";
    let (Some(dahlquist), Some(van_der_pol)) = (
        reference_fmu("Dahlquist", test),
        reference_fmu("VanDerPol", test),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("diverged.csv");
    let cases = [
        (
            &dahlquist,
            "euler",
            "k=1e7",
            "euler: the state Dahlquist.x became ",
        ),
        (
            &dahlquist,
            "rk4",
            "k=1e7",
            "rk4: the state Dahlquist.x became ",
        ),
        (&van_der_pol, "rk4", "mu=1e5", "rk4: the state VanDerPol.x"),
    ];
    for (fmu, solver, start_value, says) in cases {
        let message = refused(&[
            "simulate",
            text(fmu),
            "--interface-type",
            "me",
            "--solver",
            solver,
            "--start-value",
            start_value,
            "--output-file",
            text(&csv),
        ]);
        assert!(
            message.contains(says) && message.contains(" at t = "),
            "{solver} {start_value}: {message}"
        );
    }
}
