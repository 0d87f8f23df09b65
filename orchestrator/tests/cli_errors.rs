//! The error paths of the `orchestrator` command line, run as a user runs it: the binary in a
//! child process. Every failure must be one line `orchestrator: error: ...` on stderr that names
//! the problem, exit code 1, nothing on stdout, and never a panic.
//!
//! The broken inputs are made here (zip crate, std::fs) in temporary directories. The cases that
//! need a working FMU (an unknown `--start-value`, a malformed input CSV, a connector the FMU
//! does not have, `info`) use the packaged `target/fmu/CE150.fmu` / `FISC.fmu`; when those are not
//! built (`cargo xtask fmus`) they print a note and check nothing.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(clippy::string_slice)] // tests: a panic is a failed test, slices index known ASCII

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use zip::CompressionMethod;
use zip::write::SimpleFileOptions;

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");
const PREFIX: &str = "orchestrator: error: ";

/// A valid FMI 2.0 Co-Simulation model description (identifier `Lonely`): input `u`, output `y`.
const MODEL_DESCRIPTION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Lonely" guid="{00000000-0000-0000-0000-000000000001}"
    variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Lonely" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="2"/></Outputs></ModelStructure>
</fmiModelDescription>
"#;

fn run(args: &[&str], cwd: &Path) -> Output {
    Command::new(BINARY)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the orchestrator binary runs")
}

/// Checks the failure contract and returns the message after the prefix.
fn expect_one_line_error(output: &Output, what: &str) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        !stderr.contains("panicked") && !stdout.contains("panicked"),
        "{what}: the orchestrator panicked:\n{stderr}"
    );
    assert_eq!(
        output.status.code(),
        Some(1),
        "{what}: expected exit code 1; stderr:\n{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "{what}: expected exactly one stderr line, got:\n{stderr}"
    );
    assert!(
        lines[0].starts_with(PREFIX),
        "{what}: the line does not start with '{PREFIX}': {}",
        lines[0]
    );
    assert!(
        stdout.is_empty(),
        "{what}: nothing belongs on stdout on a failure, got:\n{stdout}"
    );
    lines[0][PREFIX.len()..].to_string()
}

fn assert_mentions(message: &str, words: &[&str]) {
    for word in words {
        assert!(
            message.contains(word),
            "the message does not mention '{word}': {message}"
        );
    }
}

/// Writes a zip of `(name, bytes)` entries (stored, not compressed, so a test can find an
/// entry's bytes in the archive).
fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);
    for (name, data) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(data).unwrap();
    }
    zip.finish().unwrap();
}

/// The platform folder and library extension of this host, as FMI 2.0 names them.
fn platform_binary(identifier: &str) -> String {
    let (platform, extension) = if cfg!(target_os = "windows") {
        ("win64", "dll")
    } else if cfg!(target_os = "macos") {
        ("darwin64", "dylib")
    } else {
        ("linux64", "so")
    };
    format!("binaries/{platform}/{identifier}.{extension}")
}

/// The packaged FMU `name` (`CE150`, `FISC`) if the build has made it; prints a note otherwise.
fn packaged_fmu(name: &str, test: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("target")
        .join("fmu")
        .join(format!("{name}.fmu"));
    if path.exists() {
        Some(path)
    } else {
        println!(
            "note: {test} skipped: {} is missing (run `cargo xtask fmus`)",
            path.display()
        );
        None
    }
}

fn text(path: &Path) -> &str {
    path.to_str().unwrap()
}

// ---------------------------------------------------------------------------------------------
// Broken FMU archives

#[test]
fn a_file_that_is_not_a_zip_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("garbage.fmu"), b"this is not a zip archive").unwrap();
    for command in ["info", "simulate"] {
        let message = expect_one_line_error(&run(&[command, "garbage.fmu"], dir.path()), command);
        assert_mentions(&message, &["garbage.fmu", "zip"]);
    }
}

#[test]
fn a_truncated_zip_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("truncated.fmu");
    let payload = vec![0x5a_u8; 4096];
    write_zip(
        &path,
        &[
            ("modelDescription.xml", MODEL_DESCRIPTION.as_bytes()),
            (&platform_binary("Lonely"), &payload),
        ],
    );
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let message = expect_one_line_error(&run(&["simulate", "truncated.fmu"], dir.path()), "");
    assert_mentions(&message, &["truncated.fmu", "zip"]);
}

