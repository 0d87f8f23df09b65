//! Signals and files: table interpolation and discontinuities, input CSV parsing and its errors,
//! signals feeding a run, results written as CSV.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod master_support;
#[path = "../../ssp/tests/system_support/mod.rs"]
mod system_support;

use cosim_master::{
    CoSimulationUnit, CsvInput, Master, MasterError, MasterSettings, Signal, Signals, TableSignal,
};
use master_support::{Lag, Log, Pi};
use ssp_system::{ResolvedSystem, parse_ssd, resolve};
use std::path::Path;
use system_support::temp_dir;

#[test]
fn tables_interpolate_hold_at_the_ends_and_jump_at_repeated_times() {
    // A ramp to 1 at t = 1, a jump to 3 at t = 2, then flat.
    let table =
        TableSignal::new(vec![0.0, 1.0, 2.0, 2.0, 3.0], vec![0.0, 1.0, 1.0, 3.0, 3.0]).unwrap();
    assert_eq!(table.linear(-1.0), 0.0, "held before the first row");
    assert_eq!(table.linear(0.0), 0.0);
    assert_eq!(table.linear(0.25), 0.25);
    assert_eq!(table.linear(1.0), 1.0);
    assert_eq!(table.linear(1.5), 1.0);
    // Just before the discontinuity: towards the first row of the repeated time.
    // (1e-6 before: closer than a relative 1e-9 is the same instant, see below.)
    assert_eq!(table.linear(2.0 - 1e-6), 1.0);
    // At it: the last row with that time.
    assert_eq!(table.linear(2.0), 3.0);
    assert_eq!(table.linear(2.5), 3.0);
    assert_eq!(table.linear(10.0), 3.0, "held after the last row");

    let ramp_down = TableSignal::new(vec![0.0, 1.0, 1.0, 2.0], vec![0.0, 2.0, -2.0, 0.0]).unwrap();
    assert_eq!(ramp_down.linear(0.5), 1.0);
    assert_eq!(ramp_down.linear(1.0), -2.0);
    assert_eq!(ramp_down.linear(1.5), -1.0);
    // Three rows at one time: the last wins.
    let triple = TableSignal::new(vec![0.0, 1.0, 1.0, 1.0], vec![0.0, 5.0, 6.0, 7.0]).unwrap();
    assert_eq!(triple.linear(1.0), 7.0);
    assert_eq!(triple.linear(0.5), 2.5);

    // Hold (for Integer and Boolean targets): the last row at or before t.
    assert_eq!(table.hold(0.99), 0.0);
    assert_eq!(table.hold(1.0), 1.0);
    assert_eq!(table.hold(1.99), 1.0);
    assert_eq!(table.hold(2.0), 3.0);
    assert_eq!(table.hold(-5.0), 0.0);

    let single = TableSignal::new(vec![1.0], vec![4.0]).unwrap();
    assert_eq!((single.linear(0.0), single.linear(2.0)), (4.0, 4.0));

    assert!(TableSignal::new(vec![], vec![]).is_err());
    assert!(TableSignal::new(vec![0.0, 1.0], vec![1.0]).is_err());
    let error = TableSignal::new(vec![0.0, 2.0, 1.0], vec![0.0; 3]).unwrap_err();
    assert!(error.contains("must not decrease"), "{error}");
}

/// A communication point that misses a row's time by rounding is that row's instant (FMPy's
/// `isclose`): a step at 1.8 s is applied at t = 3 * 0.6 = 1.7999999999999998, not a step later.
#[test]
fn a_row_time_missed_by_rounding_is_the_same_instant() {
    let t = 3.0 * 0.6;
    assert!(t < 1.8);
    let step = TableSignal::new(vec![0.0, 1.8, 1.8, 5.0], vec![0.0, 0.0, 1.0, 1.0]).unwrap();
    assert_eq!(step.linear(t), 1.0);
    assert_eq!(step.hold(t), 1.0);
    // A real difference is not rounding.
    assert_eq!(step.linear(1.8 - 1e-6), 0.0);
    assert_eq!(step.hold(1.8 - 1e-6), 0.0);
}

