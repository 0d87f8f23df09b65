//! The FMI 3.0 Reference FMUs through the orchestrator (issue 17): every one but Clocks runs by
//! default under Co-Simulation and gives fmusim 0.8's rows (to 1e-9; arrays one column per
//! element), under Model Exchange FMPy's (CVode, both at relative tolerance 1e-10; fmusim's
//! FMI 3.0 ME fails on these FMUs, see ../shared/tools/README.md); Clocks (Scheduled Execution)
//! is refused with a clear message; a system mixes FMI 2.0 and FMI 3.0 components in
//! feedthrough order; `info` shows FMI 3.0 descriptions; `linearize` takes an FMI 3.0 FMU's
//! directional derivatives.
//!
//! The FMUs and tools are looked for beside the repository (`../shared/`); FMPy is the test
//! venv's (`cargo xtask test` puts it on PATH, and a missing FMPy then fails). A test without
//! them skips, saying why.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BINARY: &str = env!("CARGO_BIN_EXE_orchestrator");
/// Every FMI 3.0 Reference FMU the orchestrator runs, with the output interval both tools are
/// given (the DefaultExperiment's stepSize, else fixedInternalStepSize: fmusim's default).
const MODELS: [(&str, &str); 7] = [
    ("BouncingBall", "0.01"),
    ("Dahlquist", "0.1"),
    ("Feedthrough", "0.1"),
    ("Resource", "1"),
    ("Stair", "0.2"),
    ("StateSpace", "1"),
    ("VanDerPol", "0.01"),
];

fn shared(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared")
        .join(relative)
}

fn fmu3(name: &str) -> PathBuf {
    shared("fmus/Reference-FMUs-0.0.41/fmi3").join(format!("{name}.fmu"))
}

fn fmu2(name: &str) -> PathBuf {
    shared("fmus/Reference-FMUs-0.0.41/fmi2").join(format!("{name}.fmu"))
}

/// The files are there, else a note saying why `test` is skipped.
fn present(test: &str, paths: &[PathBuf]) -> bool {
    let missing: Vec<String> = paths
        .iter()
        .filter(|path| !path.is_file())
        .map(|path| path.display().to_string())
        .collect();
    if !missing.is_empty() {
        println!("note: {test} skipped: missing {}", missing.join(", "));
    }
    missing.is_empty()
}

fn all_models() -> Vec<PathBuf> {
    MODELS.iter().map(|(name, _)| fmu3(name)).collect()
}

