//! The FISC's exact directional derivatives (the law and identifier differentiated by hand, the
//! switching law forward on dual numbers) against central differences at off-trim points, for
//! each switching law, and the nonzeros against the declared ModelStructure (the outputs'
//! dependencies on the 59 internal states included).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../../fmi-export/tests/support/directional.rs"]
mod directional;

use fmi_export::instance::Instance;
use fmu_controller::FiscFmu;

const SWITCHING: u32 = 1;
const W_H: u32 = 219;
const SIGMA_H: u32 = 103;
const SIGMA_V: u32 = 104;
const STATES: usize = 59;

/// The measured plant state and references at initialization (Xhat(0)), then at the points:
/// near the references with small motor states, so that sigma is inside the boundary layer
/// (|sigma| < Phi = 0.09) where the fuzzy laws are not saturated, and one point outside it.
const START: [f64; 15] = [
    0.48, 0.01, 0.02, 0.02, 0.19, 0.01, 0.01, 0.01, 0.001, 0.5, 0.0, 0.0, 0.2, 0.0, 0.0,
];
const POINTS: [[f64; 15]; 3] = [
    [
        0.49, 0.012, 0.015, 0.02, 0.195, 0.008, 0.012, 0.01, 0.0005, 0.5, 0.002, 0.0, 0.2, -0.001,
        0.0,
    ],
    [
        0.51, -0.02, 0.01, 0.015, 0.21, -0.01, 0.005, 0.008, -0.0008, 0.5, 0.0, 0.0, 0.2, 0.0, 0.0,
    ],
    [
        0.52, 0.1, 0.4, 0.42, 0.3, -0.05, 0.2, 0.22, -0.003, 0.5, 0.0, 0.0, 0.25, 0.0, 0.0,
    ],
];

fn set_inputs(instance: &mut Instance<FiscFmu>, values: &[f64; 15]) {
    let vrs: Vec<u32> = (1..=15).collect();
    instance.set_real(&vrs, values).unwrap();
}

fn law(code: i32) -> impl FnOnce(&mut Instance<FiscFmu>) {
    move |instance| {
        set_inputs(instance, &START);
        instance.set_integer(&[SWITCHING], &[code]).unwrap();
    }
}

/// Moves the 59 internal states off their initial values: z, Xhat and every entry of Ahat.
fn move_states(instance: &mut Instance<FiscFmu>, k: usize) {
    let mut x = [0.0; STATES];
    instance.get_continuous_states(&mut x).unwrap();
    for (i, v) in x.iter_mut().enumerate() {
        let wobble = ((i * 7 + k * 3) as f64 * 0.37).sin();
        *v = *v * (1.0 + 0.1 * wobble) + 0.002 * wobble;
    }
    instance.set_continuous_states(&x).unwrap();
}

fn sigmas(instance: &mut Instance<FiscFmu>) -> [f64; 2] {
    let mut sigma = [0.0; 2];
    instance.get_real(&[SIGMA_H, SIGMA_V], &mut sigma).unwrap();
    sigma
}

#[test]
fn model_exchange_jacobians_match_central_differences_for_both_fuzzy_laws() {
    let md = directional::description::<FiscFmu>();
    for (code, name) in [(1, "takagi_sugeno"), (2, "mamdani")] {
        let mut instance = directional::model_exchange_with::<FiscFmu>(&[], law(code));
        for (k, point) in POINTS.iter().enumerate() {
            set_inputs(&mut instance, point);
            move_states(&mut instance, k);
            let sigma = sigmas(&mut instance);
            let jacobian = directional::jacobian(&mut instance, true);
            let worst = jacobian.assert_matches_central_differences(1e-6);
            let nonzeros = jacobian.assert_within_declared_structure(&md);
            println!(
                "FISC ME {name} point {k} (sigma {sigma:?}): {}x{} Jacobian, {nonzeros} nonzeros, \
                 worst relative difference {worst:.1e}",
                jacobian.rows.len(),
                jacobian.columns.len()
            );
            assert!(nonzeros > 150, "{nonzeros}");
            if k < 2 {
                assert!(sigma.iter().all(|s| s.abs() < 0.09), "{sigma:?}");
            }
        }
        directional::assert_refusals(&mut instance, W_H, true);
    }
}

#[test]
fn co_simulation_jacobians_match_central_differences_for_every_law() {
    let md = directional::description::<FiscFmu>();
    for code in [1, 2, 3] {
        let mut instance = directional::co_simulation_with::<FiscFmu>(&[], law(code));
        let mut time = 0.0;
        for point in &POINTS {
            set_inputs(&mut instance, point);
            for _ in 0..5 {
                instance.do_step(time, 0.01).unwrap();
                time += 0.01;
            }
            let jacobian = directional::jacobian(&mut instance, false);
            let worst = jacobian.assert_matches_central_differences(1e-6);
            let nonzeros = jacobian.assert_within_declared_structure(&md);
            let sigma = sigmas(&mut instance);
            println!(
                "FISC CS law {code} (sigma {sigma:?}): {nonzeros} nonzeros, worst {worst:.1e}"
            );
            assert!(nonzeros >= 10, "{nonzeros}");
        }
        directional::assert_refusals(&mut instance, W_H, false);
    }
}
