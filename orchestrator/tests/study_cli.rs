//! The study commands as a user runs them: `scenario` and `compare` with controllers, their
//! outputs (CSV columns, table, JSON, figure) and exit codes, and a binary copied to an empty
//! folder with the packaged `.fmu`/`.ssp` files, far from the build tree.
//!
//! These need the packaged FMUs and systems (`cargo xtask fmus`); without them they print a
//! note, unless ORCHESTRATOR_REQUIRE_FMUS is set (as `cargo xtask test` does), then they fail.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");

/// The packaged files the study needs.
const PACKAGED: [&str; 5] = [
    "CE150.fmu",
    "FISC.fmu",
    "PID.fmu",
    "ce150-fisc.ssp",
    "ce150-pid.ssp",
];

fn packaged_dir(test: &str) -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu");
    let missing: Vec<&str> = PACKAGED
        .iter()
        .copied()
        .filter(|f| !dir.join(f).exists())
        .collect();
    if missing.is_empty() {
        return Some(dir);
    }
    if std::env::var_os("ORCHESTRATOR_REQUIRE_FMUS").is_some() {
        panic!(
            "{test}: {} missing in {}",
            missing.join(", "),
            dir.display()
        );
    }
    println!("note: {test} skipped: {missing:?} missing (run `cargo xtask fmus`)");
    None
}

