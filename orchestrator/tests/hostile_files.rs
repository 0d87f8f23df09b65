//! Hostile files and signals, run as a user runs the `orchestrator` binary (issue 11 items 1, 5, 6
//! and 7): `.ssp` zip bombs, devices and FIFOs given as files, a run killed by a signal, model
//! descriptions that break FMI 2.0's rules. Each child runs with `TMPDIR` pointed at a fresh
//! directory, which must be empty again when it ends; a child that does not end within its time
//! limit fails the test (it would be a hang).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use zip::CompressionMethod;
use zip::write::SimpleFileOptions;

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");
const PREFIX: &str = "orchestrator: error: ";
/// Far more than any of these commands needs; reaching it means the command hangs.
const TIME_LIMIT: Duration = Duration::from_secs(60);

/// A fresh `TMPDIR` for one child.
struct TempRoot(tempfile::TempDir);

impl TempRoot {
    fn new() -> Self {
        Self(tempfile::tempdir().unwrap())
    }

    fn path(&self) -> &Path {
        self.0.path()
    }

    /// What the child left in its temporary directory.
    fn leftovers(&self) -> Vec<String> {
        std::fs::read_dir(self.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    }
}

fn spawn(args: &[&str], tmp: &TempRoot) -> Child {
    Command::new(BINARY)
        .args(args)
        .env("TMPDIR", tmp.path())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the orchestrator binary runs")
}

/// Waits for `child` at most [`TIME_LIMIT`]; kills it and fails if it takes longer.
fn wait(mut child: Child, what: &str) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what}: the orchestrator did not finish within {TIME_LIMIT:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// Runs the binary with a fresh `TMPDIR`, expects the one-line failure, checks that nothing was
/// left in `TMPDIR` and returns the message.
fn refused(args: &[&str], what: &str) -> String {
    let tmp = TempRoot::new();
    let output = wait(spawn(args, &tmp), what);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!stderr.contains("panicked"), "{what}: panicked:\n{stderr}");
    assert_eq!(output.status.code(), Some(1), "{what}: stderr:\n{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(
        lines.len(),
        1,
        "{what}: one stderr line expected:\n{stderr}"
    );
    let message = lines[0]
        .strip_prefix(PREFIX)
        .unwrap_or_else(|| panic!("{what}: {}", lines[0]));
    assert_eq!(
        tmp.leftovers(),
        Vec::<String>::new(),
        "{what}: temporary files left behind"
    );
    message.to_string()
}

fn assert_mentions(message: &str, words: &[&str]) {
    for word in words {
        assert!(
            message.contains(word),
            "the message does not mention '{word}': {message}"
        );
    }
}

fn text(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn workspace_file(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
}

/// The packaged file (`target/fmu/NAME`) if the build has made it; prints a note otherwise.
fn packaged(name: &str, test: &str) -> Option<PathBuf> {
    let path = workspace_file("target/fmu").join(name);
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

// ---------------------------------------------------------------------------------------------
// Item 1: .ssp zip bombs

const TINY_SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    version="1.0" name="bomb"><ssd:System name="bomb"/></ssd:SystemStructureDescription>
"#;

/// A zip (in memory) of `(name, bytes)` entries, deflated.
fn zip_bytes(entries: &[(&str, &[u8])]) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    for (name, data) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(data).unwrap();
    }
    zip.finish().unwrap().into_inner()
}

/// Rewrites the declared uncompressed size of entry `name`, in its local header and in the
/// central directory, as a forger would.
fn forge_declared_size(zip: &mut [u8], name: &str, size: u32) {
    let mut patched = 0;
    let mut i = 0;
    while i + 46 <= zip.len() {
        let (signature, size_at, name_length_at, name_at) = match &zip[i..i + 4] {
            b"PK\x03\x04" => ("local", 22, 26, 30),
            b"PK\x01\x02" => ("central", 24, 28, 46),
            _ => {
                i += 1;
                continue;
            }
        };
        let name_length = usize::from(u16::from_le_bytes([
            zip[i + name_length_at],
            zip[i + name_length_at + 1],
        ]));
        if zip.get(i + name_at..i + name_at + name_length) == Some(name.as_bytes()) {
            zip[i + size_at..i + size_at + 4].copy_from_slice(&size.to_le_bytes());
            patched += 1;
            let _ = signature;
        }
        i += 4;
    }
    assert_eq!(patched, 2, "entry {name} found in both headers");
}

