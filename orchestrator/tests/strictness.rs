//! Strictness as the field's (issue 15 item 1): a model description that breaks the letter of
//! FMI 2.0 the way exporters commonly do (and FMPy and fmusim run) is a warning: the run goes
//! on, with one line at its start; what makes an FMU unusable stays an error, refused unless
//! `--no-check`. Each pattern of the issue is reproduced on a copy of our own CE150.fmu or
//! FISC.fmu with its modelDescription.xml edited, and must give the original FMU's results.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod support;

use std::path::Path;
use std::process::{Command, Output};

use support::{edited, packaged, text};

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");

fn run(args: &[&str]) -> Output {
    Command::new(BINARY).args(args).output().unwrap()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// `simulate FMU ARGS --output-file CSV`: the CSV and stderr; the run must succeed.
fn simulate(fmu: &Path, csv: &Path, args: &[&str]) -> (String, String) {
    let mut all = vec!["simulate", text(fmu), "--output-file", text(csv)];
    all.extend_from_slice(args);
    let output = run(&all);
    let message = stderr(&output);
    assert!(output.status.success(), "{all:?}: {message}");
    (std::fs::read_to_string(csv).unwrap(), message)
}

/// The stderr lines about model-description warnings.
fn warning_lines(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|line| line.contains("model-description warning"))
        .collect()
}

/// The patterns of issue 15 item 1, each with the text its warning must contain.
struct Pattern {
    name: &'static str,
    fmu: &'static str,
    edit: fn(&str) -> String,
    says: &'static str,
}

/// Appended after the last variable, so that no ModelStructure index moves.
fn append_variable(xml: &str, variable: &str) -> String {
    xml.replacen(
        "</ModelVariables>",
        &format!("{variable}</ModelVariables>"),
        1,
    )
}

const PATTERNS: &[Pattern] = &[
    // Dymola 2020: `fd.gain.y` continuous and `fd.Nz_filt.u` tunable on one Real value
    // reference. Here a discrete local shares x[1]'s.
    Pattern {
        name: "alias-variability",
        fmu: "CE150.fmu",
        edit: |xml| {
            append_variable(
                xml,
                r#"<ScalarVariable name="x1_sampled" valueReference="0" causality="local" variability="discrete"><Real/></ScalarVariable>"#,
            )
        },
        says: "different variability",
    },
    // Dymola 2025x, Simulink: InitialUnknowns missing a required variable (psi, index 10)...
    Pattern {
        name: "initial-unknowns-missing",
        fmu: "CE150.fmu",
        edit: |xml| xml.replacen("      <Unknown index=\"10\"/>\n", "", 1),
        says: "\"psi\" (index 10) is missing",
    },
    // ...listing one that is no output, state or calculated parameter (the parameter tau_g)...
    Pattern {
        name: "initial-unknowns-extra",
        fmu: "CE150.fmu",
        edit: |xml| {
            xml.replacen(
                "      <Unknown index=\"11\"/>\n",
                "      <Unknown index=\"11\"/>\n      <Unknown index=\"16\"/>\n",
                1,
            )
        },
        says: "\"tau_g\" (index 16) must not be listed",
    },
    // ...and depending on a local there.
    Pattern {
        name: "initial-unknowns-local-dependency",
        fmu: "CE150.fmu",
        edit: |xml| {
            append_variable(
                xml,
                r#"<ScalarVariable name="helper" valueReference="9999" causality="local"><Real/></ScalarVariable>"#,
            )
            .replacen(
                "<Unknown index=\"10\"/>",
                "<Unknown index=\"10\" dependencies=\"43\"/>",
                1,
            )
        },
        says: "dependency 43 (\"helper\", causality local) is not a known of <InitialUnknowns>",
    },
    // Simulink: an Enumeration with the default variability (continuous).
    Pattern {
        name: "enumeration-continuous",
        fmu: "FISC.fmu",
        edit: |xml| {
            append_variable(
                xml,
                r#"<ScalarVariable name="law_in_use" valueReference="9999" causality="local"><Enumeration declaredType="SwitchingLaw"/></ScalarVariable>"#,
            )
        },
        says: "an Enumeration variable cannot be continuous",
    },
    // The Reference FMU BouncingBall: der(v) depends on the parameter g. Here der(x[1]) on tau_g.
    Pattern {
        name: "derivative-on-parameter",
        fmu: "CE150.fmu",
        edit: |xml| {
            xml.replacen(
                "<Unknown index=\"34\" dependencies=\"2\" dependenciesKind=\"constant\"/>",
                "<Unknown index=\"34\" dependencies=\"2 16\" dependenciesKind=\"constant dependent\"/>",
                1,
            )
        },
        says: "dependency 16 (\"tau_g\", causality parameter) is not a known of <Derivatives>",
    },
];