#[test]
fn a_zip_entry_with_a_bad_checksum_is_refused() {
    // The archive's directory is intact, but the bytes of modelDescription.xml are damaged:
    // the error must come from the CRC check, not from parsing damaged XML.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("damaged.fmu");
    write_zip(
        &path,
        &[("modelDescription.xml", MODEL_DESCRIPTION.as_bytes())],
    );
    let mut bytes = std::fs::read(&path).unwrap();
    let needle = b"variableNamingConvention";
    let at = bytes
        .windows(needle.len())
        .position(|w| w == needle)
        .expect("a stored entry keeps its text");
    bytes[at..at + needle.len()].copy_from_slice(b"VARIABLENAMINGCONVENTION");
    std::fs::write(&path, &bytes).unwrap();
    let message = expect_one_line_error(&run(&["info", "damaged.fmu"], dir.path()), "");
    assert_mentions(
        &message,
        &["damaged.fmu", "modelDescription.xml", "checksum"],
    );
}

#[test]
fn a_model_description_that_is_not_xml_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_zip(
        &dir.path().join("notxml.fmu"),
        &[
            (
                "modelDescription.xml",
                b"{ \"this\": \"is JSON, not XML\" }",
            ),
            (&platform_binary("Lonely"), b"never loaded"),
        ],
    );
    for command in ["info", "simulate"] {
        let message = expect_one_line_error(&run(&[command, "notxml.fmu"], dir.path()), command);
        assert_mentions(&message, &["notxml.fmu", "modelDescription.xml", "XML"]);
    }
}

#[test]
fn an_fmu_without_a_model_description_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_zip(
        &dir.path().join("nomd.fmu"),
        &[("documentation/index.html", b"<html></html>")],
    );
    let message = expect_one_line_error(&run(&["simulate", "nomd.fmu"], dir.path()), "");
    assert_mentions(&message, &["nomd.fmu", "modelDescription.xml"]);
}

#[test]
fn an_fmu_missing_its_binary_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_zip(
        &dir.path().join("nobinary.fmu"),
        &[("modelDescription.xml", MODEL_DESCRIPTION.as_bytes())],
    );
    let message = expect_one_line_error(&run(&["simulate", "nobinary.fmu"], dir.path()), "");
    // It names the FMU, the binary it looked for, and that there is none.
    assert_mentions(
        &message,
        &["nobinary.fmu", &platform_binary("Lonely"), "binar"],
    );
}

#[test]
fn an_fmu_whose_binary_is_not_a_library_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    write_zip(
        &dir.path().join("badlib.fmu"),
        &[
            ("modelDescription.xml", MODEL_DESCRIPTION.as_bytes()),
            (&platform_binary("Lonely"), b"not an ELF file"),
        ],
    );
    let message = expect_one_line_error(&run(&["simulate", "badlib.fmu"], dir.path()), "");
    assert_mentions(&message, &["cannot load", "Lonely."]);
}

/// `info` reads the model description only (like `fmpy info`): the broken binary that
/// `simulate` refuses does not stop it.
#[test]
fn info_inspects_an_fmu_whose_binary_is_broken() {
    let dir = tempfile::tempdir().unwrap();
    write_zip(
        &dir.path().join("badlib.fmu"),
        &[
            ("modelDescription.xml", MODEL_DESCRIPTION.as_bytes()),
            (&platform_binary("Lonely"), b"not an ELF file"),
        ],
    );
    let output = run(&["info", "badlib.fmu"], dir.path());
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("Lonely"), "{stdout}");
}

#[test]
fn a_missing_fmu_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let message = expect_one_line_error(&run(&["simulate", "absent.fmu"], dir.path()), "");
    assert_mentions(&message, &["absent.fmu", "No such file"]);
}

// ---------------------------------------------------------------------------------------------
// Bad options and inputs on a working FMU

#[test]
fn an_unknown_start_value_variable_is_refused() {
    let Some(ce150) = packaged_fmu("CE150", "an_unknown_start_value_variable_is_refused") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let output = run(
        &[
            "simulate",
            text(&ce150),
            "--stop-time",
            "0.01",
            "--start-value",
            "x[1]=0.1",
            "--start-value",
            "no_such_thing=1",
        ],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "simulate --start-value");
    assert_mentions(
        &message,
        &["--start-value", "no_such_thing", "no such variable"],
    );

    // A value of the wrong type for a known variable.
    let output = run(
        &["simulate", text(&ce150), "--start-value", "tau_g=heavy"],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "a non-number for a Real");
    assert_mentions(&message, &["tau_g", "heavy", "not a number"]);

    // No '=' at all.
    let output = run(
        &["simulate", text(&ce150), "--start-value", "tau_g"],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "no '='");
    assert_mentions(&message, &["NAME=VALUE", "tau_g"]);
}