#[test]
fn an_ssp_that_declares_more_than_4_gib_is_refused_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut zip = zip_bytes(&[
        ("SystemStructure.ssd", TINY_SSD.as_bytes()),
        ("resources/a.bin", &[0u8; 4096]),
        ("resources/b.bin", &[0u8; 4096]),
    ]);
    // Two entries of 3.75 GiB each, as a 4.5 GiB bomb declares itself.
    forge_declared_size(&mut zip, "resources/a.bin", 0xF000_0000);
    forge_declared_size(&mut zip, "resources/b.bin", 0xF000_0000);
    let ssp = dir.path().join("bomb.ssp");
    std::fs::write(&ssp, zip).unwrap();
    let message = refused(&["run", text(&ssp)], "huge .ssp");
    assert_mentions(
        &message,
        &["bomb.ssp", "resources/b.bin", "more than 4 GiB"],
    );
}

#[test]
fn an_ssp_entry_that_inflates_past_its_header_is_refused_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut zip = zip_bytes(&[
        ("SystemStructure.ssd", TINY_SSD.as_bytes()),
        ("resources/liar.bin", &vec![0u8; 1 << 20]),
    ]);
    // The header says 1000 bytes; the data inflates to 1 MiB.
    forge_declared_size(&mut zip, "resources/liar.bin", 1000);
    let ssp = dir.path().join("liar.ssp");
    std::fs::write(&ssp, zip).unwrap();
    let message = refused(&["run", text(&ssp)], "lying .ssp");
    assert_mentions(&message, &["liar.ssp", "resources/liar.bin"]);
    assert!(
        message.contains("more data than its header declares")
            || message.contains("checksum")
            || message.contains("CRC"),
        "{message}"
    );
}

#[test]
fn an_ssp_entry_that_escapes_is_refused_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let zip = zip_bytes(&[
        ("SystemStructure.ssd", TINY_SSD.as_bytes()),
        ("../escaped.txt", b"outside"),
    ]);
    let ssp = dir.path().join("escape.ssp");
    std::fs::write(&ssp, zip).unwrap();
    let message = refused(&["run", text(&ssp)], "escaping .ssp");
    assert_mentions(&message, &["escape.ssp", "../escaped.txt", ".."]);
    assert!(!dir.path().join("escaped.txt").exists());
}

// ---------------------------------------------------------------------------------------------
// Item 5: devices and FIFOs

#[cfg(target_os = "linux")]
#[test]
fn dev_zero_is_refused_as_system_fmu_and_input() {
    let message = refused(&["run", "/dev/zero"], "run /dev/zero");
    assert_mentions(&message, &["/dev/zero", "character device"]);
    let message = refused(&["simulate", "/dev/zero"], "simulate /dev/zero");
    assert_mentions(&message, &["/dev/zero", "character device"]);
    let message = refused(&["info", "/dev/zero"], "info /dev/zero");
    assert_mentions(&message, &["/dev/zero", "character device"]);
    let Some(ce150) = packaged("CE150.fmu", "dev_zero_is_refused_as_input") else {
        return;
    };
    let message = refused(
        &[
            "simulate",
            text(&ce150),
            "--stop-time",
            "0.01",
            "--input-file",
            "/dev/zero",
        ],
        "--input-file /dev/zero",
    );
    assert_mentions(&message, &["/dev/zero", "character device"]);
}

