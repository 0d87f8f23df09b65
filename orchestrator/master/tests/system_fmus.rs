//! The bundled system with the packaged FMUs (`target/fmu/CE150.fmu`, `target/fmu/FISC.fmu`):
//! the SSD agrees with the FMUs' model descriptions (names, kinds, types, feedthrough), and the
//! master reproduces, call for call, the scheme of docs/model.md section 6 written out by hand over the
//! importer's API.
//!
//! Needs the FMUs built (`cargo xtask` packages them into target/fmu); without them the tests
//! print "skipped", unless ORCHESTRATOR_REQUIRE_FMUS is set, in which case they fail.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod packaged;

use cosim_master::{Algorithm, CoSimulationUnit, Master, MasterSettings, Results, Signal, Signals};
use fmi_import::{Fmu, Instance};
use ssp_system::ResolvedSystem;

/// The two FMUs, or `None` (with a note) when they are not built.
fn fmus() -> Option<(ResolvedSystem, Vec<Fmu>)> {
    packaged::packaged_system()
}

fn instances(fmus: &[Fmu], system: &ResolvedSystem) -> Vec<Instance> {
    fmus.iter()
        .zip(&system.components)
        .map(|(fmu, c)| Instance::instantiate(fmu, &c.name, false, false).unwrap())
        .collect()
}

fn step_signals() -> Signals {
    Signals::new()
        .with("controller.psi_ref", Signal::Constant(0.5))
        .with("controller.phi_ref", Signal::Constant(0.5))
        .with("controller.dpsi_ref", Signal::Constant(0.0))
        .with("controller.ddpsi_ref", Signal::Constant(0.0))
        .with("controller.dphi_ref", Signal::Constant(0.0))
        .with("controller.ddphi_ref", Signal::Constant(0.0))
        .with("plant.d_psi", Signal::Constant(0.0))
        .with("plant.d_phi", Signal::Constant(0.0))
}

fn run(system: &ResolvedSystem, fmus: &[Fmu], algorithm: Algorithm, stop: f64) -> Results {
    let settings = MasterSettings {
        algorithm,
        ..MasterSettings::new(0.0, stop, 0.001)
    };
    let mut master =
        Master::new(system, instances(fmus, system), step_signals(), settings).unwrap();
    assert!(master.warnings().is_empty(), "{:?}", master.warnings());
    master.run().unwrap()
}

#[test]
fn the_bundled_ssd_matches_the_packaged_fmus() {
    let Some((system, _fmus)) = fmus() else {
        return;
    };
    // The only warnings: the open inputs (references, disturbances), which a run feeds by name.
    let mut open: Vec<&str> = system
        .warnings
        .iter()
        .map(|w| w.unconnected_input.as_deref().unwrap_or(&w.message))
        .collect();
    open.sort_unstable();
    assert_eq!(
        open,
        [
            "controller.ddphi_ref",
            "controller.ddpsi_ref",
            "controller.dphi_ref",
            "controller.dpsi_ref",
            "controller.phi_ref",
            "controller.psi_ref",
            "plant.d_phi",
            "plant.d_psi"
        ]
    );
    assert!(system.system_inputs.is_empty() && system.system_outputs.is_empty());
    // The plant declares no feedthrough, the controller does: plant first.
    assert_eq!(system.order, vec![0, 1]);
    let (plant, controller) = (&system.components[0], &system.components[1]);
    assert!(!plant.has_feedthrough(), "{:?}", plant.inputs);
    for name in ["x[1]", "x[9]", "psi_ref", "ddphi_ref"] {
        let input = &controller.inputs[controller.input_index(name).unwrap()];
        assert!(input.feedthrough, "controller.{name} should feed u through");
    }
}