#[test]
fn input_files_parse_in_the_fmpy_convention() {
    let text = "# references\n\"time\",\"psi_ref\",phi_ref\r\n0,0.5,0\n\n10,0.5,0\n10,0.25,-0.5\r\n20, 0.25 ,-0.5\n";
    let csv = CsvInput::parse(text, Some(Path::new("refs.csv"))).unwrap();
    assert_eq!(csv.names, ["psi_ref", "phi_ref"]);
    assert_eq!(&csv.time[..], [0.0, 10.0, 10.0, 20.0]);
    assert_eq!(csv.columns[0], [0.5, 0.5, 0.25, 0.25]);
    let psi = csv.signal("psi_ref").unwrap();
    assert_eq!(psi.linear(9.999), 0.5);
    assert_eq!(psi.linear(10.0), 0.25);
    assert!(csv.signal("nope").is_none());
}

#[test]
fn input_file_errors_have_line_numbers() {
    let error = |text: &str| CsvInput::parse(text, Some(Path::new("in.csv"))).unwrap_err();

    let e = error("time,u\n0,1\n1,abc\n");
    assert_eq!(e.line, Some(3));
    assert!(
        e.message.contains("column 'u': 'abc' is not a number"),
        "{e}"
    );
    assert_eq!(e.to_string(), "in.csv:3: column 'u': 'abc' is not a number");

    let e = error("time,u\n0,1\n2,1\n\n1,1\n");
    assert_eq!(e.line, Some(5));
    assert!(e.message.contains("before the time 2 of line 3"), "{e}");

    let e = error("time,u\n0,1,2\n");
    assert_eq!(e.line, Some(2));
    assert!(e.message.contains("3 values"), "{e}");

    let e = error("t,u\n0,1\n");
    assert_eq!(e.line, Some(1));
    assert!(e.message.contains("first column must be 'time'"), "{e}");

    let e = error("time,u,u\n0,1,2\n");
    assert!(e.message.contains("'u' appears twice"), "{e}");

    let e = error("time,u\n");
    assert!(e.message.contains("no data rows"), "{e}");

    let e = error("\n\n");
    assert!(e.message.contains("empty"), "{e}");

    let e = error("time,u\ninf,1\n");
    assert!(e.message.contains("finite"), "{e}");

    let missing = CsvInput::read(Path::new("/nonexistent/in.csv")).unwrap_err();
    assert!(missing.to_string().contains("cannot read"), "{missing}");
}

/// One lag, alone (what `simulate FMU` runs).
fn lag_alone() -> ResolvedSystem {
    ResolvedSystem::single_component("plant", &Lag::model_description()).unwrap()
}

#[test]
fn a_csv_input_feeds_an_unconnected_input_by_its_bare_name() {
    let log = Log::default();
    // u ramps to 1 at t = 1, jumps to 2 there, holds.
    let csv = CsvInput::parse("time,u\n0,0\n1,1\n1,2\n2,2\n", None).unwrap();
    let units: Vec<Box<dyn CoSimulationUnit + Send>> = vec![Box::new(Lag::new("plant", 0.5, &log))];
    let mut master = Master::new(
        &lag_alone(),
        units,
        csv.to_signals(),
        MasterSettings::new(0.0, 2.0, 0.25),
    )
    .unwrap();
    let results = master.run().unwrap();
    let u = results.column("plant.u").unwrap();
    assert_eq!(u, [0.0, 0.25, 0.5, 0.75, 2.0, 2.0, 2.0, 2.0, 2.0]);
    // The lag integrates the held samples.
    let a = (-0.25_f64 / 0.5).exp();
    let mut x = 0.0;
    for (k, y) in results.column("plant.y").unwrap().iter().enumerate() {
        assert!((y - x).abs() < 1e-15, "y[{k}] = {y}, expected {x}");
        x = a * x + (1.0 - a) * u[k];
    }
    // Also by `component.variable`.
    let csv = CsvInput::parse("time,plant.u\n0,3\n", None).unwrap();
    let units: Vec<Box<dyn CoSimulationUnit + Send>> = vec![Box::new(Lag::new("plant", 0.5, &log))];
    let results = Master::new(
        &lag_alone(),
        units,
        csv.to_signals(),
        MasterSettings::new(0.0, 0.5, 0.25),
    )
    .unwrap()
    .run()
    .unwrap();
    assert_eq!(results.column("plant.u").unwrap(), [3.0, 3.0, 3.0]);
}