/// Makes a FIFO with the system's `mkfifo`.
#[cfg(unix)]
fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success(), "mkfifo {}", path.display());
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_as_fmu_and_as_system_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe.fmu");
    mkfifo(&fifo);
    let message = refused(&["simulate", text(&fifo)], "simulate FIFO");
    assert_mentions(&message, &["pipe.fmu", "FIFO"]);
    let fifo = dir.path().join("pipe.ssd");
    mkfifo(&fifo);
    let message = refused(&["run", text(&fifo)], "run FIFO");
    assert_mentions(&message, &["pipe.ssd", "FIFO"]);
}

#[cfg(unix)]
#[test]
fn a_fifo_as_a_component_fmu_or_parameter_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    mkfifo(&dir.path().join("Pipe.fmu"));
    mkfifo(&dir.path().join("values.ssv"));
    let ssd = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    version="1.0" name="pipes">
  <ssd:System name="pipes">
    <ssd:Elements><ssd:Component name="pipe" source="Pipe.fmu"/></ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>
"#;
    std::fs::write(dir.path().join("pipes.ssd"), ssd).unwrap();
    let message = refused(
        &["run", text(&dir.path().join("pipes.ssd"))],
        "component FIFO",
    );
    assert_mentions(&message, &["Pipe.fmu", "FIFO"]);
    let with_binding = ssd.replace(
        r#"<ssd:System name="pipes">"#,
        r#"<ssd:System name="pipes"><ssd:ParameterBindings><ssd:ParameterBinding source="values.ssv"/></ssd:ParameterBindings>"#,
    );
    std::fs::write(dir.path().join("bound.ssd"), with_binding).unwrap();
    let message = refused(
        &["run", text(&dir.path().join("bound.ssd"))],
        "parameter FIFO",
    );
    assert_mentions(&message, &["values.ssv", "FIFO"]);
}

#[test]
fn an_extracted_fmu_directory_is_simulated_in_place() {
    let Some(ce150) = packaged("CE150.fmu", "an_extracted_fmu_directory") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let extracted = dir.path().join("CE150");
    zip::ZipArchive::new(std::fs::File::open(&ce150).unwrap())
        .unwrap()
        .extract(&extracted)
        .unwrap();
    let run_to = |fmu: &Path, csv: &Path| {
        let tmp = TempRoot::new();
        let args = [
            "-q",
            "simulate",
            text(fmu),
            "--stop-time",
            "0.1",
            "--output-file",
            text(csv),
        ];
        let output = wait(spawn(&args, &tmp), "simulate");
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        // Nothing is left behind either way.
        assert_eq!(tmp.leftovers().len(), 0);
        std::fs::read_to_string(csv).unwrap()
    };
    let from_dir = run_to(&extracted, &dir.path().join("dir.csv"));
    let from_archive = run_to(&ce150, &dir.path().join("archive.csv"));
    assert!(from_dir.lines().count() > 10);
    assert_eq!(from_dir, from_archive);
}

// ---------------------------------------------------------------------------------------------
// Item 6: signals