#[test]
fn an_unknown_start_value_in_a_system_is_refused() {
    if packaged_fmu("CE150", "an_unknown_start_value_in_a_system_is_refused").is_none()
        || packaged_fmu("FISC", "an_unknown_start_value_in_a_system_is_refused").is_none()
    {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let output = run(
        &[
            "scenario",
            "step",
            "--quiet",
            "--start-value",
            "controller.W_q=2",
        ],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "unknown variable of a component");
    assert_mentions(&message, &["W_q", "no such variable"]);

    let output = run(
        &[
            "scenario",
            "step",
            "--quiet",
            "--start-value",
            "rotor.W_h=2",
        ],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "unknown component");
    assert_mentions(&message, &["rotor"]);
}

/// Runs `simulate CE150.fmu --input-file input.csv` on `csv`; returns the error message.
fn input_file_error(ce150: &Path, csv: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("input.csv"), csv).unwrap();
    let output = run(
        &[
            "simulate",
            text(ce150),
            "--stop-time",
            "1",
            "--input-file",
            "input.csv",
        ],
        dir.path(),
    );
    expect_one_line_error(&output, csv)
}

#[test]
fn a_malformed_input_csv_is_refused() {
    let Some(ce150) = packaged_fmu("CE150", "a_malformed_input_csv_is_refused") else {
        return;
    };
    // A cell that is not a number: the line and the column.
    let message = input_file_error(&ce150, "time,u1,u2\n0,0,0\n0.5,0.3,zero\n1,1,1\n");
    assert_mentions(&message, &["input.csv:3", "u2", "zero", "not a number"]);
    // A short row.
    let message = input_file_error(&ce150, "time,u1,u2\n0,0,0\n0.5,0.3\n");
    assert_mentions(&message, &["input.csv:3", "2 values", "3 columns"]);
    // Time going backwards.
    let message = input_file_error(&ce150, "time,u1\n0,0\n1,1\n0.5,2\n");
    assert_mentions(&message, &["input.csv:4", "0.5", "decrease"]);
    // A column that feeds nothing (named by the column; the message does not name the file).
    let message = input_file_error(&ce150, "time,u1,rotor_speed\n0,0,1\n1,1,1\n");
    assert_mentions(&message, &["rotor_speed", "feeds nothing"]);
}

#[test]
fn a_missing_input_csv_is_refused() {
    let Some(ce150) = packaged_fmu("CE150", "a_missing_input_csv_is_refused") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let output = run(
        &["simulate", text(&ce150), "--input-file", "absent.csv"],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "");
    assert_mentions(&message, &["absent.csv", "No such file"]);
}

#[test]
fn stop_before_start_is_refused() {
    let Some(ce150) = packaged_fmu("CE150", "stop_before_start_is_refused") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let output = run(
        &[
            "simulate",
            text(&ce150),
            "--start-time",
            "2",
            "--stop-time",
            "1",
        ],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "");
    assert_mentions(&message, &["stop time", "start time"]);
}

// ---------------------------------------------------------------------------------------------
// Systems and scenarios

/// The 1-based line of the first line of `text` that contains `needle`, as `FILE:LINE`.
fn located(file: &str, text: &str, needle: &str) -> String {
    let line = text
        .lines()
        .position(|l| l.contains(needle))
        .expect("the needle is in the text")
        + 1;
    format!("{file}:{line}")
}

/// A one-component system whose connection is given by `connection` (an `<ssd:Connection .../>`
/// line) and whose plant declares the connectors `u1` (input) and `x[1]` (output).
fn one_component_ssd(connection: &str, input_connector: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="broken">
  <ssd:System name="broken">
    <ssd:Elements>
      <ssd:Component name="plant" source="CE150.fmu">
        <ssd:Connectors>
          <ssd:Connector name="{input_connector}" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x[1]" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      {connection}
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"#
    )
}