/// docs/model.md's scheme written out by hand over the importer's API.
fn by_hand(system: &ResolvedSystem, fmus: &[Fmu], steps: usize, h: f64) -> (Vec<f64>, Vec<f64>) {
    let mut units = instances(fmus, system);
    let (plant, controller) = (&system.components[0], &system.components[1]);
    let vr_in = |c: &ssp_system::ResolvedComponent, n: &str| {
        c.inputs[c.input_index(n).unwrap()].value_reference
    };
    let vr_out = |c: &ssp_system::ResolvedComponent, n: &str| {
        c.outputs[c.output_index(n).unwrap()].value_reference
    };
    let x_out: Vec<u32> = (1..=9).map(|i| vr_out(plant, &format!("x[{i}]"))).collect();
    let mut controller_in: Vec<u32> = (1..=9)
        .map(|i| vr_in(controller, &format!("x[{i}]")))
        .collect();
    for r in [
        "psi_ref",
        "dpsi_ref",
        "ddpsi_ref",
        "phi_ref",
        "dphi_ref",
        "ddphi_ref",
    ] {
        controller_in.push(vr_in(controller, r));
    }
    let u_out = [vr_out(controller, "u1"), vr_out(controller, "u2")];
    let plant_in = [
        vr_in(plant, "u1"),
        vr_in(plant, "u2"),
        vr_in(plant, "d_psi"),
        vr_in(plant, "d_phi"),
    ];
    let refs = [0.5, 0.0, 0.0, 0.5, 0.0, 0.0];

    let stop = steps as f64 * h;
    for unit in &mut units {
        CoSimulationUnit::setup_experiment(unit, None, 0.0, Some(stop)).unwrap();
        CoSimulationUnit::enter_initialization_mode(unit).unwrap();
    }
    let (mut psi, mut u1) = (Vec::new(), Vec::new());
    let mut x = [0.0; 9];
    let mut u = [0.0; 2];
    let exchange = |units: &mut [Instance], x: &mut [f64; 9], u: &mut [f64; 2]| {
        // 1) plant state x_k 2) set x_k and the references on the controller 3) u_k
        // 4) set u_k and the disturbances on the plant.
        units[0].get_real(&x_out, x).unwrap();
        let mut inputs = x.to_vec();
        inputs.extend(refs);
        units[1].set_real(&controller_in, &inputs).unwrap();
        units[1].get_real(&u_out, u).unwrap();
        units[0]
            .set_real(&plant_in, &[u[0], u[1], 0.0, 0.0])
            .unwrap();
    };
    exchange(&mut units, &mut x, &mut u);
    for unit in &mut units {
        CoSimulationUnit::exit_initialization_mode(unit).unwrap();
    }
    for k in 0..=steps {
        exchange(&mut units, &mut x, &mut u);
        psi.push(x[0]);
        u1.push(u[0]);
        if k < steps {
            let t = k as f64 * h;
            // 5) both step from t_k.
            units[0].do_step(t, h, true).unwrap();
            units[1].do_step(t, h, true).unwrap();
        }
    }
    (psi, u1)
}

#[test]
fn gauss_seidel_reproduces_the_design_note_scheme_with_the_real_fmus() {
    let Some((system, fmus)) = fmus() else {
        return;
    };
    let steps = 500;
    let results = run(&system, &fmus, Algorithm::GaussSeidel, steps as f64 * 0.001);
    let (psi, u1) = by_hand(&system, &fmus, steps, 0.001);
    assert_eq!(results.column("plant.x[1]").unwrap(), psi.as_slice());
    assert_eq!(results.column("controller.u1").unwrap(), u1.as_slice());
    // The system has no outputs of its own: the plant's are recorded.
    assert!(results.column("psi").is_none() && results.column("plant.psi").is_some());
    // The controller acts: u1 moves off zero and stays within its limits.
    assert!(u1.iter().any(|u| u.abs() > 1e-3));
    assert!(u1.iter().all(|u| (-1.0..=1.0).contains(u)), "{u1:?}");
}

#[test]
fn threaded_jacobi_matches_sequential_jacobi_with_the_real_fmus() {
    let Some((system, fmus)) = fmus() else {
        return;
    };
    let sequential = run(&system, &fmus, Algorithm::Jacobi { threads: false }, 0.3);
    let threaded = run(&system, &fmus, Algorithm::Jacobi { threads: true }, 0.3);
    assert_eq!(sequential, threaded);
    let gauss_seidel = run(&system, &fmus, Algorithm::GaussSeidel, 0.3);
    assert_ne!(
        sequential.column("controller.u1"),
        gauss_seidel.column("controller.u1")
    );
}
