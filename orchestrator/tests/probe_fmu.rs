//! Issue 12 and issue 11 items 3 and 13, end to end through the binary, with a small C FMU
//! (`tests/data/probe/probe.c`) compiled here with `cc` and packed with a model description
//! written here: tolerance handling, an FMU without the FMU-state functions, capability flags,
//! output selection with patterns, the warning line, fmi2Discard with fmi2Terminated, and a run
//! that streams without bound.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
// The probe is packed as a linux64 binary.
#![cfg(all(target_os = "linux", target_pointer_width = "64"))]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use zip::write::SimpleFileOptions;

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");

/// How the model description of one probe FMU reads.
#[derive(Default, Clone)]
struct Flags {
    /// `<DefaultExperiment tolerance=...>`.
    tolerance: Option<&'static str>,
    only_once: bool,
    fixed_step_only: bool,
    needs_execution_tool: bool,
    /// Declares canGetAndSetFMUstate="true" although the library lacks the functions.
    claims_state: bool,
}

fn model_description(flags: &Flags) -> String {
    let experiment = match flags.tolerance {
        Some(t) => format!(
            r#"<DefaultExperiment startTime="0" stopTime="1" stepSize="0.1" tolerance="{t}"/>"#
        ),
        None => r#"<DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>"#.to_string(),
    };
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Probe" guid="{{0e5f1d7c-0000-4000-8000-000000000012}}"
    variableNamingConvention="structured">
  <CoSimulation modelIdentifier="Probe" canHandleVariableCommunicationStepSize="{variable}"
    canGetAndSetFMUstate="{state}" canSerializeFMUstate="false"
    canBeInstantiatedOnlyOncePerProcess="{once}" needsExecutionTool="{tool}"/>
  {experiment}
  <ModelVariables>
    <ScalarVariable name="tol" valueReference="0" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="x[1]" valueReference="1" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="x[2]" valueReference="2" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="x[10]" valueReference="3" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="y" valueReference="4" causality="output" variability="continuous"><Real/></ScalarVariable>
    <ScalarVariable name="u" valueReference="5" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="stop_at" valueReference="6" causality="parameter" variability="fixed"><Real start="9"/></ScalarVariable>
    <ScalarVariable name="warn_at" valueReference="7" causality="parameter" variability="fixed"><Real start="-1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/><Unknown index="2"/><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/></Outputs>
    <InitialUnknowns><Unknown index="1"/><Unknown index="2"/><Unknown index="3"/><Unknown index="4"/><Unknown index="5"/></InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#,
        variable = !flags.fixed_step_only,
        state = flags.claims_state,
        once = flags.only_once,
        tool = flags.needs_execution_tool,
    )
}

/// The probe's shared library, compiled once per test process.
fn library() -> &'static Path {
    static LIBRARY: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    LIBRARY.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("orchestrator-probe-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join("Probe.so");
        let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/probe/probe.c");
        let status = Command::new("cc")
            .args(["-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-o"])
            .arg(&out)
            .arg(&source)
            .status()
            .expect("cc runs");
        assert!(status.success(), "compiling {}", source.display());
        out
    })
}

/// Packs a probe FMU with these flags into `dir/Probe.fmu`.
fn probe_fmu(dir: &Path, flags: &Flags) -> PathBuf {
    let path = dir.join("Probe.fmu");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    let options = SimpleFileOptions::default();
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(model_description(flags).as_bytes()).unwrap();
    zip.start_file("binaries/linux64/Probe.so", options)
        .unwrap();
    zip.write_all(&std::fs::read(library()).unwrap()).unwrap();
    zip.finish().unwrap();
    path
}

