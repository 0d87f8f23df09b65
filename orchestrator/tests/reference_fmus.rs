//! The real FMI 2.0 Reference FMUs and fmusim 0.8.0 (issue 15 items 3 and 4): every Reference
//! FMU runs by default under Co-Simulation and Model Exchange and gives fmusim's results (CS to
//! 1e-9; ME against fmusim's CVode at the same relative tolerance); `fmusim validate` finds no
//! error in our three FMUs (its output is read: it exits 0 on XSD errors); Model-Exchange-only
//! FMUs and FMUs whose two interfaces have different model identifiers run.
//!
//! The FMUs and the tool are looked for beside the repository (`../shared/fmus/`,
//! `../shared/tools/`); a test without them skips, saying why.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use support::{edited, edited_with, reference_path as reference_fmu, shared, text};

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");
const MODELS: [&str; 6] = [
    "BouncingBall",
    "Dahlquist",
    "Feedthrough",
    "Resource",
    "Stair",
    "VanDerPol",
];

/// The Reference FMUs are there, else a note saying why `test` is skipped.
fn have_reference_fmus(test: &str) -> bool {
    let missing: Vec<String> = MODELS
        .iter()
        .map(|name| reference_fmu(name))
        .filter(|path| !path.is_file())
        .map(|path| path.display().to_string())
        .collect();
    if !missing.is_empty() {
        println!(
            "note: {test} skipped: the Reference FMUs are missing ({})",
            missing.join(", ")
        );
    }
    missing.is_empty()
}

/// fmusim when it and the Reference FMUs are there, else a note saying why `test` is skipped.
fn fmusim_and_reference_fmus(test: &str) -> Option<PathBuf> {
    let fmusim = fmusim(test)?;
    have_reference_fmus(test).then_some(fmusim)
}

/// fmusim, else a note saying why `test` is skipped.
fn fmusim(test: &str) -> Option<PathBuf> {
    let path = shared("tools/fmusim-0.8.0/fmusim");
    if path.is_file() {
        Some(path)
    } else {
        println!(
            "note: {test} skipped: fmusim is missing ({})",
            path.display()
        );
        None
    }
}

fn run(program: &Path, args: &[&str]) -> Output {
    Command::new(program).args(args).output().unwrap()
}

fn succeeded(what: &str, output: &Output) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(
        output.status.success(),
        "{what}: exit {:?}\n{stderr}",
        output.status.code()
    );
    stderr
}

/// A results CSV: names and the numeric columns (fmusim's String columns are left out).
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<Option<f64>>>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let content = std::fs::read_to_string(path).unwrap();
        let mut lines = content.lines();
        let names = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_owned)
            .collect();
        let rows = lines
            .map(|line| line.split(',').map(|cell| cell.parse().ok()).collect())
            .collect();
        Table { names, rows }
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// Compares our table with fmusim's: the same rows, our columns all in fmusim's, every value
/// within `tolerance` (relative to max(1, |fmusim's value|)); returns the largest difference.
fn compare(what: &str, ours: &Table, theirs: &Table, tolerance: f64) -> f64 {
    assert_eq!(
        ours.rows.len(),
        theirs.rows.len(),
        "{what}: {} rows here, {} in fmusim's",
        ours.rows.len(),
        theirs.rows.len()
    );
    let mut worst: f64 = 0.0;
    for (j, name) in ours.names.iter().enumerate() {
        let k = theirs
            .column(name)
            .unwrap_or_else(|| panic!("{what}: no column {name} in fmusim's {:?}", theirs.names));
        for (row, (a, b)) in ours.rows.iter().zip(&theirs.rows).enumerate() {
            let (a, b) = (a[j].unwrap(), b[k].unwrap());
            let difference = (a - b).abs() / b.abs().max(1.0);
            assert!(
                difference <= tolerance,
                "{what}: {name} of row {row} (t = {:?}): {a} here, {b} in fmusim's",
                ours.rows[row][0]
            );
            worst = worst.max(difference);
        }
    }
    worst
}

fn simulate_both(
    fmusim: &Path,
    name: &str,
    dir: &Path,
    ours: &[&str],
    theirs: &[&str],
) -> (Table, Table, String) {
    let fmu = reference_fmu(name);
    let (our_csv, their_csv) = (
        dir.join(format!("{name}-ours.csv")),
        dir.join(format!("{name}-fmusim.csv")),
    );
    let mut args = vec!["simulate", text(&fmu), "--output-file", text(&our_csv)];
    args.extend_from_slice(ours);
    let stderr = succeeded(name, &run(Path::new(BINARY), &args));
    let mut args = vec!["simulate", text(&fmu), "--output-file", text(&their_csv)];
    args.extend_from_slice(theirs);
    succeeded(&format!("fmusim {name}"), &run(fmusim, &args));
    (Table::read(&our_csv), Table::read(&their_csv), stderr)
}

