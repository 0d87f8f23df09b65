//! The FISC model in closed loop with the nonlinear CE150 of docs/model.md section 2 (a plant
//! written out here, independent of the plant crate), co-simulated as section 6 prescribes:
//! Gauss-Seidel, controller first, h = 1 ms, plant RK4 with the inputs held.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmi_export::{Model, Value};
use fmu_controller::FiscFmu;

/// Table 2.
struct Ce150 {
    tau_g: f64,
    a1: f64,
    b1: f64,
    a2: f64,
    b2: f64,
    b_psi: f64,
    i_psi: f64,
    b_phi: f64,
    i_phi: f64,
    t1: f64,
    t2: f64,
    k_r: f64,
    t_or: f64,
    t_pr: f64,
    k_gyro: f64,
}

const CE150: Ce150 = Ce150 {
    tau_g: 0.0383,
    a1: 0.186,
    b1: -0.0445,
    a2: 0.033,
    b2: 0.0294,
    b_psi: 0.005,
    i_psi: 0.00437,
    b_phi: 0.00869,
    i_phi: 0.00414,
    t1: 0.1,
    t2: 0.25,
    k_r: -0.00891,
    t_or: 2.7,
    t_pr: 0.75,
    k_gyro: 0.015,
};

impl Ce150 {
    /// (4.1) with the corrections of docs/model.md; `u` already limited to [-1, 1].
    fn rates(&self, x: &[f64; 9], u1: f64, u2: f64) -> [f64; 9] {
        let p = self;
        [
            x[1],
            (-p.tau_g * x[0].sin() - p.b_psi * x[1] + p.a1 * x[2] * x[2] + p.b1 * x[2]
                - p.k_gyro * x[0].cos() * x[5] * u1)
                / p.i_psi,
            (x[3] - x[2]) / p.t1,
            (u1 - x[3]) / p.t1,
            x[5],
            (-p.b_phi * x[5] + p.a2 * x[6] * x[6] + p.b2 * x[6]
                - x[8]
                - p.k_r * p.t_or / p.t_pr * u1)
                / p.i_phi,
            (x[7] - x[6]) / p.t2,
            (u2 - x[7]) / p.t2,
            -x[8] / p.t_pr + (p.k_r / p.t_pr - p.k_r * p.t_or / (p.t_pr * p.t_pr)) * u1,
        ]
    }

