//! The PID model in closed loop with the CE150 model of the plant crate (its physics, without
//! FMI), co-simulated as the FMUs are: Gauss-Seidel, controller first, h = 1 ms, plant RK4 with
//! the inputs held. The `step` scenario: psi_ref = phi_ref = 0.5 rad from rest, 50 s.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_export::Model;
use fmu_pid::PidFmu;
use fmu_plant::model::{Ce150Inputs, Ce150Parameters, integrate};

struct Run {
    psi: Vec<f64>,
    phi: Vec<f64>,
    u2: Vec<f64>,
}

fn step_run(preset: &str) -> Run {
    let (h, n) = (1e-3, 50_000);
    let plant = Ce150Parameters::default();
    let mut x = [0.0; 9];
    let mut pid = PidFmu::new();
    pid.apply_preset(preset).unwrap();
    pid.validate().unwrap();
    pid.initialize(0.0).unwrap();
    pid.set_by_name("psi_ref", 0.5).unwrap();
    pid.set_by_name("phi_ref", 0.5).unwrap();
    let names = [
        "x[1]", "x[2]", "x[3]", "x[4]", "x[5]", "x[6]", "x[7]", "x[8]", "x[9]",
    ];
    let mut run = Run {
        psi: Vec::with_capacity(n + 1),
        phi: Vec::with_capacity(n + 1),
        u2: Vec::with_capacity(n + 1),
    };
    for k in 0..=n {
        for (name, value) in names.iter().zip(x) {
            pid.set_by_name(name, value).unwrap();
        }
        pid.compute_outputs();
        let outputs = *pid.outputs();
        run.psi.push(x[0]);
        run.phi.push(x[4]);
        run.u2.push(outputs.phi.limited);
        if k == n {
            break;
        }
        pid.do_step(k as f64 * h, h).unwrap();
        let inputs = Ce150Inputs {
            u1: outputs.psi.limited,
            u2: outputs.phi.limited,
            d_psi: 0.0,
            d_phi: 0.0,
        };
        integrate(&plant, &mut x, &inputs, h).unwrap();
    }
    run
}

/// The last time the signal was outside the 2 % band of the 0.5 rad step.
fn settling_time(y: &[f64]) -> f64 {
    let outside = y.iter().rposition(|v| (v - 0.5).abs() > 0.01).unwrap_or(0);
    (outside + 1) as f64 * 1e-3
}

#[test]
fn the_step_settles_on_both_axes_with_a_large_azimuth_overshoot() {
    let run = step_run("paper");
    let last_5_s = run.psi.len() - 5000;
    for (name, y) in [("psi", &run.psi), ("phi", &run.phi)] {
        let mean_error: f64 = y[last_5_s..].iter().map(|v| (v - 0.5).abs()).sum::<f64>() / 5000.0;
        let settling = settling_time(y);
        println!("{name}: settles at {settling:.3} s, mean |e| over the last 5 s {mean_error:.2e}");
        assert!(
            mean_error < 1e-3,
            "{name} has a steady-state error {mean_error}"
        );
        assert!(settling < 45.0, "{name} has not settled by 45 s");
    }
    let overshoot = |y: &[f64]| (y.iter().cloned().fold(f64::MIN, f64::max) - 0.5) / 0.5 * 100.0;
    let (psi_overshoot, phi_overshoot) = (overshoot(&run.psi), overshoot(&run.phi));
    println!("overshoot: psi {psi_overshoot:.1} %, phi {phi_overshoot:.1} %");
    // The design expects far more phi overshoot than the FISC's few percent: around 100 %.
    assert!(
        (50.0..200.0).contains(&phi_overshoot),
        "phi overshoot {phi_overshoot} %"
    );
}

#[test]
fn the_robust_preset_holds_u2_at_the_tail_turning_point_and_still_settles() {
    // On the paper preset the azimuth loop drives u2 below -b2/(2 a2) = -0.4455 ...
    let paper = step_run("paper");
    let paper_lowest = paper.u2.iter().cloned().fold(f64::MAX, f64::min);
    // ... the robust preset stops it there ...
    let robust = step_run("robust");
    let robust_lowest = robust.u2.iter().cloned().fold(f64::MAX, f64::min);
    println!("lowest u2: paper {paper_lowest}, robust {robust_lowest}");
    assert!(
        paper_lowest < -0.4455,
        "the paper run never reaches the turning point"
    );
    assert_eq!(robust_lowest, -0.4455, "the robust limit does not bind");
    // ... and the step still settles.
    let last_5_s = robust.phi.len() - 5000;
    let mean_error: f64 = robust.phi[last_5_s..]
        .iter()
        .map(|v| (v - 0.5).abs())
        .sum::<f64>()
        / 5000.0;
    assert!(
        mean_error < 1e-3,
        "robust phi steady-state error {mean_error}"
    );
}
