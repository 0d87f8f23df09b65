//! The monolithic loop of `examples/monolithic.rs` (the benchmark baseline: the model code
//! called directly, no FMI) flies the same trajectory as the orchestrator's Gauss-Seidel master
//! over the packaged FMUs, in every column the orchestrator records: that is what makes the
//! benchmark a comparison of the same work.
//!
//! The example file is included here as a module, so the test runs exactly the loop the
//! benchmark times. The FMU runs need `target/fmu/CE150.fmu` and `FISC.fmu` (`cargo xtask fmus`);
//! without them those tests print "skipped", unless ORCHESTRATOR_REQUIRE_FMUS is set, in which
//! case they fail.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../examples/monolithic.rs"]
#[allow(dead_code)]
mod monolithic;

use fmu_plant::Ce150Parameters;
use monolithic::{
    ALL_COLUMNS, Record, ScenarioSignals, Trajectory, controller_config, simulate, step_count,
};
#[path = "../../master/tests/packaged/mod.rs"]
mod packaged;

use ce150_study::scenarios;
use cosim_master::{Master, MasterSettings, Results, Signal, Signals};
use fmi_import::Instance;
use ssp_system::{Location, bind_value, read_ssv};

/// What `orchestrator scenario NAME --preset PRESET --step-size h` runs: the bundled system
/// with the preset's `.ssv` from FISC.fmu's resources bound on the controller, the scenario's
/// signals on every open input (the references and disturbances, which no connection feeds),
/// Gauss-Seidel.
fn orchestrator_run(scenario: &str, preset: &str, step_size: f64) -> Option<Results> {
    let (mut system, fmus) = packaged::packaged_system()?;
    let controller = system.component_index("controller").unwrap();
    let ssv = fmus[controller]
        .unpack_dir()
        .join("resources")
        .join(format!("{preset}.ssv"));
    let set = read_ssv(&ssv).unwrap();
    let md = fmus[controller].model_description();
    for parameter in &set.parameters {
        let index = md
            .model_variables
            .iter()
            .position(|v| v.name == parameter.name)
            .unwrap();
        let bound = bind_value(md, index, &parameter.value, &Location::file(&ssv)).unwrap();
        let parameters = &mut system.components[controller].parameters;
        parameters.retain(|p| p.name != bound.name);
        parameters.push(bound);
    }
    let scenario = scenarios::scenario(scenario).unwrap();
    let mut signals = Signals::new();
    for (c, component) in system.components.iter().enumerate() {
        for (p, input) in component.inputs.iter().enumerate() {
            if system.connection_into(c, p).is_none() {
                signals.insert(
                    format!("{}.{}", component.name, input.name),
                    Signal::function(scenario.signal(&input.name)),
                );
            }
        }
    }
    let units: Vec<Instance> = fmus
        .iter()
        .zip(&system.components)
        .map(|(fmu, c)| Instance::instantiate(fmu, &c.name, false, false).unwrap())
        .collect();
    let settings = MasterSettings::new(0.0, scenario.stop_time, step_size);
    let mut master = Master::new(&system, units, signals, settings).unwrap();
    assert!(master.warnings().is_empty(), "{:?}", master.warnings());
    Some(master.run().unwrap())
}

fn monolithic_run(scenario: &str, preset: &str, step_size: f64, record: Record) -> Trajectory {
    let scenario = scenarios::scenario(scenario).unwrap();
    simulate(
        &ScenarioSignals::of(scenario),
        &controller_config(preset).unwrap(),
        &Ce150Parameters::default(),
        scenario.stop_time,
        step_size,
        record,
    )
    .unwrap()
}

fn column<'a>(trajectory: &'a Trajectory, name: &str) -> &'a [f64] {
    trajectory
        .column(name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

/// The largest |a - b| (infinite if the lengths differ or a NaN appears on one side only).
fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    if a.len() != b.len() {
        return f64::INFINITY;
    }
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            if x.to_bits() == y.to_bits() {
                0.0
            } else {
                let d = (x - y).abs();
                if d.is_nan() { f64::INFINITY } else { d }
            }
        })
        .fold(0.0, f64::max)
}

/// Compares every column the monolithic loop recorded with the orchestrator's column of the
/// same name (all within 1e-12); returns whether all are bit-identical.
fn assert_agree(orchestrator: &Results, monolithic: &Trajectory, what: &str) -> bool {
    assert_eq!(orchestrator.len(), monolithic.len(), "{what}: row counts");
    let mut identical = true;
    let mut worst = (0.0, "");
    for name in monolithic.names() {
        let reference = orchestrator
            .column(name)
            .unwrap_or_else(|| panic!("{what}: the orchestrator has no column {name}"));
        let ours = column(monolithic, name);
        let difference = max_difference(reference, ours);
        assert!(
            difference <= 1e-12,
            "{what}: {name} differs by up to {difference:e}"
        );
        if difference >= worst.0 {
            worst = (difference, name);
        }
        identical &= reference
            .iter()
            .zip(ours)
            .all(|(a, b)| a.to_bits() == b.to_bits());
    }
    eprintln!(
        "{what}: {} columns, max |orchestrator - monolithic| = {:e} ({})",
        monolithic.names().count(),
        worst.0,
        worst.1
    );
    identical
}