/// Every Reference FMU runs by default as Co-Simulation (the BouncingBall with its one
/// model-description warning) and gives fmusim's rows, to 1e-9; the Stair ends with fmusim's
/// row at t = 9, where it asked to terminate inside a step.
#[test]
fn every_reference_fmu_runs_by_default_under_co_simulation_as_in_fmusim() {
    let Some(fmusim) = fmusim_and_reference_fmus(
        "every_reference_fmu_runs_by_default_under_co_simulation_as_in_fmusim",
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for name in MODELS {
        let (ours, theirs, stderr) =
            simulate_both(&fmusim, name, dir.path(), &[], &["--interface-type", "cs"]);
        let warnings = stderr
            .lines()
            .filter(|l| l.contains("model-description warning"))
            .count();
        assert_eq!(
            warnings,
            usize::from(name == "BouncingBall"),
            "{name}: {stderr}"
        );
        let worst = compare(&format!("{name} (CS)"), &ours, &theirs, 1e-9);
        println!(
            "{name} CS: {} rows, largest difference to fmusim {worst:e}",
            ours.rows.len()
        );
    }
}

/// Every Reference FMU runs by default as Model Exchange (Dormand-Prince at relative tolerance
/// 1e-10) and gives the rows of fmusim's CVode at the same tolerance (the output points and two
/// rows at each event, none after the Stair's terminating event), within 1e-6: what the two
/// solvers' errors at that tolerance allow (measured: at most 1.4e-7, on VanDerPol).
#[test]
fn every_reference_fmu_runs_under_model_exchange_as_in_fmusim() {
    let Some(fmusim) =
        fmusim_and_reference_fmus("every_reference_fmu_runs_under_model_exchange_as_in_fmusim")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    for name in MODELS {
        let (ours, theirs, _) = simulate_both(
            &fmusim,
            name,
            dir.path(),
            &["--interface-type", "me", "--relative-tolerance", "1e-10"],
            &["--interface-type", "me", "--tolerance", "1e-10"],
        );
        let worst = compare(&format!("{name} (ME)"), &ours, &theirs, 1e-6);
        println!(
            "{name} ME: {} rows, largest difference to fmusim's CVode {worst:e}",
            ours.rows.len()
        );
        if name == "Stair" {
            let last = ours.rows.last().unwrap();
            assert_eq!((last[0], last[1]), (Some(9.0), Some(9.0)));
            let at_nine = ours.rows.iter().filter(|r| r[0] == Some(9.0)).count();
            assert_eq!(at_nine, 1, "one row at the terminating event");
        }
    }
}

/// `fmusim validate` on our three FMUs: its output has no error. It exits 0 on XSD errors, so
/// the test reads the output, and shows that it would see one: a copy of CE150.fmu with an
/// attribute the XSD does not allow is reported with exit 0.
#[test]
fn fmusim_validate_finds_no_error_in_our_fmus() {
    let test = "fmusim_validate_finds_no_error_in_our_fmus";
    let Some(fmusim) = fmusim(test) else {
        return;
    };
    let fmu_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu");
    let ours: Vec<PathBuf> = ["CE150", "FISC", "PID"]
        .iter()
        .map(|name| fmu_dir.join(format!("{name}.fmu")))
        .collect();
    if let Some(missing) = ours.iter().find(|path| !path.is_file()) {
        println!(
            "note: {test} skipped: {} is missing (run `cargo xtask fmus`)",
            missing.display()
        );
        return;
    }
    let validate = |fmu: &Path| {
        let output = run(&fmusim, &["validate", text(fmu)]);
        let all = format!(
            "{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        );
        (output.status.code(), all)
    };
    let errors = |all: &str| -> Vec<String> {
        all.lines()
            .filter(|line| line.trim_start().starts_with("error"))
            .map(str::to_owned)
            .collect()
    };
    for fmu in &ours {
        let (code, all) = validate(fmu);
        assert_eq!(code, Some(0), "{}: {all}", fmu.display());
        assert!(
            all.contains("Validating model description"),
            "{}: {all}",
            fmu.display()
        );
        assert_eq!(
            errors(&all),
            Vec::<String>::new(),
            "{}: {all}",
            fmu.display()
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let broken = edited(&ours[0], &dir.path().join("CE150.fmu"), |xml| {
        xml.replacen(
            r#"<ScalarVariable name="psi""#,
            r#"<ScalarVariable bogus="1" name="psi""#,
            1,
        )
    });
    let (code, all) = validate(&broken);
    assert_eq!(code, Some(0), "fmusim exits 0 on an XSD error: {all}");
    let found = errors(&all);
    assert!(
        found.len() == 1 && found[0].contains("bogus"),
        "the XSD error is read from the output: {all}"
    );
}

/// `xml` without `<CoSimulation ...>...</CoSimulation>`.
fn without_co_simulation(xml: &str) -> String {
    let (before, rest) = xml.split_once("<CoSimulation").unwrap();
    let (_, after) = rest.split_once("</CoSimulation>").unwrap();
    format!("{before}{after}")
}

/// The CSV `simulate` writes.
fn simulate_to(fmu: &Path, csv: &Path, args: &[&str]) -> String {
    let mut all = vec!["simulate", text(fmu), "--output-file", text(csv)];
    all.extend_from_slice(args);
    succeeded(&format!("{all:?}"), &run(Path::new(BINARY), &all));
    std::fs::read_to_string(csv).unwrap()
}

/// The one stderr line of a refused command.
fn refused(args: &[&str]) -> String {
    let output = run(Path::new(BINARY), args);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "{args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
    stderr
}

/// A system of one component, `ball`, from `fmu`.
fn one_component_system(dir: &Path, fmu: &Path) -> PathBuf {
    let ssd = dir.join("ball.ssd");
    std::fs::write(
        &ssd,
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="ball">
  <ssd:System name="ball">
    <ssd:Elements>
      <ssd:Component name="ball" source="{}"/>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="3"/>
</ssd:SystemStructureDescription>
"#,
            fmu.file_name().unwrap().to_str().unwrap()
        ),
    )
    .unwrap();
    ssd
}

/// A Model-Exchange-only FMU (the Reference BouncingBall without its `<CoSimulation>`) runs in
/// `simulate` (as Model Exchange without being told, as fmusim and FMPy choose) and as a
/// component of `run --interface-type me`, to the original's Model Exchange results byte for
/// byte; Co-Simulation is refused saying how to run it.
#[test]
fn a_model_exchange_only_fmu_runs_in_simulate_and_in_a_system() {
    let test = "a_model_exchange_only_fmu_runs_in_simulate_and_in_a_system";
    if !have_reference_fmus(test) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let original = reference_fmu("BouncingBall");
    let me_only = edited(
        &original,
        &dir.path().join("BouncingBall.fmu"),
        without_co_simulation,
    );
    let csv = |name: &str| dir.path().join(name);
    let expected = simulate_to(&original, &csv("original.csv"), &["--interface-type", "me"]);
    assert!(expected.lines().count() > 300);
    assert_eq!(simulate_to(&me_only, &csv("auto.csv"), &[]), expected);
    assert_eq!(
        simulate_to(&me_only, &csv("me.csv"), &["--interface-type", "me"]),
        expected
    );
    let message = refused(&["simulate", text(&me_only), "--interface-type", "cs"]);
    assert!(
        message.contains("declares Model Exchange only (run it with --interface-type me)"),
        "{message}"
    );

    let system = one_component_system(dir.path(), &me_only);
    let out = csv("system.csv");
    let args = [
        "run",
        text(&system),
        "--interface-type",
        "me",
        "--step-size",
        "0.01",
        "--output-file",
        text(&out),
    ];
    succeeded("run --interface-type me", &run(Path::new(BINARY), &args));
    let prefixed: String = expected
        .lines()
        .enumerate()
        .map(|(i, line)| {
            if i == 0 {
                "time,ball.h,ball.v\n".to_owned()
            } else {
                format!("{line}\n")
            }
        })
        .collect();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), prefixed);
    let message = refused(&["run", text(&system), "--step-size", "0.01"]);
    assert!(
        message.contains("ball") && message.contains("--interface-type me"),
        "{message}"
    );
}

/// An FMU whose `<ModelExchange>` has its own model identifier (`BouncingBall_ME`, its binary
/// under that name): Model Exchange runs from that binary, Co-Simulation from the other, each
/// to the original's results; without the Model Exchange binary Co-Simulation still runs and
/// Model Exchange is refused naming the binary it looked for.
#[test]
fn two_model_identifiers_run_from_their_own_binaries() {
    let test = "two_model_identifiers_run_from_their_own_binaries";
    if !have_reference_fmus(test) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let original = reference_fmu("BouncingBall");
    let rename = |xml: &str| {
        xml.replacen(
            "<ModelExchange\n    modelIdentifier=\"BouncingBall\"",
            "<ModelExchange\n    modelIdentifier=\"BouncingBall_ME\"",
            1,
        )
    };
    let two = edited_with(
        &original,
        &dir.path().join("two.fmu"),
        rename,
        &["BouncingBall_ME"],
    );
    let csv = |name: &str| dir.path().join(name);
    let info = run(Path::new(BINARY), &["info", text(&two)]);
    assert!(
        String::from_utf8_lossy(&info.stdout)
            .contains("BouncingBall (Co-Simulation), BouncingBall_ME (Model Exchange)"),
        "{}",
        String::from_utf8_lossy(&info.stdout)
    );
    for mode in ["me", "cs"] {
        let args = ["--interface-type", mode];
        assert_eq!(
            simulate_to(&two, &csv(&format!("two-{mode}.csv")), &args),
            simulate_to(&original, &csv(&format!("original-{mode}.csv")), &args),
            "{mode}"
        );
    }
    let lacking = edited(&original, &dir.path().join("lacking.fmu"), rename);
    let (platform, extension) = fmi_import::PLATFORM.unwrap();
    let message = refused(&["simulate", text(&lacking), "--interface-type", "me"]);
    assert!(
        message.contains(&format!("binaries/{platform}/BouncingBall_ME.{extension}")),
        "{message}"
    );
    assert_eq!(
        simulate_to(&lacking, &csv("lacking-cs.csv"), &[]),
        std::fs::read_to_string(csv("original-cs.csv")).unwrap()
    );
}