fn text(path: &Path) -> &str {
    path.to_str().unwrap()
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

/// A results CSV: the names and the numeric cells. fmusim writes an array as one cell of
/// space-separated values (`1 2 3`): it becomes the columns `y[1]`, `y[2]`, ... as ours.
struct Table {
    names: Vec<String>,
    rows: Vec<Vec<Option<f64>>>,
}

impl Table {
    fn read(path: &Path) -> Table {
        let content = std::fs::read_to_string(path).unwrap();
        let mut lines = content.lines();
        let header: Vec<String> = lines
            .next()
            .unwrap()
            .split(',')
            .map(str::to_owned)
            .collect();
        let rows: Vec<Vec<String>> = lines
            .map(|line| line.split(',').map(str::to_owned).collect())
            .collect();
        // Arrays: a column whose first cell holds several numbers separated by spaces has
        // that many elements. Other cells are one value: a number, a boolean word (1 or 0), or
        // text (a String or Binary column, not compared).
        let widths: Vec<usize> = (0..header.len())
            .map(|j| {
                let cell = rows.first().and_then(|row| row.get(j));
                let values: Vec<&str> = cell.map_or(Vec::new(), |cell| cell.split(' ').collect());
                if values.len() > 1 && values.iter().all(|value| value.parse::<f64>().is_ok()) {
                    values.len()
                } else {
                    1
                }
            })
            .collect();
        let mut names = Vec::new();
        for (name, &width) in header.iter().zip(&widths) {
            if width == 1 {
                names.push(name.clone());
            } else {
                names.extend((1..=width).map(|i| format!("{name}[{i}]")));
            }
        }
        let value = |text: &str| match text {
            "true" => Some(1.0),
            "false" => Some(0.0),
            text => text.parse().ok(),
        };
        let rows = rows
            .iter()
            .map(|row| {
                row.iter()
                    .zip(&widths)
                    .flat_map(|(cell, &width)| {
                        if width == 1 {
                            vec![value(cell)]
                        } else {
                            cell.split(' ').map(value).collect()
                        }
                    })
                    .collect()
            })
            .collect();
        Table { names, rows }
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// Compares our table with another tool's: the same rows (times within `tolerance`), our
/// columns all in theirs, every value within `tolerance` relative to max(1, |their value|).
/// `float32` names the columns of Float32 variables: the other tool prints them as singles,
/// so their text is read as an `f32` (what the FMU returned) before the comparison. `offset`
/// compares our row k with their row k + offset. Returns the largest difference.
fn compare(
    what: &str,
    ours: &Table,
    theirs: &Table,
    tolerance: f64,
    float32: &[&str],
    offset: usize,
) -> f64 {
    assert_eq!(
        ours.rows.len() + offset,
        theirs.rows.len(),
        "{what}: {} rows here, {} in theirs",
        ours.rows.len(),
        theirs.rows.len()
    );
    let mut worst: f64 = 0.0;
    for (j, name) in ours.names.iter().enumerate() {
        let k = theirs
            .column(name)
            .unwrap_or_else(|| panic!("{what}: no column {name} in {:?}", theirs.names));
        for (row, (a, b)) in ours.rows.iter().zip(&theirs.rows[offset..]).enumerate() {
            let (a, mut b) = (a[j].unwrap(), b[k].unwrap());
            if float32.contains(&name.as_str()) {
                #[allow(clippy::cast_possible_truncation)]
                let single = b as f32;
                b = f64::from(single);
            }
            let difference = (a - b).abs() / b.abs().max(1.0);
            if name != "time" || offset == 0 {
                assert!(
                    difference <= tolerance,
                    "{what}: {name} of row {row} (t = {:?}): {a} here, {b} in theirs",
                    ours.rows[row][0]
                );
                worst = worst.max(difference);
            }
        }
    }
    worst
}

fn fmusim(test: &str) -> Option<PathBuf> {
    let path = shared("tools/fmusim-0.8.0/fmusim");
    present(test, std::slice::from_ref(&path)).then_some(path)
}

/// Every FMI 3.0 Reference FMU but Clocks runs by default as Co-Simulation (the BouncingBall
/// with its one model-description warning) and gives fmusim's rows to 1e-9 (arrays element by
/// element, the Stair ending at t = 9 with fmusim's row there).
#[test]
fn every_reference_fmu_runs_under_co_simulation_as_in_fmusim() {
    let test = "every_reference_fmu_runs_under_co_simulation_as_in_fmusim";
    let Some(fmusim) = fmusim(test) else { return };
    if !present(test, &all_models()) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, interval) in MODELS {
        let fmu = fmu3(name);
        let ours = dir.path().join(format!("{name}-ours.csv"));
        let theirs = dir.path().join(format!("{name}-fmusim.csv"));
        let stderr = succeeded(
            name,
            &run(
                Path::new(BINARY),
                &[
                    "simulate",
                    text(&fmu),
                    "--output-interval",
                    interval,
                    "--output-file",
                    text(&ours),
                ],
            ),
        );
        succeeded(
            &format!("fmusim {name}"),
            &run(
                &fmusim,
                &[
                    "simulate",
                    text(&fmu),
                    "--interface-type",
                    "cs",
                    "--output-interval",
                    interval,
                    "--output-file",
                    text(&theirs),
                ],
            ),
        );
        // The model-description warnings start the run with one line (the BouncingBall's
        // derivative depends on its parameter g), as for FMI 2.0.
        let warnings = stderr
            .lines()
            .filter(|line| line.contains("model-description warning"))
            .count();
        assert_eq!(
            warnings,
            usize::from(name == "BouncingBall"),
            "{name}: {stderr}"
        );
        let (ours, theirs) = (Table::read(&ours), Table::read(&theirs));
        let float32 = ["Float32_continuous_output", "Float32_discrete_output"];
        let worst = compare(&format!("{name} (CS)"), &ours, &theirs, 1e-9, &float32, 0);
        println!(
            "{name} CS: {} rows, {} columns, largest difference to fmusim {worst:e}",
            ours.rows.len(),
            ours.names.len()
        );
        if name == "Stair" {
            assert!(
                stderr.contains("asked to end the simulation at t = 9"),
                "{stderr}"
            );
            assert_eq!(ours.rows.last().unwrap()[0], Some(9.0));
        }
        if name == "StateSpace" {
            assert_eq!(ours.names, ["time", "y[1]", "y[2]", "y[3]"]);
        }
    }
}

/// Feedthrough with inputs of six types from a file: every output is fmusim's, one row
/// later (continuous Reals interpolated between the rows, the others held, by both tools). fmusim records the outputs right after `fmi3DoStep`, from the inputs of the previous
/// communication point; the orchestrator records them after setting the inputs of the current
/// one (the difference the README states for FMPy): the rows agree once shifted by one.
#[test]
fn feedthrough_inputs_of_every_kind_arrive_as_in_fmusim() {
    let test = "feedthrough_inputs_of_every_kind_arrive_as_in_fmusim";
    let Some(fmusim) = fmusim(test) else { return };
    let fmu = fmu3("Feedthrough");
    if !present(test, std::slice::from_ref(&fmu)) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let header = "time,Float64_continuous_input,Float32_continuous_input,Int32_input,UInt8_input,Boolean_input,Int64_input";
    let rows = [
        (0.0, 0.5, 0.25, 1, 3, false, 7),
        (0.5, 1.5, 0.5, 2, 4, true, 8),
        (1.0, 2.5, 0.75, 3, 5, false, 9),
        (1.5, 3.5, 1.0, 4, 6, true, 10),
        (2.0, 4.5, 1.25, 5, 7, false, 11),
    ];
    // fmusim reads booleans as words, the orchestrator (FMPy's convention) as numbers.
    let file = |words: bool| {
        let mut text = format!("{header}\n");
        for (t, f64_in, f32_in, i32_in, u8_in, b, i64_in) in rows {
            let b = match (words, b) {
                (true, value) => value.to_string(),
                (false, value) => u8::from(value).to_string(),
            };
            text.push_str(&format!(
                "{t},{f64_in},{f32_in},{i32_in},{u8_in},{b},{i64_in}\n"
            ));
        }
        text
    };
    let (ours_in, theirs_in) = (
        dir.path().join("ours-in.csv"),
        dir.path().join("fmusim-in.csv"),
    );
    std::fs::write(&ours_in, file(false)).unwrap();
    std::fs::write(&theirs_in, file(true)).unwrap();
    let (ours, theirs) = (dir.path().join("ours.csv"), dir.path().join("fmusim.csv"));
    let outputs = [
        "Float64_continuous_output",
        "Float32_continuous_output",
        "Int32_output",
        "UInt8_output",
        "Boolean_output",
        "Int64_output",
    ];
    let mut args = vec![
        "simulate",
        text(&fmu),
        "--input-file",
        text(&ours_in),
        "--output-file",
        text(&ours),
        "--output-variables",
    ];
    args.extend(outputs);
    succeeded("Feedthrough", &run(Path::new(BINARY), &args));
    succeeded(
        "fmusim Feedthrough",
        &run(
            &fmusim,
            &[
                "simulate",
                text(&fmu),
                "--interface-type",
                "cs",
                "--input-file",
                text(&theirs_in),
                "--output-file",
                text(&theirs),
            ],
        ),
    );
    let (mut ours, theirs) = (Table::read(&ours), Table::read(&theirs));
    assert_eq!(ours.names.len(), outputs.len() + 1, "{:?}", ours.names);
    // Our last row has no counterpart one row later in fmusim's.
    ours.rows.pop();
    let worst = compare(
        "Feedthrough with inputs",
        &ours,
        &theirs,
        1e-9,
        &["Float32_continuous_output"],
        1,
    );
    println!("Feedthrough with inputs: largest difference to fmusim (shifted) {worst:e}");
    // The inputs did change the outputs (the comparison is not between constants).
    let column = ours.column("Int64_output").unwrap();
    assert_eq!(ours.rows[0][column], Some(7.0));
    assert_eq!(ours.rows.last().unwrap()[column], Some(10.0));
}

/// FMPy's results of an FMI 3.0 FMU as Model Exchange (CVode), written as CSV by the test
/// venv's Python; `None` with a note when that Python has no FMPy (outside `cargo xtask test`).
fn fmpy_model_exchange(fmu: &Path, interval: &str, out: &Path) -> Option<()> {
    let script = "import sys\n\
try:\n    import numpy\n    from fmpy import simulate_fmu\n\
except ImportError as error:\n    print(error); sys.exit(3)\n\
r = simulate_fmu(sys.argv[1], fmi_type='ModelExchange', solver='CVode', relative_tolerance=1e-10, output_interval=float(sys.argv[2]))\n\
names = [n for n in r.dtype.names]\n\
header = []\n\
for n in names:\n    shape = r[n].shape[1:]\n    header += [n] if not shape else ['%s[%d]' % (n, i + 1) for i in range(int(numpy.prod(shape)))]\n\
with open(sys.argv[3], 'w') as f:\n    f.write(','.join(header) + '\\n')\n    for row in r:\n        cells = []\n        for n in names:\n            cells += [repr(float(v)) for v in numpy.ravel(row[n])]\n        f.write(','.join(cells) + '\\n')\n";
    let output = Command::new("python3")
        .args(["-c", script, text(fmu), interval, text(out)])
        .output();
    let required = std::env::var_os("VIRTUAL_ENV").is_some();
    let output = match output {
        Ok(output) => output,
        Err(error) => {
            assert!(!required, "python3 not runnable in the test venv: {error}");
            println!("note: skipped: python3 not runnable ({error})");
            return None;
        }
    };
    if output.status.code() == Some(3) {
        let message = String::from_utf8_lossy(&output.stdout);
        assert!(!required, "the test venv has no FMPy: {message}");
        println!("note: skipped: FMPy is not importable by python3 ({message})");
        return None;
    }
    succeeded("FMPy", &output);
    Some(())
}

/// Every FMI 3.0 Reference FMU but Clocks runs as Model Exchange (the default solver at relative
/// tolerance 1e-10) and gives FMPy's rows (CVode at the same tolerance: the output points, the
/// two rows of each event, none after the Stair's terminating event), within 1e-6.
#[test]
fn every_reference_fmu_runs_under_model_exchange_as_in_fmpy() {
    let test = "every_reference_fmu_runs_under_model_exchange_as_in_fmpy";
    if !present(test, &all_models()) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for (name, interval) in MODELS {
        let fmu = fmu3(name);
        let ours = dir.path().join(format!("{name}-ours.csv"));
        let theirs = dir.path().join(format!("{name}-fmpy.csv"));
        if fmpy_model_exchange(&fmu, interval, &theirs).is_none() {
            return;
        }
        succeeded(
            name,
            &run(
                Path::new(BINARY),
                &[
                    "simulate",
                    text(&fmu),
                    "--interface-type",
                    "me",
                    "--relative-tolerance",
                    "1e-10",
                    "--output-interval",
                    interval,
                    "--output-file",
                    text(&ours),
                ],
            ),
        );
        let (ours, theirs) = (Table::read(&ours), Table::read(&theirs));
        let float32 = ["Float32_continuous_output", "Float32_discrete_output"];
        let worst = compare(&format!("{name} (ME)"), &ours, &theirs, 1e-6, &float32, 0);
        println!(
            "{name} ME: {} rows, largest difference to FMPy {worst:e}",
            ours.rows.len()
        );
    }
}

/// Clocks is a Scheduled Execution FMU: refused with one line saying so, under either
/// interface, and nothing is written.
#[test]
fn clocks_is_refused_with_a_clear_message() {
    let test = "clocks_is_refused_with_a_clear_message";
    let fmu = fmu3("Clocks");
    if !present(test, std::slice::from_ref(&fmu)) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.csv");
    for interface in ["cs", "me"] {
        let output = run(
            Path::new(BINARY),
            &[
                "simulate",
                text(&fmu),
                "--interface-type",
                interface,
                "--output-file",
                text(&out),
            ],
        );
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(1), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            stderr.contains("Scheduled Execution") && stderr.contains("Clocks.fmu"),
            "{stderr}"
        );
        assert!(!out.exists());
    }
    // info still describes it.
    let output = run(Path::new(BINARY), &["info", text(&fmu)]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    assert!(stdout.contains("Scheduled Execution"), "{stdout}");
}

/// `info` on an FMI 3.0 FMU: the interfaces, the array sizes, the problems marked.
#[test]
fn info_describes_fmi3_fmus() {
    let test = "info_describes_fmi3_fmus";
    let (space, ball) = (fmu3("StateSpace"), fmu3("BouncingBall"));
    if !present(test, &[space.clone(), ball.clone()]) {
        return;
    }
    let output = run(Path::new(BINARY), &["info", text(&space)]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    for expected in [
        "FMI Version        3.0",
        "Model Exchange, Co-Simulation",
        "Continuous States  3",
        "Float64[3,3]",
        "structuralParameter",
    ] {
        assert!(stdout.contains(expected), "{expected}:\n{stdout}");
    }
    let output = run(Path::new(BINARY), &["info", text(&ball)]);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(
        stdout.contains("warning: ModelStructure/ContinuousStateDerivative"),
        "{stdout}"
    );
}

/// A system of an FMI 2.0 component and two FMI 3.0 ones: the FMI 2.0 Dahlquist's state feeds
/// the FMI 3.0 Feedthrough, whose output feeds an element of the FMI 3.0 StateSpace's array
/// input. Gauss-Seidel evaluates them in feedthrough order (from the FMI 3.0 dependencies), so
/// at every communication point the Feedthrough's output is the Dahlquist's state of that
/// point and StateSpace's y[2] = u[2] (x0 = 0, C = D = I) at the start.
#[test]
fn a_system_mixes_fmi2_and_fmi3_components_in_feedthrough_order() {
    let test = "a_system_mixes_fmi2_and_fmi3_components_in_feedthrough_order";
    let (dahlquist, feedthrough, space) =
        (fmu2("Dahlquist"), fmu3("Feedthrough"), fmu3("StateSpace"));
    if !present(
        test,
        &[dahlquist.clone(), feedthrough.clone(), space.clone()],
    ) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let ssd = dir.path().join("mixed.ssd");
    // Listed against the evaluation order: the resolver must find it from the dependencies.
    std::fs::write(
        &ssd,
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="mixed">
  <ssd:System name="mixed">
    <ssd:Elements>
      <ssd:Component name="space" source="resources/StateSpace.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u[2]" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y[2]" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="through" source="resources/Feedthrough.fmu">
        <ssd:Connectors>
          <ssd:Connector name="Float64_continuous_input" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="Float64_continuous_output" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="decay" source="resources/Dahlquist.fmu">
        <ssd:Connectors>
          <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="decay" startConnector="x" endElement="through" endConnector="Float64_continuous_input"/>
      <ssd:Connection startElement="through" startConnector="Float64_continuous_output" endElement="space" endConnector="u[2]"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"#,
    )
    .unwrap();
    let out = dir.path().join("out.csv");
    let fmu_option = |component: &str, path: &Path| format!("{component}={}", path.display());
    let (a, b, c) = (
        fmu_option("decay", &dahlquist),
        fmu_option("through", &feedthrough),
        fmu_option("space", &space),
    );
    let output = run(
        Path::new(BINARY),
        &[
            "run",
            text(&ssd),
            "--fmu",
            &a,
            "--fmu",
            &b,
            "--fmu",
            &c,
            "--step-size",
            "0.1",
            "--stop-time",
            "2",
            "--output-file",
            text(&out),
        ],
    );
    succeeded("the mixed system", &output);
    let table = Table::read(&out);
    let column = |name: &str| {
        table
            .column(name)
            .unwrap_or_else(|| panic!("no {name} in {:?}", table.names))
    };
    let (x, through, y2) = (
        column("decay.x"),
        column("through.Float64_continuous_output"),
        column("space.y[2]"),
    );
    assert_eq!(table.rows.len(), 21);
    for row in &table.rows {
        assert_eq!(row[through], row[x], "{row:?}");
    }
    assert_eq!(table.rows[0][y2], Some(1.0));
    // Dahlquist's state decays: the values that reached the FMI 3.0 components changed.
    assert!(table.rows[20][x].unwrap() < 0.2);
}

/// A copy of `fmu` at `to` with its modelDescription.xml edited by `edit`.
fn edited_copy(fmu: &Path, to: &Path, edit: impl Fn(&str) -> String) {
    let mut archive = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut writer = zip::ZipWriter::new(std::fs::File::create(to).unwrap());
    for index in 0..archive.len() {
        let mut entry = archive.by_index(index).unwrap();
        let name = entry.name().to_owned();
        let mut bytes = Vec::new();
        entry.read_to_end(&mut bytes).unwrap();
        if name == "modelDescription.xml" {
            bytes = edit(&String::from_utf8(bytes).unwrap()).into_bytes();
        }
        if entry.is_dir() {
            writer
                .add_directory(name, zip::write::SimpleFileOptions::default())
                .unwrap();
        } else {
            writer
                .start_file(name, zip::write::SimpleFileOptions::default())
                .unwrap();
            writer.write_all(&bytes).unwrap();
        }
    }
    writer.finish().unwrap();
}

/// The strictness policy of FMI 2.0 for FMI 3.0: a model description with an error (here an
/// output missing from <ModelStructure>, which FMPy's validation reports) is refused naming
/// it, and runs with --no-check (FMPy's validate=False) as the original does.
#[test]
fn an_fmi3_model_description_error_is_refused_unless_the_check_is_off() {
    let test = "an_fmi3_model_description_error_is_refused_unless_the_check_is_off";
    let fmu = fmu3("Dahlquist");
    if !present(test, std::slice::from_ref(&fmu)) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("Dahlquist.fmu");
    edited_copy(&fmu, &broken, |xml| {
        let edited = xml.replace("<Output valueReference=\"1\" dependencies=\"\"/>", "");
        assert_ne!(edited, xml);
        edited
    });
    let out = dir.path().join("out.csv");
    let output = run(
        Path::new(BINARY),
        &["simulate", text(&broken), "--output-file", text(&out)],
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("breaks FMI 3.0's rules")
            && stderr.contains("not listed in <ModelStructure> as <Output>"),
        "{stderr}"
    );
    assert!(!out.exists());
    let original = dir.path().join("original.csv");
    succeeded(
        "Dahlquist --no-check",
        &run(
            Path::new(BINARY),
            &[
                "simulate",
                text(&broken),
                "--no-check",
                "--output-file",
                text(&out),
            ],
        ),
    );
    succeeded(
        "Dahlquist",
        &run(
            Path::new(BINARY),
            &["simulate", text(&fmu), "--output-file", text(&original)],
        ),
    );
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        std::fs::read_to_string(&original).unwrap()
    );
}

/// `linearize` of the FMI 3.0 VanDerPol (it declares `providesDirectionalDerivatives`) takes
/// its Jacobian from `fmi3GetDirectionalDerivative` and gives the FMI 2.0 VanDerPol's
/// linearization at the start values: the same `A`, bit for bit, `[[0, 1], [-1, -3]]`.
#[test]
fn linearize_takes_an_fmi3_fmus_directional_derivatives() {
    let test = "linearize_takes_an_fmi3_fmus_directional_derivatives";
    if !present(test, &[fmu3("VanDerPol"), fmu2("VanDerPol")]) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let linearize = |fmu: &Path, name: &str| {
        let out = dir.path().join(format!("{name}.json"));
        succeeded(
            name,
            &run(
                Path::new(BINARY),
                &["linearize", text(fmu), "--output-file", text(&out)],
            ),
        );
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        json
    };
    let fmi3 = linearize(&fmu3("VanDerPol"), "fmi3");
    let fmi2 = linearize(&fmu2("VanDerPol"), "fmi2");
    assert_eq!(fmi3["jacobian"], "directional derivatives", "{fmi3}");
    assert_eq!(
        fmi3["A"],
        serde_json::json!([[0.0, 1.0], [-1.0, -3.0]]),
        "{fmi3}"
    );
    assert_eq!(fmi3["A"], fmi2["A"]);
    assert_eq!(fmi3["eigenvalues"], fmi2["eigenvalues"]);
}