#[test]
fn the_monolithic_step_run_is_the_orchestrators_trajectory() {
    let h = 1e-3;
    let Some(orchestrator) = orchestrator_run("step", "paper", h) else {
        return;
    };
    let monolithic = monolithic_run("step", "paper", h, Record::All);
    assert_eq!(monolithic.len(), 50_001);
    // Every column of the orchestrator's results, in its order.
    assert_eq!(
        monolithic.names().collect::<Vec<_>>(),
        orchestrator
            .names()
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>()
    );
    // Not a comparison of two idle runs: both axes reach the 0.5 rad step, u and Ahat move.
    let (psi, phi, u1) = (
        column(&monolithic, "plant.psi"),
        column(&monolithic, "plant.phi"),
        column(&monolithic, "controller.u1"),
    );
    assert!((psi.last().unwrap() - 0.5).abs() < 0.01);
    assert!((phi.last().unwrap() - 0.5).abs() < 0.01);
    assert!(psi.iter().any(|psi| *psi < 0.0), "psi first dips (b1 < 0)");
    assert!(u1.iter().any(|u| (u - u1[0]).abs() > 0.1));
    let a_h21 = column(&monolithic, "controller.a_h21");
    assert!(
        (a_h21.last().unwrap() - a_h21[0]).abs() > 1e-6,
        "Ahat adapts"
    );
    let identical = assert_agree(&orchestrator, &monolithic, "step, paper");
    // Same operations in the same order: nothing should round differently.
    assert!(identical, "step, paper: within 1e-12 but not bit-identical");
}

#[test]
fn disturbances_and_the_robust_preset_agree_too() {
    // Exercises the disturbance inputs of the plant and a preset that changes the defaults.
    let h = 2e-3;
    let Some(orchestrator) = orchestrator_run("disturbance-sine", "robust", h) else {
        return;
    };
    let robust = monolithic_run("disturbance-sine", "robust", h, Record::All);
    assert_eq!(robust.len(), 25_001);
    let identical = assert_agree(&orchestrator, &robust, "disturbance-sine, robust");
    assert!(identical, "disturbance-sine, robust: not bit-identical");
    // The disturbance acts, and the preset matters (W = 2 instead of 1), so the agreement shows
    // that both are applied alike.
    assert!(column(&robust, "plant.d_psi").iter().any(|d| d.abs() > 0.3));
    let paper = monolithic_run("disturbance-sine", "paper", h, Record::All);
    assert!(
        max_difference(
            column(&paper, "controller.u1"),
            column(&robust, "controller.u1")
        ) > 1e-3
    );
}

#[test]
fn the_short_recording_is_a_selection_of_the_same_values() {
    let h = 1e-3;
    let all = monolithic_run("track-sine", "paper", h, Record::All);
    let angles = monolithic_run("track-sine", "paper", h, Record::Angles);
    assert_eq!(
        angles.names().collect::<Vec<_>>(),
        [
            "time",
            "plant.psi",
            "plant.phi",
            "controller.u1",
            "controller.u2"
        ]
    );
    for name in angles.names() {
        assert_eq!(column(&angles, name), column(&all, name), "{name}");
    }
    assert_eq!(all.names().collect::<Vec<_>>(), ALL_COLUMNS);
}

#[test]
fn presets_map_onto_the_controller_configuration() {
    let paper = controller_config("paper").unwrap();
    assert_eq!(paper, fmu_controller::ControllerConfig::default());
    let robust = controller_config("robust").unwrap();
    assert_eq!(robust.hs.law.switching.w, 2.0);
    assert_eq!(robust.vs.law.switching.w, 2.0);
    assert_eq!(robust.vs.law.u_min, -0.4455);
    assert_eq!(robust.hs.law.u_min, paper.hs.law.u_min);
    let error = controller_config("aggressive").unwrap_err();
    assert!(
        error.contains("paper") && error.contains("robust"),
        "{error}"
    );
}

#[test]
fn the_grid_needs_a_whole_number_of_steps() {
    assert_eq!(step_count(50.0, 1e-3), Ok(50_000));
    assert_eq!(step_count(0.3, 0.1), Ok(3));
    assert_eq!(step_count(0.0, 1e-3), Ok(0));
    assert!(step_count(1.0, 0.3).is_err());
    assert!(step_count(1.0, 0.0).is_err());
    assert!(step_count(f64::NAN, 1e-3).is_err());
}

#[test]
fn the_csv_reads_back_exactly() {
    let scenario = scenarios::scenario("step").unwrap();
    for (record, header) in [
        (
            Record::Angles,
            "time,plant.psi,plant.phi,controller.u1,controller.u2".to_string(),
        ),
        (Record::All, ALL_COLUMNS.join(",")),
    ] {
        let trajectory = simulate(
            &ScenarioSignals::of(scenario),
            &controller_config("paper").unwrap(),
            &Ce150Parameters::default(),
            0.05,
            1e-3,
            record,
        )
        .unwrap();
        assert_eq!(trajectory.len(), 51);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("monolithic.csv");
        trajectory.write_csv(&path).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(header.as_str()));
        let rows: Vec<Vec<f64>> = lines
            .map(|line| line.split(',').map(|f| f.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 51);
        let names: Vec<&str> = trajectory.names().collect();
        for (k, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), names.len(), "row {k}");
            for (read, name) in row.iter().zip(&names) {
                let written = column(&trajectory, name)[k];
                assert_eq!(read.to_bits(), written.to_bits(), "row {k}, {name}");
            }
        }
    }
}