/// Each pattern runs by default (CS, and ME for the plant), with one warning line at the start
/// that names the problem and points at `info`, and gives the original FMU's results byte for
/// byte; `info` lists the problem marked as a warning.
#[test]
fn the_issue_patterns_run_by_default_with_one_warning_line() {
    let test = "the_issue_patterns_run_by_default_with_one_warning_line";
    let (Some(ce150), Some(fisc)) = (packaged("CE150.fmu", test), packaged("FISC.fmu", test))
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let original = |fmu: &Path, args: &[&str]| {
        let csv = dir.path().join(format!(
            "original-{}-{}.csv",
            fmu.file_stem().unwrap().to_str().unwrap(),
            args.len()
        ));
        let (results, message) = simulate(fmu, &csv, args);
        assert!(warning_lines(&message).is_empty(), "{message}");
        results
    };
    let cs: &[&str] = &["--stop-time", "0.5"];
    let me: &[&str] = &["--stop-time", "0.5", "--interface-type", "me"];
    for pattern in PATTERNS {
        let source = if pattern.fmu == "CE150.fmu" {
            &ce150
        } else {
            &fisc
        };
        let fmu = edited(
            source,
            &dir.path().join(format!("{}.fmu", pattern.name)),
            pattern.edit,
        );
        let modes: &[&[&str]] = if pattern.fmu == "CE150.fmu" {
            &[cs, me]
        } else {
            &[cs]
        };
        for &args in modes {
            let csv = dir
                .path()
                .join(format!("{}-{}.csv", pattern.name, args.len()));
            let (results, message) = simulate(&fmu, &csv, args);
            let lines = warning_lines(&message);
            assert_eq!(lines.len(), 1, "{}: {message}", pattern.name);
            let line = lines[0];
            assert!(
                line.starts_with("orchestrator: warning: ")
                    && line.contains("1 model-description warning (first: ")
                    && line.contains(pattern.says)
                    && line.ends_with("); orchestrator info lists it"),
                "{}: {line}",
                pattern.name
            );
            // The line comes first, before anything the run says.
            assert_eq!(message.lines().next(), Some(line), "{}", pattern.name);
            assert_eq!(results, original(source, args), "{}", pattern.name);
        }
        let output = run(&["info", text(&fmu)]);
        assert!(output.status.success(), "{}", stderr(&output));
        let listing = String::from_utf8_lossy(&output.stdout);
        assert!(
            listing.contains("Problems (0 errors, 1 warning;"),
            "{}: {listing}",
            pattern.name
        );
        assert!(
            listing
                .lines()
                .any(|l| l.trim_start().starts_with("warning") && l.contains(pattern.says)),
            "{}: {listing}",
            pattern.name
        );
    }
}

/// The study commands say the line too: `scenario` with the plant replaced by a warned copy.
#[test]
fn a_warned_fmu_in_a_system_is_named_by_its_component() {
    let test = "a_warned_fmu_in_a_system_is_named_by_its_component";
    let (Some(ce150), Some(fisc)) = (packaged("CE150.fmu", test), packaged("FISC.fmu", test))
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let pattern = &PATTERNS[5];
    let fmu = edited(&ce150, &dir.path().join("CE150.fmu"), pattern.edit);
    let plant = format!("plant={}", text(&fmu));
    let controller = format!("controller={}", text(&fisc));
    let scenario = |options: &[&str], csv: &str| {
        let csv = dir.path().join(csv);
        let mut args = options.to_vec();
        args.extend([
            "scenario",
            "step",
            "--fmu",
            &plant,
            "--fmu",
            &controller,
            "--stop-time",
            "0.2",
            "--output-file",
            text(&csv),
        ]);
        run(&args)
    };
    let output = scenario(&[], "step.csv");
    let message = stderr(&output);
    assert!(output.status.success(), "{message}");
    let lines = warning_lines(&message);
    assert_eq!(lines.len(), 1, "{message}");
    assert!(
        lines[0].starts_with("orchestrator: warning: plant: 1 model-description warning"),
        "{}",
        lines[0]
    );
    // --quiet silences it, as every warning.
    let output = scenario(&["--quiet"], "quiet.csv");
    assert!(output.status.success());
    assert!(warning_lines(&stderr(&output)).is_empty());
}

/// Errors are still refused, in one line that lists them (and leaves the warnings out), unless
/// `--no-check`; `info` marks them.
#[test]
fn errors_are_still_refused_unless_no_check() {
    let test = "errors_are_still_refused_unless_no_check";
    let Some(ce150) = packaged("CE150.fmu", test) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // An error (a dependency index out of range) together with a warning (a dependency on a
    // parameter).
    let fmu = edited(&ce150, &dir.path().join("broken.fmu"), |xml| {
        xml.replacen(
            "<Unknown index=\"34\" dependencies=\"2\" dependenciesKind=\"constant\"/>",
            "<Unknown index=\"34\" dependencies=\"2 16 99\" dependenciesKind=\"constant dependent dependent\"/>",
            1,
        )
    });
    let csv = dir.path().join("broken.csv");
    let output = run(&["simulate", text(&fmu), "--output-file", text(&csv)]);
    let message = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{message}");
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(
        message.contains("breaks FMI 2.0's rules (1 error: ")
            && message.contains("dependency 99 is not the index of a variable")
            && !message.contains("\"tau_g\"")
            && message.contains("--no-check runs it anyway"),
        "{message}"
    );
    assert!(!csv.exists(), "a refused run writes no results");
    let (results, _) = simulate(&fmu, &csv, &["--no-check", "--stop-time", "0.2"]);
    assert!(results.lines().count() > 10);
    let output = run(&["info", text(&fmu)]);
    let listing = String::from_utf8_lossy(&output.stdout);
    assert!(
        listing.contains("Problems (1 error, 1 warning;"),
        "{listing}"
    );
    assert!(
        listing
            .lines()
            .any(|l| l.trim_start().starts_with("error") && l.contains("dependency 99")),
        "{listing}"
    );
}