#[test]
fn a_connection_to_an_unknown_component_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let ssd = one_component_ssd(
        r#"<ssd:Connection startElement="plant" startConnector="x[1]" endElement="ghost" endConnector="u1"/>"#,
        "u1",
    );
    std::fs::write(dir.path().join("dangling.ssd"), &ssd).unwrap();
    // No FMU is needed: the structure is checked before any FMU is looked for.
    let output = run(&["run", "dangling.ssd", "--stop-time", "0.01"], dir.path());
    let message = expect_one_line_error(&output, "unknown component");
    // The file, the line of the connection, the element and the name.
    let at = located("dangling.ssd", &ssd, "<ssd:Connection ");
    assert_mentions(&message, &[&at, "Connection", "ghost", "unknown component"]);
}

#[test]
fn a_connection_to_an_undeclared_connector_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let ssd = one_component_ssd(
        r#"<ssd:Connection startElement="plant" startConnector="x[1]" endElement="plant" endConnector="u9"/>"#,
        "u1",
    );
    std::fs::write(dir.path().join("dangling.ssd"), &ssd).unwrap();
    let output = run(&["run", "dangling.ssd", "--stop-time", "0.01"], dir.path());
    let message = expect_one_line_error(&output, "undeclared connector");
    let at = located("dangling.ssd", &ssd, "<ssd:Connection ");
    assert_mentions(&message, &[&at, "dangling", "plant.u9", "not declared"]);
}

#[test]
fn a_connector_the_fmu_does_not_have_is_refused() {
    let Some(ce150) = packaged_fmu("CE150", "a_connector_the_fmu_does_not_have_is_refused") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let ssd = one_component_ssd(
        r#"<ssd:Connection startElement="plant" startConnector="x[1]" endElement="plant" endConnector="u7"/>"#,
        "u7",
    );
    std::fs::write(dir.path().join("phantom.ssd"), &ssd).unwrap();
    let fmu = format!("plant={}", text(&ce150));
    let output = run(
        &["run", "phantom.ssd", "--stop-time", "0.01", "--fmu", &fmu],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "connector not in the FMU");
    let at = located("phantom.ssd", &ssd, "name=\"u7\"");
    assert_mentions(&message, &[&at, "plant.u7", "no variable"]);
}

#[test]
fn a_system_file_that_is_not_xml_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("system.ssd"),
        "<ssd:System name=\"x\"><unclosed>",
    )
    .unwrap();
    let output = run(&["run", "system.ssd"], dir.path());
    let message = expect_one_line_error(&output, "");
    assert_mentions(&message, &["system.ssd:1", "XML", "unclosed"]);
}

#[test]
fn an_unknown_scenario_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let message = expect_one_line_error(
        &run(&["scenario", "loop-the-loop", "--quiet"], dir.path()),
        "",
    );
    // It names the scenario and lists the ones there are.
    assert_mentions(
        &message,
        &[
            "loop-the-loop",
            "step",
            "track-sine",
            "track-square",
            "disturbance-step",
            "disturbance-sine",
        ],
    );
}

#[test]
fn an_unknown_preset_is_refused() {
    if packaged_fmu("FISC", "an_unknown_preset_is_refused").is_none()
        || packaged_fmu("CE150", "an_unknown_preset_is_refused").is_none()
    {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let output = run(
        &["scenario", "step", "--preset", "aggressive", "--quiet"],
        dir.path(),
    );
    let message = expect_one_line_error(&output, "");
    assert_mentions(&message, &["aggressive", "paper", "robust"]);
}

// ---------------------------------------------------------------------------------------------
// info on a working FMU

#[test]
fn info_lists_the_plant_variables() {
    let Some(ce150) = packaged_fmu("CE150", "info_lists_the_plant_variables") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let output = run(&["info", text(&ce150)], dir.path());
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    // The variable table: name first, then causality.
    let row = |name: &str| {
        stdout
            .lines()
            .map(str::split_whitespace)
            .find_map(|mut words| {
                (words.next() == Some(name)).then(|| words.next().unwrap_or("").to_string())
            })
    };
    assert_eq!(row("u1").as_deref(), Some("input"), "{stdout}");
    assert_eq!(row("u2").as_deref(), Some("input"), "{stdout}");
    for i in 1..=9 {
        assert_eq!(
            row(&format!("x[{i}]")).as_deref(),
            Some("output"),
            "{stdout}"
        );
    }
    assert_eq!(row("tau_g").as_deref(), Some("parameter"), "{stdout}");
    assert!(stdout.contains("CE150"), "{stdout}");
    assert!(stdout.contains("2.0"), "the FMI version: {stdout}");
    assert!(stdout.contains("Co-Simulation"), "{stdout}");
    // No problems reported on our own FMU.
    assert!(!stdout.contains("Problems"), "{stdout}");
}