fn run(args: &[&str]) -> Output {
    Command::new(BINARY).args(args).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The CSV `simulate` writes to stdout, as rows of fields.
fn csv_rows(output: &Output) -> Vec<Vec<String>> {
    assert!(
        output.status.success(),
        "exit {:?}: {}",
        output.status,
        text(&output.stderr)
    );
    text(&output.stdout)
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

fn column(rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let j = rows[0]
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("{name} in {:?}", rows[0]));
    rows[1..].iter().map(|r| r[j].parse().unwrap()).collect()
}

#[test]
fn the_tolerance_comes_from_the_option_else_the_default_experiment_else_none() {
    let dir = tempfile::tempdir().unwrap();
    let with = probe_fmu(
        dir.path(),
        &Flags {
            tolerance: Some("1e-7"),
            ..Flags::default()
        },
    );
    let f = with.to_str().unwrap();
    // The DefaultExperiment's.
    let rows = csv_rows(&run(&["simulate", f, "--stop-time", "0.3"]));
    assert!(column(&rows, "tol").iter().all(|&t| t == 1e-7), "{rows:?}");
    // The option wins.
    let output = run(&[
        "simulate",
        f,
        "--stop-time",
        "0.3",
        "--relative-tolerance",
        "0.001",
    ]);
    assert!(
        text(&output.stderr).contains("relative tolerance 0.001 (--relative-tolerance)"),
        "{}",
        text(&output.stderr)
    );
    assert!(column(&csv_rows(&output), "tol").iter().all(|&t| t == 1e-3));
    // None: not defined (toleranceDefined = false), as FMPy.
    let other = tempfile::tempdir().unwrap();
    let without = probe_fmu(other.path(), &Flags::default());
    let output = run(&["simulate", without.to_str().unwrap(), "--stop-time", "0.3"]);
    assert!(
        text(&output.stderr).contains("relative tolerance not defined"),
        "{}",
        text(&output.stderr)
    );
    assert!(column(&csv_rows(&output), "tol").iter().all(|&t| t == -1.0));
    // The call itself: toleranceDefined = 1 with the value.
    let output = run(&["simulate", f, "--stop-time", "0.1", "--log-fmi-calls"]);
    let log = text(&output.stderr);
    assert!(
        log.contains("toleranceDefined=1") && log.contains("tolerance=1e-07"),
        "{log}"
    );
}

#[test]
fn an_fmu_without_the_state_functions_loads_and_runs() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = probe_fmu(dir.path(), &Flags::default());
    let rows = csv_rows(&run(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--stop-time",
        "1",
    ]));
    assert_eq!(column(&rows, "x[1]").last(), Some(&1.0));
    assert_eq!(rows.len(), 12);

    // The importer refuses the state calls naming the flag, without calling anything.
    let fmu = fmi_import::Fmu::open(&fmu).unwrap();
    assert!(fmu.functions().fmi2GetFMUstate.is_none());
    let mut instance = fmi_import::Instance::instantiate(&fmu, "probe", false, false).unwrap();
    let error = instance.get_fmu_state().unwrap_err().to_string();
    assert!(error.contains("canGetAndSetFMUstate"), "{error}");
    let error = instance
        .deserialize_fmu_state(&[0; 8])
        .unwrap_err()
        .to_string();
    assert!(error.contains("canSerializeFMUstate"), "{error}");

    // Declaring the capability without the functions is refused at load.
    let other = tempfile::tempdir().unwrap();
    let lying = probe_fmu(
        other.path(),
        &Flags {
            claims_state: true,
            ..Flags::default()
        },
    );
    let error = fmi_import::Fmu::open(&lying).unwrap_err().to_string();
    assert!(
        error.contains("does not export fmi2GetFMUstate") && error.contains("canGetAndSetFMUstate"),
        "{error}"
    );
}

#[test]
fn capability_flags_give_clear_refusals() {
    let dir = tempfile::tempdir().unwrap();
    let once = probe_fmu(
        dir.path(),
        &Flags {
            only_once: true,
            ..Flags::default()
        },
    );
    let fmu = fmi_import::Fmu::open(&once).unwrap();
    let first = fmi_import::Instance::instantiate(&fmu, "a", false, false).unwrap();
    let error = fmi_import::Instance::instantiate(&fmu, "b", false, false)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("canBeInstantiatedOnlyOncePerProcess"),
        "{error}"
    );
    drop(first);
    fmi_import::Instance::instantiate(&fmu, "c", false, false).unwrap();

    let other = tempfile::tempdir().unwrap();
    let fixed = probe_fmu(
        other.path(),
        &Flags {
            fixed_step_only: true,
            ..Flags::default()
        },
    );
    let f = fixed.to_str().unwrap();
    // 0.25 s in steps of 0.1: the last step would be shorter.
    let output = run(&[
        "simulate",
        f,
        "--stop-time",
        "0.25",
        "--output-interval",
        "0.1",
    ]);
    assert_eq!(output.status.code(), Some(1));
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("canHandleVariableCommunicationStepSize=\"false\""),
        "{stderr}"
    );
    // A whole number of steps runs.
    assert!(
        run(&[
            "simulate",
            f,
            "--stop-time",
            "0.3",
            "--output-interval",
            "0.1"
        ])
        .status
        .success()
    );
}

