//! The PID's exact directional derivatives (Co-Simulation: outputs with respect to inputs, by
//! forward-mode differentiation of the law) against central differences, within the declared
//! ModelStructure, inside the limits and at a saturated output.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../../fmi-export/tests/support/directional.rs"]
mod directional;

use fmu_pid::PidFmu;

const KP_PSI: u32 = 201;

/// Inputs 1..=15 (x[1]..x[9], the references) at an off-trim point.
fn set_inputs(instance: &mut fmi_export::instance::Instance<PidFmu>, values: &[f64; 15]) {
    let vrs: Vec<u32> = (1..=15).collect();
    instance.set_real(&vrs, values).unwrap();
}

#[test]
fn co_simulation_jacobians_match_central_differences_and_the_declared_structure() {
    let md = directional::description::<PidFmu>();
    let mut instance = directional::co_simulation::<PidFmu>(&[]);
    // Near the references (inside the limits), then far off (u1 and u2 saturated).
    let points = [
        [
            0.45, 0.1, 0.3, 0.3, 0.2, -0.05, 0.1, 0.1, 0.0, 0.5, 0.01, 0.0, 0.25, 0.0, 0.0,
        ],
        [
            -0.5, 0.0, 0.3, 0.3, 2.2, 0.0, 0.1, 0.1, 0.0, 12.0, 0.0, 0.0, -2.0, 0.0, 0.0,
        ],
    ];
    let mut time = 0.0;
    for (k, point) in points.iter().enumerate() {
        set_inputs(&mut instance, point);
        // A few steps so that the integral states are not zero.
        for _ in 0..3 {
            instance.do_step(time, 0.25).unwrap();
            time += 0.25;
        }
        let jacobian = directional::jacobian(&mut instance, false);
        let worst = jacobian.assert_matches_central_differences(1e-6);
        let nonzeros = jacobian.assert_within_declared_structure(&md);
        println!("PID CS point {k}: {nonzeros} nonzeros, worst relative difference {worst:.1e}");
        let limited_nonzeros = jacobian
            .rows
            .iter()
            .enumerate()
            .filter(|(_, (name, _))| name == "u1" || name == "u2")
            .flat_map(|(i, _)| {
                let m = jacobian.columns.len();
                jacobian.exact[i * m..(i + 1) * m].to_vec()
            })
            .filter(|&v| v != 0.0)
            .count();
        // Inside the limits u1, u2 move with three inputs each; saturated, with none.
        assert_eq!(limited_nonzeros, if k == 0 { 6 } else { 0 }, "point {k}");
    }
    directional::assert_refusals(&mut instance, KP_PSI, false);
}