fn run(binary: &Path, args: &[&str], cwd: &Path) -> Output {
    // A binary this test process has just copied can be "busy" for a moment: a child that
    // another test thread forks meanwhile inherits the copy's write descriptor until it execs
    // (ETXTBSY). That is the test harness's race, not the orchestrator's; try again briefly.
    for _ in 0..100 {
        match Command::new(binary).args(args).current_dir(cwd).output() {
            Err(e) if e.kind() == std::io::ErrorKind::ExecutableFileBusy => {
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            result => return result.expect("the orchestrator binary runs"),
        }
    }
    panic!("{} stayed busy for 2 s", binary.display());
}

fn ok(output: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "{what} failed ({:?}):\n{stderr}",
        output.status
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn header(csv: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(csv).unwrap();
    text.lines()
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect()
}

/// A column of a CSV written by the orchestrator (plain names, no quoting needed here).
fn column(csv: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').collect();
    let j = names.iter().position(|n| *n == name).unwrap_or_else(|| {
        panic!("{} has no column {name}", csv.display());
    });
    lines
        .map(|l| l.split(',').nth(j).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn compare_overlays_every_controller_with_prefixed_columns_a_table_and_json() {
    let Some(fmus) = packaged_dir("compare") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu_dir = fmus.to_str().unwrap();
    let stdout = ok(
        &run(
            Path::new(BINARY),
            &[
                "compare",
                "step",
                "--controller",
                "fisc:takagi-sugeno",
                "--controller",
                "fisc:sign",
                "--controller",
                "pid",
                "--system-dir",
                fmu_dir,
                "--stop-time",
                "5",
                "--output-file",
                "runs.csv",
                "--plot",
                "compare.png",
                "--metrics",
                "compare.json",
            ],
            dir.path(),
        ),
        "compare",
    );
    // One table: a header and a row per controller and axis.
    let rows: Vec<&str> = stdout.lines().collect();
    assert!(rows[0].starts_with("controller"), "{stdout}");
    for (controller, axis) in [
        ("fisc:takagi-sugeno", "psi"),
        ("fisc:takagi-sugeno", "phi"),
        ("fisc:sign", "psi"),
        ("fisc:sign", "phi"),
        ("pid", "psi"),
        ("pid", "phi"),
    ] {
        assert!(
            rows.iter().any(|r| {
                let mut words = r.split_whitespace();
                words.next() == Some(controller) && words.next() == Some(axis)
            }),
            "no row for {controller} {axis} in:\n{stdout}"
        );
    }
    assert_eq!(rows.len(), 7, "{stdout}");

    // One CSV: time, then each run's columns prefixed with its controller.
    let csv = dir.path().join("runs.csv");
    let names = header(&csv);
    assert_eq!(names[0], "time");
    for prefix in ["fisc:takagi-sugeno/", "fisc:sign/", "pid/"] {
        assert!(
            names.iter().any(|n| n == &format!("{prefix}plant.x[1]")),
            "no {prefix}plant.x[1] in {names:?}"
        );
    }
    assert!(names.iter().any(|n| n == "fisc:sign/controller.sigma_h"));
    assert!(!names.iter().any(|n| n.starts_with("pid/controller.sigma")));
    // The runs differ (the sign law chatters; the PID is another controller).
    let ts = column(&csv, "fisc:takagi-sugeno/controller.u1");
    let sign = column(&csv, "fisc:sign/controller.u1");
    let pid = column(&csv, "pid/controller.u1");
    assert_eq!(ts.len(), 5001);
    assert_ne!(ts, sign);
    assert_ne!(ts, pid);

    let json = std::fs::read_to_string(dir.path().join("compare.json")).unwrap();
    assert!(json.contains("\"scenario\": \"step\""), "{json}");
    assert_eq!(json.matches("\"controller\"").count(), 3, "{json}");
    assert!(json.contains("\"controller\": \"pid\""), "{json}");
    let png = std::fs::read(dir.path().join("compare.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn compare_refuses_unknown_controllers_variants_and_repeats_in_one_line() {
    let Some(fmus) = packaged_dir("compare errors") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu_dir = fmus.to_str().unwrap();
    for (args, words) in [
        (
            vec!["--controller", "lqr"],
            vec!["lqr", "ce150-lqr.ssp", "--system-dir"],
        ),
        (
            vec!["--controller", "fisc:bang-bang"],
            vec!["bang-bang", "takagi-sugeno, mamdani, sign"],
        ),
        (vec!["--controller", "pid:fast"], vec!["fast", "none"]),
        (
            vec!["--controller", "pid", "--controller", "pid"],
            vec!["twice"],
        ),
        (
            vec!["--controller", "../fisc"],
            vec!["not a controller name"],
        ),
        (vec!["--controller", "fisc:"], vec!["NAME:VARIANT"]),
        (
            vec!["--controller", "pid", "--preset", "aggressive"],
            vec!["aggressive", "paper, robust"],
        ),
    ] {
        let mut all = vec!["compare", "step", "--system-dir", fmu_dir, "--quiet"];
        all.extend(args.iter().copied());
        let output = run(Path::new(BINARY), &all, dir.path());
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{all:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{all:?}: {stderr}");
        assert!(stderr.starts_with("orchestrator: error: "), "{stderr}");
        for word in words {
            assert!(stderr.contains(word), "{all:?}: no '{word}' in {stderr}");
        }
        assert!(output.stdout.is_empty());
    }
}

#[test]
fn scenario_takes_a_controller_and_the_pid_replaces_the_fisc() {
    let Some(fmus) = packaged_dir("scenario --controller pid") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu_dir = fmus.to_str().unwrap();
    let stdout = ok(
        &run(
            Path::new(BINARY),
            &[
                "scenario",
                "step",
                "--controller",
                "pid",
                "--system-dir",
                fmu_dir,
                "--output-file",
                "pid.csv",
                "--metrics",
                "pid.json",
            ],
            dir.path(),
        ),
        "scenario --controller pid",
    );
    assert!(stdout.contains("psi") && stdout.contains("phi"), "{stdout}");
    let csv = dir.path().join("pid.csv");
    let psi = column(&csv, "plant.x[1]");
    // The PID settles the step (docs/model.md section 10).
    assert!(
        (psi.last().unwrap() - 0.5).abs() < 0.01,
        "psi ends at {:?}",
        psi.last()
    );
    let json = std::fs::read_to_string(dir.path().join("pid.json")).unwrap();
    assert!(json.contains("\"controller\": \"PID\""), "{json}");
    // --switching is a FISC variant: the PID has none.
    let output = run(
        Path::new(BINARY),
        &[
            "scenario",
            "step",
            "--controller",
            "pid",
            "--switching",
            "sign",
            "--system-dir",
            fmu_dir,
            "--quiet",
        ],
        dir.path(),
    );
    assert_eq!(output.status.code(), Some(1));
}

/// Item 4 of the issue: a binary copied into an empty folder with the packaged files runs
/// `scenario step` (with and without `--system`) and `compare`, from that folder and from
/// another one, and gives the same trajectory as the binary in the build tree.
#[test]
fn a_copied_binary_runs_next_to_the_packaged_files() {
    let Some(fmus) = packaged_dir("copied binary") else {
        return;
    };
    let install = tempfile::tempdir().unwrap();
    let binary = install.path().join("orchestrator");
    std::fs::copy(BINARY, &binary).unwrap();
    for file in PACKAGED {
        std::fs::copy(fmus.join(file), install.path().join(file)).unwrap();
    }
    let elsewhere = tempfile::tempdir().unwrap();
    let quick = ["--stop-time", "2", "--quiet"];

    // From the folder itself (the current folder), and from elsewhere (next to the executable).
    for cwd in [install.path(), elsewhere.path()] {
        let out = cwd.join("copied.csv");
        let mut args = vec!["scenario", "step", "--output-file", out.to_str().unwrap()];
        args.extend(quick);
        ok(&run(&binary, &args, cwd), "copied scenario step");
        let ssp = install.path().join("ce150-fisc.ssp");
        let out_ssp = cwd.join("copied-ssp.csv");
        let mut args = vec![
            "scenario",
            "step",
            "--system",
            ssp.to_str().unwrap(),
            "--output-file",
            out_ssp.to_str().unwrap(),
        ];
        args.extend(quick);
        ok(&run(&binary, &args, cwd), "copied scenario step --system");
        assert_eq!(
            std::fs::read(&out).unwrap(),
            std::fs::read(&out_ssp).unwrap()
        );
        let mut args = vec![
            "compare",
            "step",
            "--controller",
            "fisc",
            "--controller",
            "pid",
        ];
        args.extend(quick);
        ok(&run(&binary, &args, cwd), "copied compare");
    }

    // The same trajectory as the build tree's binary on the build tree's files.
    let reference = elsewhere.path().join("reference.csv");
    let mut args = vec![
        "scenario",
        "step",
        "--system-dir",
        fmus.to_str().unwrap(),
        "--output-file",
        reference.to_str().unwrap(),
    ];
    args.extend(quick);
    ok(
        &run(Path::new(BINARY), &args, elsewhere.path()),
        "build-tree scenario",
    );
    assert_eq!(
        std::fs::read(&reference).unwrap(),
        std::fs::read(elsewhere.path().join("copied.csv")).unwrap()
    );

    // Without the packaged files, the copied binary says what it looked for.
    let empty = tempfile::tempdir().unwrap();
    let lonely = empty.path().join("orchestrator");
    std::fs::copy(BINARY, &lonely).unwrap();
    let output = run(&lonely, &["scenario", "step", "--quiet"], empty.path());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("ce150-fisc.ssp"), "{stderr}");
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// The paper preset runs away on track-square: the command writes its results, prints one
/// warning line and exits with 3; the robust preset exits 0. The JSON says which.
#[test]
fn a_diverged_run_writes_its_results_warns_once_and_exits_with_3() {
    let Some(fmus) = packaged_dir("diverged run") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu_dir = fmus.to_str().unwrap();
    for (preset, code) in [("paper", Some(3)), ("robust", Some(0))] {
        let output = run(
            Path::new(BINARY),
            &[
                "scenario",
                "track-square",
                "--preset",
                preset,
                "--system-dir",
                fmu_dir,
                "--output-file",
                &format!("{preset}.csv"),
                "--metrics",
                &format!("{preset}.json"),
                "--quiet",
            ],
            dir.path(),
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), code, "{preset}: {stderr}");
        let metrics = json(&dir.path().join(format!("{preset}.json")));
        assert_eq!(
            column(&dir.path().join(format!("{preset}.csv")), "time").len(),
            50_001
        );
        if preset == "paper" {
            assert_eq!(stderr.lines().count(), 1, "{stderr}");
            assert!(
                stderr.contains("diverged") && stderr.contains("exit code 3"),
                "{stderr}"
            );
            assert_eq!(metrics["diverged"], true);
            assert_eq!(metrics["axes"]["phi"]["diverged"], true);
            assert!(
                metrics["axes"]["phi"]["divergence"]
                    .as_str()
                    .unwrap()
                    .contains("|e|")
            );
        } else {
            assert!(stderr.is_empty(), "{stderr}");
            assert_eq!(metrics["diverged"], false);
        }
        // The square wave's tracking metrics: one segment per 10 s half period after 10 s.
        let tracking = &metrics["axes"]["psi"]["tracking"];
        assert_eq!(tracking["from_s"], 10.0);
        assert_eq!(tracking["segments"].as_array().unwrap().len(), 4);
        assert!(tracking["rms_error_rad"].is_number() || preset == "paper");
        assert!(metrics["axes"]["psi"]["overshoot_percent"].is_null());
    }
    // compare exits with 3 too when one of its runs diverged.
    let output = run(
        Path::new(BINARY),
        &[
            "compare",
            "track-square",
            "--system-dir",
            fmu_dir,
            "--quiet",
        ],
        dir.path(),
    );
    assert_eq!(output.status.code(), Some(3));
}

/// The metric names of each kind of scenario (the contract of the README's "Metrics").
#[test]
fn metrics_by_scenario_follow_the_contract() {
    let Some(fmus) = packaged_dir("metrics contract") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu_dir = fmus.to_str().unwrap();
    let metrics = |scenario: &str| {
        let file = format!("{scenario}.json");
        ok(
            &run(
                Path::new(BINARY),
                &[
                    "scenario",
                    scenario,
                    "--system-dir",
                    fmu_dir,
                    "--metrics",
                    &file,
                    "--quiet",
                ],
                dir.path(),
            ),
            scenario,
        );
        json(&dir.path().join(file))
    };
    let step = metrics("step");
    for axis in ["psi", "phi"] {
        let m = &step["axes"][axis];
        for key in [
            "overshoot_percent",
            "rise_time_s",
            "settling_time_s",
            "steady_state_error_rad",
            "iae_rad_s",
            "control_tv_per_s",
            "at_limit_fraction",
        ] {
            assert!(m[key].is_number(), "step {axis}.{key}: {m}");
        }
        assert_eq!(m["diverged"], false);
        assert!(m["disturbance"].is_null() && m["tracking"].is_null());
    }
    let disturbance = metrics("disturbance-step");
    for axis in ["psi", "phi"] {
        let d = &disturbance["axes"][axis]["disturbance"];
        let deviation = d["max_deviation"].as_f64().unwrap();
        let recovery = d["recovery_time"].as_f64().unwrap();
        // The pulse shows, and the loop is back within 2 % (0.01 rad) before t = 40 s.
        assert!(deviation > 0.01 && deviation < 0.5, "{axis}: {d}");
        assert!(recovery > 0.0 && recovery < 20.0, "{axis}: {d}");
        assert!(disturbance["axes"][axis]["overshoot_percent"].is_null());
    }
    let sine = metrics("track-sine");
    let t = &sine["axes"]["phi"]["tracking"];
    assert!(t["rms_error_rad"].as_f64().unwrap() <= t["max_abs_error_rad"].as_f64().unwrap());
    assert!(t["segments"].as_array().unwrap().is_empty());
}

/// `--plot x.svg` writes an SVG document; `.png` a PNG.
#[test]
fn figures_are_png_or_svg_by_extension() {
    let Some(fmus) = packaged_dir("svg figure") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu_dir = fmus.to_str().unwrap();
    ok(
        &run(
            Path::new(BINARY),
            &[
                "scenario",
                "disturbance-sine",
                "--system-dir",
                fmu_dir,
                "--stop-time",
                "25",
                "--plot",
                "run.svg",
                "--quiet",
            ],
            dir.path(),
        ),
        "svg plot",
    );
    let svg = std::fs::read_to_string(dir.path().join("run.svg")).unwrap();
    assert!(
        svg.starts_with("<svg"),
        "{}",
        svg.chars().take(80).collect::<String>()
    );
    // The disturbance panel shows when a disturbance acts, the estimates with their Jacobian.
    assert!(svg.contains("(g) disturbances d(t)"));
    assert!(svg.contains("a_v25") && svg.contains("Jacobian"));
}

/// `report`: the whole study into one self-contained page, exit code 0: the paper preset's
/// square-wave runs diverge, a finding on the page and in metrics.json (issue 15 item 6;
/// `--fail-on-divergence` is tested in hostile_batch.rs).
#[test]
fn report_writes_one_self_contained_page() {
    let Some(fmus) = packaged_dir("report") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let fmu_dir = fmus.to_str().unwrap();
    let output = run(
        Path::new(BINARY),
        &[
            "report",
            "--system-dir",
            fmu_dir,
            "--output-dir",
            "out",
            "--quiet",
        ],
        dir.path(),
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    // Quiet: nothing on stderr, the divergence is in the report.
    assert_eq!(stderr, "");
    let html = std::fs::read_to_string(dir.path().join("out/index.html")).unwrap();
    assert!(
        html.contains("Diverged runs: ") && html.contains("track-square fisc:takagi-sugeno paper"),
        "the diverged runs are on the page"
    );
    assert!(html.contains("id=\"claims-table\""));
    // Seven claims, each with a verdict; what the runs show: the sign law chatters thousands of
    // times more, the paper preset does not survive the square wave, and the tuned preset meets
    // its goals.
    let claims = html.split("id=\"claims-table\"").nth(1).unwrap();
    let claims = claims.split("</table>").next().unwrap();
    let verdicts = ["supported", "not-supported", "not-measured"];
    let rows = verdicts
        .iter()
        .map(|v| claims.matches(&format!("<tr class=\"{v}\">")).count())
        .sum::<usize>();
    assert_eq!(rows, 7, "{claims}");
    assert!(claims.contains("<tr class=\"supported\"><td class=\"text\">The fuzzy switching term"));
    assert!(claims.contains("<tr class=\"not-supported\"><td class=\"text\">(Not claimed"));
    assert!(claims.contains(
        "<tr class=\"supported\"><td class=\"text\">(Not claimed by the paper; docs/model.md \
         section 5.10) The tuned preset"
    ));
    // 5 scenarios x (3 laws x 3 presets of the FISC + the PID x 2 presets) = 55 runs, each
    // with its figure, and one overlay per scenario and preset (3 presets).
    assert_eq!(html.matches("<details>").count(), 55);
    assert_eq!(html.matches("data:image/png;base64,").count(), 70);
    // Nothing from the network.
    for pattern in [
        "src=\"http",
        "href=\"http",
        "<script",
        "<link",
        "@import",
        "url(",
    ] {
        assert!(!html.contains(pattern), "{pattern}");
    }
    let metrics = json(&dir.path().join("out/metrics.json"));
    assert_eq!(metrics["runs"].as_array().unwrap().len(), 55);
    assert_eq!(metrics["diverged"], true);
}

/// Issue 12 item 3: `scenario` writes by default only the columns its figure and metrics read
/// (the study annotation's axes, then its panels' series, limits excepted: those are start
/// values); `--output-variables '*'` writes everything,
/// with the same values; a pattern selects among everything. Item 1: the tolerance used is in
/// the metrics JSON and on the timing line.
#[test]
fn scenario_output_defaults_to_the_study_columns_and_says_its_tolerance() {
    let Some(fmus) = packaged_dir("scenario_output_defaults_to_the_study_columns") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let system = fmus.join("ce150-fisc.ssp");
    let system = system.to_str().unwrap();
    let trimmed = d.join("trimmed.csv");
    let full = d.join("full.csv");
    let picked = d.join("picked.csv");
    let metrics = d.join("m.json");
    let common = ["scenario", "step", "--system", system, "--stop-time", "0.5"];
    fn with<'a>(common: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        let mut args = common.to_vec();
        args.extend_from_slice(extra);
        args
    }
    let stdout = ok(
        &run(
            Path::new(BINARY),
            &with(
                &common,
                &[
                    "--output-file",
                    trimmed.to_str().unwrap(),
                    "--metrics",
                    metrics.to_str().unwrap(),
                    "--relative-tolerance",
                    "1e-5",
                ],
            ),
            d,
        ),
        "scenario step",
    );
    assert!(
        stdout.contains("relative tolerance 0.00001 (--relative-tolerance)"),
        "{stdout}"
    );
    let json = std::fs::read_to_string(&metrics).unwrap();
    assert!(
        json.contains(
            "\"relative_tolerance\": \"relative tolerance 0.00001 (--relative-tolerance)\""
        ),
        "{json}"
    );
    let expected = [
        "time",
        "plant.x[1]",
        "controller.psi_ref",
        "controller.u1",
        "plant.x[5]",
        "controller.phi_ref",
        "controller.u2",
        "plant.d_psi",
        "plant.d_phi",
        "controller.sigma_h",
        "controller.sigma_v",
        "controller.a_h21",
        "controller.a_h22",
        "controller.a_h23",
        "controller.a_v22",
        "controller.a_v23",
        "controller.a_v55",
        "controller.a_v25",
    ];
    assert_eq!(header(&trimmed), expected);

    ok(
        &run(
            Path::new(BINARY),
            &with(
                &common,
                &[
                    "--output-file",
                    full.to_str().unwrap(),
                    "--output-variables",
                    "*",
                ],
            ),
            d,
        ),
        "scenario step --output-variables '*'",
    );
    let all = header(&full);
    assert_eq!(all.len(), 33, "{all:?}");
    for name in &expected {
        assert_eq!(column(&trimmed, name), column(&full, name), "{name}");
    }

    ok(
        &run(
            Path::new(BINARY),
            &with(
                &common,
                &[
                    "--output-file",
                    picked.to_str().unwrap(),
                    "--output-variables",
                    "plant.x[?]",
                    "controller.u?",
                ],
            ),
            d,
        ),
        "scenario step --output-variables patterns",
    );
    let mut wanted: Vec<String> = vec!["time".to_string()];
    wanted.extend((1..=9).map(|i| format!("plant.x[{i}]")));
    wanted.extend(["controller.u1".to_string(), "controller.u2".to_string()]);
    assert_eq!(header(&picked), wanted);
}
