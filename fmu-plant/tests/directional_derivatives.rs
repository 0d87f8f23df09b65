//! The CE150's exact directional derivatives (forward-mode differentiation of (4.1)) against
//! central differences at off-trim points, within the declared ModelStructure, under Model
//! Exchange and Co-Simulation.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../../fmi-export/tests/support/directional.rs"]
mod directional;

use fmu_plant::Ce150Fmu;
use fmu_plant::fmu::vr;

/// Off-trim points: tilted, turning, rotors spinning, inputs inside the actuator range (and one
/// with `u1` saturated, where its column is the branch's: zero through the clip).
const POINTS: [([f64; 9], [f64; 4]); 3] = [
    (
        [0.4, -0.3, 0.35, 0.5, 0.2, 0.7, -0.2, 0.1, 0.003],
        [0.45, -0.1, 0.2, -0.3],
    ),
    (
        [-0.6, 1.1, -0.2, 0.8, -1.5, -0.4, 0.6, -0.7, -0.01],
        [-0.55, 0.65, 0.0, 1.0],
    ),
    (
        [1.2, 0.05, 0.9, 0.95, 3.0, 0.1, -0.8, 0.3, 0.02],
        [1.7, -0.2, -0.4, 0.1],
    ),
];

fn set_point(instance: &mut fmi_export::instance::Instance<Ce150Fmu>, x: &[f64; 9], u: &[f64; 4]) {
    instance.set_continuous_states(x).unwrap();
    instance
        .set_real(&[vr::U1, vr::U2, vr::D_PSI, vr::D_PHI], u)
        .unwrap();
}

#[test]
fn model_exchange_jacobians_match_central_differences_and_the_declared_structure() {
    let md = directional::description::<Ce150Fmu>();
    let mut instance = directional::model_exchange::<Ce150Fmu>(&[]);
    for (x, u) in &POINTS {
        set_point(&mut instance, x, u);
        let jacobian = directional::jacobian(&mut instance, true);
        let worst = jacobian.assert_matches_central_differences(1e-6);
        let nonzeros = jacobian.assert_within_declared_structure(&md);
        println!(
            "CE150 ME at x = {x:?}: {nonzeros} nonzeros, worst relative difference {worst:.1e}"
        );
        assert!(nonzeros >= 30, "{nonzeros}");
    }
    // Saturated u1 (third point): der(x[4]) does not move with u1 (the clip's branch).
    let (x, u) = &POINTS[2];
    set_point(&mut instance, x, u);
    let der_x4 = fmu_plant::CE150_DECLARATION.derivative_value_reference(3);
    let mut out = [f64::NAN];
    instance
        .get_directional_derivative(&[der_x4], &[vr::U1], &[1.0], &mut out)
        .unwrap();
    assert_eq!(out[0], 0.0);
    directional::assert_refusals(&mut instance, vr::TAU_G, true);
}

#[test]
fn a_combined_direction_is_the_sum_of_its_columns() {
    let mut instance = directional::model_exchange::<Ce150Fmu>(&[]);
    let (x, u) = &POINTS[0];
    set_point(&mut instance, x, u);
    let jacobian = directional::jacobian(&mut instance, true);
    let rows: Vec<u32> = jacobian.rows.iter().map(|r| r.1).collect();
    let columns: Vec<u32> = jacobian.columns.iter().map(|c| c.1).collect();
    let seed: Vec<f64> = (0..columns.len()).map(|j| 0.3 - 0.1 * j as f64).collect();
    let mut out = vec![0.0; rows.len()];
    instance
        .get_directional_derivative(&rows, &columns, &seed, &mut out)
        .unwrap();
    let m = columns.len();
    for (i, &value) in out.iter().enumerate() {
        let expected: f64 = (0..m).map(|j| jacobian.exact[i * m + j] * seed[j]).sum();
        assert!(
            (value - expected).abs() <= 1e-12 * expected.abs().max(1.0),
            "{value} {expected}"
        );
    }
}

#[test]
fn co_simulation_outputs_do_not_move_with_the_inputs() {
    let mut instance = directional::co_simulation::<Ce150Fmu>(&[(vr::U1, 0.4)]);
    let jacobian = directional::jacobian(&mut instance, false);
    assert_eq!(jacobian.columns.len(), 4);
    assert!(jacobian.exact.iter().all(|&v| v == 0.0));
    jacobian.assert_matches_central_differences(1e-9);
    directional::assert_refusals(&mut instance, vr::TAU_G, false);
}