fn loop_system() -> ResolvedSystem {
    let text = r#"<ssd:SystemStructureDescription xmlns:ssd="urn:ssd" version="1.0" name="loop">
  <ssd:System name="loop">
    <ssd:Connectors><ssd:Connector name="r" kind="input"/></ssd:Connectors>
    <ssd:Elements>
      <ssd:Component name="plant" source="lag.fmu"><ssd:Connectors>
        <ssd:Connector name="u" kind="input"/><ssd:Connector name="y" kind="output"/>
      </ssd:Connectors></ssd:Component>
      <ssd:Component name="controller" source="pi.fmu"><ssd:Connectors>
        <ssd:Connector name="y" kind="input"/><ssd:Connector name="r" kind="input"/>
        <ssd:Connector name="u" kind="output"/>
      </ssd:Connectors></ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="plant" startConnector="y" endElement="controller" endConnector="y"/>
      <ssd:Connection startElement="controller" startConnector="u" endElement="plant" endConnector="u"/>
      <ssd:Connection startConnector="r" endElement="controller" endConnector="r"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>"#;
    let description = parse_ssd(text, Path::new("loop.ssd"), Path::new(".")).unwrap();
    resolve(
        &description,
        &[&Lag::model_description(), &Pi::model_description()],
    )
    .unwrap()
}

fn loop_units(log: &Log) -> Vec<Box<dyn CoSimulationUnit + Send>> {
    vec![
        Box::new(Lag::new("plant", 0.5, log)),
        Box::new(Pi::new("controller", 2.0, 1.0, log)),
    ]
}

#[test]
fn scenario_functions_are_evaluated_at_each_communication_point() {
    let log = Log::default();
    let signals = Signals::new().with("r", Signal::function(f64::sin));
    let settings = MasterSettings::new(0.0, 1.0, 0.01);
    let mut master = Master::new(&loop_system(), loop_units(&log), signals, settings).unwrap();
    assert!(master.warnings().is_empty(), "{:?}", master.warnings());
    let results = master.run().unwrap();
    let r = results.column("controller.r").unwrap();
    for (t, r) in results.time().iter().zip(r) {
        assert_eq!(*r, t.sin());
    }
    assert_eq!(results.len(), 101);
}

#[test]
fn signals_that_feed_nothing_or_a_connected_input_are_refused() {
    let log = Log::default();
    let build = |signals: Signals| {
        Master::new(
            &loop_system(),
            loop_units(&log),
            signals,
            MasterSettings::new(0.0, 1.0, 0.1),
        )
        .err()
        .unwrap()
    };
    let csv = CsvInput::parse("time,r,psi_reff\n0,1,2\n", None).unwrap();
    let error = build(csv.to_signals());
    assert!(
        matches!(&error, MasterError::InvalidSignal(m) if m.contains("'psi_reff'") && m.contains("system input (r)")),
        "{error}"
    );
    let error = build(Signals::new().with("plant.u", Signal::Constant(1.0)));
    assert!(
        error.to_string().contains("connected to 'controller.u'"),
        "{error}"
    );
    let error = build(Signals::new().with("plant.y", Signal::Constant(1.0)));
    assert!(error.to_string().contains("names an output"), "{error}");
    let error = build(
        Signals::new()
            .with("r", Signal::Constant(1.0))
            .with("r", Signal::Constant(2.0)),
    );
    assert!(error.to_string().contains("two signals"), "{error}");
}