/// Starts a long system run (`run`, which streams and keeps nothing in memory, so 10^7 steps are
/// allowed), waits until it has extracted its system and FMUs, sends `signal` with `kill`, and
/// checks that it exits with 128 + the signal's number and removes them.
#[cfg(unix)]
fn killed_run_cleans_up(signal: &str, number: i32) {
    let Some(ssp) = packaged("ce150-fisc.ssp", "killed_run_cleans_up") else {
        return;
    };
    let tmp = TempRoot::new();
    let child = spawn(&["-q", "run", text(&ssp), "--stop-time", "1e4"], &tmp);
    // The system and its two FMUs are extracted before the run starts.
    let start = Instant::now();
    while tmp.leftovers().len() < 3 {
        assert!(
            start.elapsed() < TIME_LIMIT,
            "the run never extracted its files: {:?}",
            tmp.leftovers()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let output = wait(child, signal);
    assert_eq!(
        output.status.code(),
        Some(128 + number),
        "{signal}: stderr:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(
        tmp.leftovers(),
        Vec::<String>::new(),
        "{signal}: extraction directories left behind"
    );
}

#[cfg(unix)]
#[test]
fn sigterm_mid_run_removes_the_extraction_dirs() {
    killed_run_cleans_up("TERM", 15);
}

#[cfg(unix)]
#[test]
fn sigint_mid_run_removes_the_extraction_dirs() {
    killed_run_cleans_up("INT", 2);
}

#[cfg(unix)]
#[test]
fn sighup_mid_run_removes_the_extraction_dirs() {
    killed_run_cleans_up("HUP", 1);
}

// ---------------------------------------------------------------------------------------------
// Item 7: model descriptions that fail check()

/// A valid FMI 2.0 CS model description (identifier `Lonely`): input `u`, output `y`.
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

/// Writes `NAME.fmu` holding only `model_description` (no binary).
fn fmu_with(dir: &Path, name: &str, model_description: &str) -> PathBuf {
    let path = dir.join(format!("{name}.fmu"));
    std::fs::write(
        &path,
        zip_bytes(&[("modelDescription.xml", model_description.as_bytes())]),
    )
    .unwrap();
    path
}

#[test]
fn model_descriptions_that_break_the_rules_are_refused_unless_no_check() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "index0",
            MODEL_DESCRIPTION.replace(r#"<Unknown index="2"/>"#, r#"<Unknown index="0"/>"#),
            "index=0",
        ),
        (
            "indexmax",
            MODEL_DESCRIPTION.replace(
                r#"<Unknown index="2"/>"#,
                r#"<Unknown index="4294967295"/>"#,
            ),
            "index=4294967295",
        ),
        (
            "duplicate",
            MODEL_DESCRIPTION.replace(r#"name="u""#, r#"name="y""#),
            "\"y\"",
        ),
        (
            "declared",
            MODEL_DESCRIPTION.replace(
                r#"<Real start="0"/></ScalarVariable>
    <ScalarVariable name="y""#,
                r#"<Real declaredType="Nowhere" start="0"/></ScalarVariable>
    <ScalarVariable name="y""#,
            ),
            "Nowhere",
        ),
    ];
    for (name, model_description, problem) in &cases {
        assert_ne!(
            model_description, MODEL_DESCRIPTION,
            "{name}: the edit applies"
        );
        let fmu = fmu_with(dir.path(), name, model_description);
        let message = refused(&["simulate", text(&fmu)], name);
        assert_mentions(&message, &["breaks FMI 2.0's rules", problem, "--no-check"]);
        // With --no-check the check is skipped: the next thing that fails is the missing binary.
        let message = refused(&["simulate", "--no-check", text(&fmu)], name);
        assert!(
            !message.contains("breaks FMI 2.0's rules") && message.contains("binaries/"),
            "{name} with --no-check: {message}"
        );
    }
    // The valid description passes the check (and fails on its missing binary), and so does
    // one with only warnings: an input and an output on one value reference, which FMPy and
    // fmusim take.
    let alias = MODEL_DESCRIPTION.replace(r#"valueReference="0""#, r#"valueReference="1""#);
    assert_ne!(alias, MODEL_DESCRIPTION);
    for (name, model_description) in [("valid", MODEL_DESCRIPTION.to_owned()), ("alias", alias)] {
        let fmu = fmu_with(dir.path(), name, &model_description);
        let message = refused(&["simulate", text(&fmu)], name);
        assert!(
            message.contains("binaries/") && !message.contains("breaks FMI 2.0's rules"),
            "{name}: {message}"
        );
    }
}

/// CE150.fmu with one more variable named like an existing one: refused by `simulate`, `run`,
/// `scenario`; `--no-check` runs it, to the same results as the original FMU.
#[test]
fn a_real_fmu_with_a_duplicate_name_runs_only_with_no_check() {
    let Some(ce150) = packaged("CE150.fmu", "a_real_fmu_with_a_duplicate_name") else {
        return;
    };
    let Some(fisc) = packaged("FISC.fmu", "a_real_fmu_with_a_duplicate_name") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("CE150.fmu");
    let mut archive = zip::ZipArchive::new(std::fs::File::open(&ce150).unwrap()).unwrap();
    let mut writer = zip::ZipWriter::new(std::fs::File::create(&broken).unwrap());
    for index in 0..archive.len() {
        let mut entry = archive.by_index(index).unwrap();
        let name = entry.name().to_string();
        let mut data = Vec::new();
        std::io::Read::read_to_end(&mut entry, &mut data).unwrap();
        if name == "modelDescription.xml" {
            let xml = String::from_utf8(data).unwrap();
            // Appended last, so that no ModelStructure index moves.
            let xml = xml.replacen(
                "</ModelVariables>",
                r#"<ScalarVariable name="x[1]" valueReference="99999" causality="local" variability="continuous"><Real/></ScalarVariable></ModelVariables>"#,
                1,
            );
            data = xml.into_bytes();
        }
        if entry.is_dir() {
            writer
                .add_directory(name, SimpleFileOptions::default())
                .unwrap();
        } else {
            writer
                .start_file(name, SimpleFileOptions::default())
                .unwrap();
            writer.write_all(&data).unwrap();
        }
    }
    writer.finish().unwrap();

    let message = refused(
        &["simulate", text(&broken), "--stop-time", "0.1"],
        "simulate duplicate",
    );
    assert_mentions(&message, &["CE150.fmu", "x[1]", "--no-check"]);
    let plant = format!("plant={}", text(&broken));
    let controller = format!("controller={}", text(&fisc));
    let study = ["--fmu", &plant, "--fmu", &controller, "--stop-time", "0.1"];
    let system = workspace_file("systems/ce150-fisc.ssd");
    let mut args = vec!["run", text(&system)];
    args.extend(study);
    let message = refused(&args, "run duplicate");
    assert_mentions(&message, &["CE150.fmu", "x[1]"]);
    let mut args = vec!["scenario", "step"];
    args.extend(study);
    let message = refused(&args, "scenario duplicate");
    assert_mentions(&message, &["CE150.fmu", "x[1]"]);
    let mut args = vec!["compare", "step", "--controller", "fisc"];
    args.extend(study);
    let message = refused(&args, "compare duplicate");
    assert_mentions(&message, &["CE150.fmu", "x[1]"]);
    // --no-check gets the study commands past the check; the resolver then meets the second
    // x[1] (a local), which the system connects as the plant's output.
    let mut args = vec!["scenario", "step", "--no-check"];
    args.extend(study);
    let message = refused(&args, "scenario --no-check");
    assert!(!message.contains("breaks FMI 2.0's rules"), "{message}");
    assert_mentions(&message, &["plant.x[1]", "causality=\"local\""]);

    // --no-check: the same numbers as the FMU it was copied from.
    let run_to = |fmu: &Path, csv: &Path| {
        let tmp = TempRoot::new();
        let output = wait(
            spawn(
                &[
                    "-q",
                    "simulate",
                    "--no-check",
                    text(fmu),
                    "--stop-time",
                    "0.1",
                    "--output-file",
                    text(csv),
                ],
                &tmp,
            ),
            "simulate --no-check",
        );
        assert!(
            output.status.success(),
            "{}",
            String::from_utf8_lossy(&output.stderr)
        );
        std::fs::read_to_string(csv).unwrap()
    };
    let unchecked = run_to(&broken, &dir.path().join("unchecked.csv"));
    let original = run_to(&ce150, &dir.path().join("original.csv"));
    assert!(unchecked.lines().count() > 10);
    assert_eq!(unchecked, original);
}