    fn rk4(&self, x: &mut [f64; 9], u1: f64, u2: f64, h: f64) {
        let (u1, u2) = (u1.clamp(-1.0, 1.0), u2.clamp(-1.0, 1.0));
        let shifted = |x: &[f64; 9], k: &[f64; 9], s: f64| -> [f64; 9] {
            std::array::from_fn(|i| x[i] + s * k[i])
        };
        let k1 = self.rates(x, u1, u2);
        let k2 = self.rates(&shifted(x, &k1, h / 2.0), u1, u2);
        let k3 = self.rates(&shifted(x, &k2, h / 2.0), u1, u2);
        let k4 = self.rates(&shifted(x, &k3, h), u1, u2);
        for i in 0..9 {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

fn real_setter(name: &str) -> fn(&mut FiscFmu, f64) {
    let variable = FiscFmu::declaration()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap();
    match variable.value {
        Value::Real { set: Some(set), .. } => set,
        _ => panic!("{name}"),
    }
}

fn real_getter(name: &str) -> fn(&FiscFmu) -> f64 {
    let variable = FiscFmu::declaration()
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap();
    match variable.value {
        Value::Real { get, .. } => get,
        _ => panic!("{name}"),
    }
}

/// `(psi_ref, phi_ref)` at `t` (no derivatives: the paper's step and square waves).
type Scenario = fn(f64) -> (f64, f64);

struct Trace {
    time: Vec<f64>,
    psi: Vec<f64>,
    phi: Vec<f64>,
    psi_ref: Vec<f64>,
    phi_ref: Vec<f64>,
    u1: Vec<f64>,
    u2: Vec<f64>,
}

fn simulate(preset: &str, switching: i32, scenario: Scenario, duration: f64) -> Trace {
    let h = 1e-3;
    let mut controller = FiscFmu::new();
    controller.apply_preset(preset).unwrap();
    let switching_variable = FiscFmu::declaration()
        .variables
        .iter()
        .find(|v| v.name == "switching")
        .unwrap();
    match switching_variable.value {
        Value::Enumeration { set: Some(set), .. } => set(&mut controller, switching),
        _ => panic!("switching is an enumeration"),
    }
    controller.validate().unwrap();
    controller.initialize(0.0).unwrap();
    let state_setters: Vec<_> = (1..=9).map(|i| real_setter(&format!("x[{i}]"))).collect();
    let (set_psi_ref, set_phi_ref) = (real_setter("psi_ref"), real_setter("phi_ref"));
    let (get_u1, get_u2) = (real_getter("u1"), real_getter("u2"));
    let mut x = [0.0; 9];
    let steps = (duration / h).round() as usize;
    let mut trace = Trace {
        time: Vec::with_capacity(steps),
        psi: Vec::with_capacity(steps),
        phi: Vec::with_capacity(steps),
        psi_ref: Vec::with_capacity(steps),
        phi_ref: Vec::with_capacity(steps),
        u1: Vec::with_capacity(steps),
        u2: Vec::with_capacity(steps),
    };
    for k in 0..steps {
        let t = k as f64 * h;
        let (psi_ref, phi_ref) = scenario(t);
        for (set, &value) in state_setters.iter().zip(&x) {
            set(&mut controller, value);
        }
        set_psi_ref(&mut controller, psi_ref);
        set_phi_ref(&mut controller, phi_ref);
        controller.compute_outputs();
        let (u1, u2) = (get_u1(&controller), get_u2(&controller));
        trace.time.push(t);
        trace.psi.push(x[0]);
        trace.phi.push(x[4]);
        trace.psi_ref.push(psi_ref);
        trace.phi_ref.push(phi_ref);
        trace.u1.push(u1);
        trace.u2.push(u2);
        controller.do_step(t, h).unwrap();
        CE150.rk4(&mut x, u1, u2, h);
    }
    trace
}

/// Mean |e| over the samples with `from <= t < to`.
fn mean_abs_error(time: &[f64], y: &[f64], reference: &[f64], from: f64, to: f64) -> f64 {
    let errors: Vec<f64> = time
        .iter()
        .zip(y.iter().zip(reference))
        .filter(|(t, _)| **t >= from && **t < to)
        .map(|(_, (y, r))| (y - r).abs())
        .collect();
    errors.iter().sum::<f64>() / errors.len() as f64
}

fn step_scenario(_t: f64) -> (f64, f64) {
    (0.5, 0.5)
}

fn square_scenario(t: f64) -> (f64, f64) {
    if ((t / 10.0).floor() as i64) % 2 == 0 {
        (0.5, 0.5)
    } else {
        (0.25, -0.5)
    }
}

/// docs/model.md section 9: on `step` with the paper preset, no steady-state error on either
/// axis (the integral action drives it out: psi within 10 s, phi more slowly), psi first dips
/// negative (b1 < 0), phi overshoots a few percent.
#[test]
fn paper_preset_step_response_has_no_steady_state_error() {
    let trace = simulate("paper", TAKAGI_SUGENO, step_scenario, 30.0);
    let error = |y: &[f64], r: &[f64], from| mean_abs_error(&trace.time, y, r, from, from + 5.0);
    let (psi_early, psi_late) = (
        error(&trace.psi, &trace.psi_ref, 15.0),
        error(&trace.psi, &trace.psi_ref, 25.0),
    );
    let (phi_early, phi_late) = (
        error(&trace.phi, &trace.phi_ref, 15.0),
        error(&trace.phi, &trace.phi_ref, 25.0),
    );
    let phi_peak = trace.phi.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let psi_min = trace.psi.iter().cloned().fold(f64::INFINITY, f64::min);
    eprintln!(
        "paper step: mean |e_psi| {psi_early:.2e} (15-20 s), {psi_late:.2e} (25-30 s); mean |e_phi| \
         {phi_early:.2e}, {phi_late:.2e}; phi overshoot {:.1} %, psi minimum {psi_min:.4}",
        100.0 * (phi_peak - 0.5) / 0.5
    );
    assert!(psi_late < 1e-4, "psi steady-state error {psi_late}");
    assert!(
        phi_late < 5e-3 && phi_late < 0.5 * phi_early,
        "phi error {phi_early} -> {phi_late}"
    );
    assert!(psi_min < 0.0, "psi first dips negative");
    assert!(
        phi_peak > 0.5 && phi_peak < 0.5 * 1.15,
        "phi overshoot {phi_peak}"
    );
}

/// docs/model.md section 5: W = 1 is below the sufficient switching gain, and a negative phi step
/// drives u2 below the tail rotor's turning point -0.4455, where the loop loses authority. This
/// documents the known fragility of the paper preset (the FMU documentation says the same).
#[test]
fn paper_preset_runs_away_on_the_square_wave_as_documented() {
    let trace = simulate("paper", TAKAGI_SUGENO, square_scenario, 20.0);
    let before_switch = mean_abs_error(&trace.time, &trace.phi, &trace.phi_ref, 8.0, 10.0);
    let after_switch = mean_abs_error(&trace.time, &trace.phi, &trace.phi_ref, 18.0, 20.0);
    let lowest_u2 = trace.u2.iter().cloned().fold(f64::INFINITY, f64::min);
    eprintln!(
        "paper square: mean |e_phi| {before_switch:.2e} (8-10 s), {after_switch:.2e} (18-20 s); \
         lowest u2 {lowest_u2:.3}"
    );
    assert!(before_switch < 0.02, "tracks the first half period");
    assert!(
        after_switch > 1.0,
        "expected the documented run-away, got {after_switch}"
    );
    assert!(lowest_u2 < -0.4455);
}

#[test]
fn robust_preset_holds_the_square_wave() {
    let trace = simulate("robust", TAKAGI_SUGENO, square_scenario, 20.0);
    for window in 0..2 {
        let end = 10.0 * (window + 1) as f64;
        let psi_error = mean_abs_error(&trace.time, &trace.psi, &trace.psi_ref, end - 2.0, end);
        let phi_error = mean_abs_error(&trace.time, &trace.phi, &trace.phi_ref, end - 2.0, end);
        eprintln!(
            "robust square, {:>2}-{end} s: mean |e_psi| {psi_error:.2e}, mean |e_phi| {phi_error:.2e}",
            end - 2.0
        );
        assert!(
            psi_error < 0.03 && phi_error < 0.01,
            "window ending at {end} s"
        );
    }
}

const TAKAGI_SUGENO: i32 = 1;
const MAMDANI: i32 = 2;
const SIGN: i32 = 3;

/// Total variation of `u` per second, over the samples from `from` seconds on.
fn chattering(trace: &Trace, u: &[f64], from: f64) -> f64 {
    let first = trace.time.iter().position(|&t| t >= from).unwrap();
    let span = trace.time[trace.time.len() - 1] - trace.time[first];
    u[first..]
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .sum::<f64>()
        / span
}

#[test]
fn sign_law_chatters_far_more_than_the_fuzzy_laws() {
    let duration = 6.0;
    let runs =
        [TAKAGI_SUGENO, MAMDANI, SIGN].map(|law| simulate("paper", law, step_scenario, duration));
    let tv: Vec<(f64, f64)> = runs
        .iter()
        .map(|trace| {
            (
                chattering(trace, &trace.u1, 3.0),
                chattering(trace, &trace.u2, 3.0),
            )
        })
        .collect();
    eprintln!(
        "TV(u)/s over 3-6 s, (u1, u2): takagi_sugeno {:?}, mamdani {:?}, sign {:?}",
        tv[0], tv[1], tv[2]
    );
    for fuzzy in &tv[..2] {
        assert!(
            tv[2].0 > 100.0 * fuzzy.0,
            "u1: sign {} vs fuzzy {}",
            tv[2].0,
            fuzzy.0
        );
        assert!(
            tv[2].1 > 100.0 * fuzzy.1,
            "u2: sign {} vs fuzzy {}",
            tv[2].1,
            fuzzy.1
        );
    }
}