#[test]
fn results_csv_reads_back_exactly() {
    let log = Log::default();
    let signals = Signals::new().with_function("r", |t| (3.0 * t).cos() / 7.0);
    let results = Master::new(
        &loop_system(),
        loop_units(&log),
        signals,
        MasterSettings::new(0.0, 2.0, 0.001),
    )
    .unwrap()
    .run()
    .unwrap();
    let dir = temp_dir();
    let path = dir.path().join("out.csv");
    results.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("time,plant.y,controller.r,controller.u\n"));
    // The results file is itself a valid input file, with identical numbers.
    let back = CsvInput::read(&path).unwrap();
    assert_eq!(back.names, &results.names()[1..]);
    assert_eq!(&back.time[..], results.time());
    for (name, column) in back.names.iter().zip(&back.columns) {
        assert_eq!(column.as_slice(), results.column(name).unwrap(), "{name}");
    }
    assert_eq!(back.time.len(), 2001);
    assert_eq!(back.time[2000], 2.0);

    let error = results
        .write_csv(Path::new("/nonexistent/dir/out.csv"))
        .unwrap_err();
    assert!(matches!(error, MasterError::Io { .. }), "{error}");
}

/// Issue 11 item 14: names are read with RFC 4180 quoting, as the results writer writes them.
#[test]
fn quoted_header_names_with_commas_and_quotes_are_read() {
    let csv = CsvInput::parse("time,\"u1\",\"a,b\"\n0,1,2\n1,3,4\n", None).unwrap();
    assert_eq!(csv.names, ["u1", "a,b"]);
    assert_eq!(csv.columns[1], [2.0, 4.0]);
    let csv = CsvInput::parse("time,\"say \"\"hi\"\"\"\n0,1\n", None).unwrap();
    assert_eq!(csv.names, ["say \"hi\""]);
    // A quoted field may hold a line break: the next row's line number counts it.
    let e = CsvInput::parse("time,\"a\nb\"\n0,1\n1,x\n", None).unwrap_err();
    assert_eq!(e.line, Some(4), "{e}");
}

/// A name like `x[1,2]` written by the results writer reads back as the same name.
#[test]
fn a_name_with_a_comma_round_trips_through_the_results_writer() {
    let mut results =
        cosim_master::Results::with_capacity(vec!["x[1,2]".to_string(), "q\"uote".to_string()], 2);
    results.push_row(0.0, &[1.5, -2.0]);
    results.push_row(0.5, &[0.1, 3.0]);
    let mut text = Vec::new();
    results.write_csv_to(&mut text).unwrap();
    let text = String::from_utf8(text).unwrap();
    assert!(
        text.starts_with("time,\"x[1,2]\",\"q\"\"uote\"\n"),
        "{text}"
    );
    let back = CsvInput::parse(&text, None).unwrap();
    assert_eq!(back.names, ["x[1,2]", "q\"uote"]);
    assert_eq!(back.columns[0], [1.5, 0.1]);
    assert_eq!(&back.time[..], [0.0, 0.5]);
}

/// Issue 11 item 4: the duplicate check is linear: a million columns parse (no time is
/// asserted; the quadratic check took longer than any test run allows). The duplicate among
/// them is still found, naming it.
#[test]
fn a_million_columns_parse_and_a_duplicate_among_them_is_named() {
    let n = 1_000_000;
    let mut header = String::from("time");
    let mut row = String::from("0");
    for j in 0..n {
        header.push_str(&format!(",c{j}"));
        row.push_str(",1");
    }
    let text = format!("{header}\n{row}\n");
    let csv = CsvInput::parse(&text, None).unwrap();
    assert_eq!(csv.names.len(), n);
    assert_eq!(csv.names[n - 1], format!("c{}", n - 1));
    assert_eq!(csv.columns[n - 1], [1.0]);

    let text = format!("{header},c17\n{row},1\n");
    let e = CsvInput::parse(&text, None).unwrap_err();
    assert_eq!(e.line, Some(1));
    assert!(e.message.contains("'c17' appears twice"), "{e}");
}