#[test]
fn output_variables_select_by_name_and_by_pattern_with_literal_brackets() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = probe_fmu(dir.path(), &Flags::default());
    let f = fmu.to_str().unwrap();
    let header = |selection: &[&str]| {
        let mut args = vec!["simulate", f, "--stop-time", "0.2", "--output-variables"];
        args.extend_from_slice(selection);
        csv_rows(&run(&args))[0].clone()
    };
    assert_eq!(header(&["x[*]"]), ["time", "x[1]", "x[2]", "x[10]"]);
    assert_eq!(header(&["x[?]"]), ["time", "x[1]", "x[2]"]);
    // `[1]` is literal: not a character class.
    assert_eq!(header(&["x[1]"]), ["time", "x[1]"]);
    assert_eq!(header(&["y", "x[1]", "y"]), ["time", "y", "x[1]"]);
    assert_eq!(
        header(&["*"]),
        ["time", "tol", "x[1]", "x[2]", "x[10]", "y"]
    );
    // An input is selected by name (it records the value it is given).
    assert_eq!(header(&["u", "?"]), ["time", "u", "y"]);
    let output = run(&["simulate", f, "--output-variables", "z*"]);
    assert_eq!(output.status.code(), Some(1));
    assert!(
        text(&output.stderr).contains("'Probe.z*' matches no recorded variable"),
        "{}",
        text(&output.stderr)
    );
}

#[test]
fn a_run_whose_fmu_logged_warnings_ends_with_a_warning_line() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = probe_fmu(dir.path(), &Flags::default());
    let f = fmu.to_str().unwrap();
    let output = run(&[
        "simulate",
        f,
        "--stop-time",
        "1",
        "--start-value",
        "warn_at=0.5",
    ]);
    let stderr = text(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let line = stderr
        .lines()
        .find(|l| l.contains("the FMUs logged"))
        .unwrap_or_else(|| panic!("{stderr}"));
    // Steps from 0.5, 0.6, ..., 0.9: five warnings.
    assert!(
        line.contains("logged 5 warning or error messages"),
        "{line}"
    );
    assert!(line.contains("probe warning at t = 0.5"), "{line}");
    let quiet = run(&["-q", "simulate", f, "--stop-time", "1"]);
    assert!(text(&quiet.stderr).is_empty(), "{}", text(&quiet.stderr));
}

#[test]
fn a_discard_with_terminated_ends_the_run_keeping_the_results() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = probe_fmu(dir.path(), &Flags::default());
    let out = dir.path().join("out.csv");
    let output = run(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--stop-time",
        "20",
        "--output-interval",
        "0.5",
        "--output-file",
        out.to_str().unwrap(),
    ]);
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains("Probe asked to end the simulation at t = 9"),
        "{stderr}"
    );
    assert!(stderr.contains("stop_at 9 reached"), "{stderr}");
    let written = std::fs::read_to_string(&out).unwrap();
    let last = written.lines().last().unwrap();
    assert!(last.starts_with("9.0,"), "{last}");
    assert_eq!(written.lines().count(), 1 + 19);
}

/// Issue 11 item 3: a run of 10^9 steps starts at once and streams (it used to abort allocating
/// its columns); it is stopped after a while, its memory small and its file growing.
#[test]
fn a_billion_step_run_streams_with_bounded_memory() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = probe_fmu(dir.path(), &Flags::default());
    let out = dir.path().join("long.csv");
    let mut child = Command::new(BINARY)
        .args([
            "-q",
            "simulate",
            fmu.to_str().unwrap(),
            "--stop-time",
            "1e6",
            "--output-interval",
            "1e-3",
            "--start-value",
            "stop_at=1e9",
            "--output-file",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the file holds well over a million rows' worth of bytes or the child ended.
    let mut rss_kb = 0;
    for _ in 0..600 {
        std::thread::sleep(std::time::Duration::from_millis(100));
        if let Some(status) = child.try_wait().unwrap() {
            let mut stderr = String::new();
            std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut stderr).unwrap();
            panic!("the run ended early: {status}: {stderr}");
        }
        let status =
            std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap_or_default();
        if let Some(line) = status.lines().find(|l| l.starts_with("VmRSS:")) {
            rss_kb = line
                .split_whitespace()
                .nth(1)
                .unwrap()
                .parse::<u64>()
                .unwrap();
        }
        if std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0) > 40_000_000 {
            break;
        }
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let size = std::fs::metadata(&out).unwrap().len();
    assert!(size > 40_000_000, "the run wrote only {size} bytes");
    // 10^9 rows preallocated would be 48 GB; the streaming run holds a few MB.
    assert!(rss_kb > 0 && rss_kb < 100_000, "VmRSS {rss_kb} kB");
}

/// In a system, each component gets its own FMU's DefaultExperiment tolerance (an SSP 1.0
/// DefaultExperiment has none); `--relative-tolerance` gives every component the same one.
#[test]
fn a_system_run_gives_each_component_its_own_default_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (a, b) = (d.join("a"), d.join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    std::fs::rename(
        probe_fmu(
            &a,
            &Flags {
                tolerance: Some("1e-4"),
                ..Flags::default()
            },
        ),
        d.join("A.fmu"),
    )
    .unwrap();
    std::fs::rename(probe_fmu(&b, &Flags::default()), d.join("B.fmu")).unwrap();
    let ssd = d.join("two.ssd");
    std::fs::write(
        &ssd,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="two">
  <ssd:System name="two">
    <ssd:Elements>
      <ssd:Component name="a" type="application/x-fmu-sharedlibrary" source="A.fmu"/>
      <ssd:Component name="b" type="application/x-fmu-sharedlibrary" source="B.fmu"/>
    </ssd:Elements>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="0.2"/>
</ssd:SystemStructureDescription>
"#,
    )
    .unwrap();
    let out = d.join("out.csv");
    let args = [
        "run",
        ssd.to_str().unwrap(),
        "--step-size",
        "0.1",
        "--output-file",
        out.to_str().unwrap(),
        "--output-variables",
        "*.tol",
    ];
    let output = run(&args);
    let stderr = text(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("relative tolerance from the DefaultExperiments: a 0.0001, b not defined"),
        "{stderr}"
    );
    let written = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = written.lines().collect();
    assert_eq!(rows[0], "time,a.tol,b.tol");
    assert!(
        rows[1..].iter().all(|r| r.ends_with(",0.0001,-1.0")),
        "{written}"
    );

    // A component that asks to end at t = stop_at ends the run for every algorithm.
    for algorithm in ["gauss-seidel", "jacobi", "jacobi-threads"] {
        let output = run(&[
            "run",
            ssd.to_str().unwrap(),
            "--step-size",
            "0.5",
            "--stop-time",
            "20",
            "--algorithm",
            algorithm,
            "--start-value",
            "b.stop_at=3",
            "--output-file",
            out.to_str().unwrap(),
        ]);
        let stderr = text(&output.stderr);
        assert_eq!(output.status.code(), Some(0), "{algorithm}: {stderr}");
        assert!(
            stderr.contains("b asked to end the simulation at t = 3"),
            "{algorithm}: {stderr}"
        );
        let written = std::fs::read_to_string(&out).unwrap();
        assert!(
            written.lines().last().unwrap().starts_with("3.0,"),
            "{algorithm}: {written}"
        );
    }

    let mut forced = args.to_vec();
    forced.extend(["--relative-tolerance", "1e-6"]);
    assert!(run(&forced).status.success());
    let written = std::fs::read_to_string(&out).unwrap();
    assert!(
        written.lines().skip(1).all(|r| r.ends_with(",1e-6,1e-6")),
        "{written}"
    );
}
