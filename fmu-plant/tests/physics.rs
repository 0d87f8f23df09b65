#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
//! The CE150 physics (`fmu_plant::model`) against properties derived by hand from docs/model.md:
//! the linearisation at the origin, the nonlinear partial derivatives, the steady states, the
//! order of RK4, actuator clipping and the sub-step count.

use fmu_plant::model::{
    Ce150Inputs, Ce150Parameters, IntegrationError, MAX_SUBSTEPS, STATE_DIM, State, clip_actuator,
    derivatives, integrate, rk4_step, substep_count,
};

type Matrix9 = [[f64; STATE_DIM]; STATE_DIM];

/// Central finite differences of `derivatives` at (x0, u1, u2), zero disturbances:
/// `a[i][j] = d dx_i / d x_j`, `b[i][k] = d dx_i / d u_k`.
fn finite_difference_jacobian(
    p: &Ce150Parameters,
    x0: &State,
    u1: f64,
    u2: f64,
) -> (Matrix9, [[f64; 2]; STATE_DIM]) {
    let delta = 1e-6;
    let mut a = [[0.0; STATE_DIM]; STATE_DIM];
    for j in 0..STATE_DIM {
        let (mut plus, mut minus) = (*x0, *x0);
        plus[j] += delta;
        minus[j] -= delta;
        let fp = derivatives(p, &plus, u1, u2, 0.0, 0.0);
        let fm = derivatives(p, &minus, u1, u2, 0.0, 0.0);
        for i in 0..STATE_DIM {
            a[i][j] = (fp[i] - fm[i]) / (2.0 * delta);
        }
    }
    let mut b = [[0.0; 2]; STATE_DIM];
    let f1p = derivatives(p, x0, u1 + delta, u2, 0.0, 0.0);
    let f1m = derivatives(p, x0, u1 - delta, u2, 0.0, 0.0);
    let f2p = derivatives(p, x0, u1, u2 + delta, 0.0, 0.0);
    let f2m = derivatives(p, x0, u1, u2 - delta, 0.0, 0.0);
    for i in 0..STATE_DIM {
        b[i][0] = (f1p[i] - f1m[i]) / (2.0 * delta);
        b[i][1] = (f2p[i] - f2m[i]) / (2.0 * delta);
    }
    (a, b)
}

fn assert_close(what: &str, got: f64, want: f64, tolerance: f64) {
    assert!(
        (got - want).abs() <= tolerance * want.abs().max(1.0),
        "{what}: got {got}, want {want} (tolerance {tolerance}, relative above 1)"
    );
}

/// docs/model.md section 3: `A_h`, `A_v` (corrected: row 5 is -1/t_pr), `B_h`, `B_v`, and the
/// 9x9 Jacobian is block diagonal at the origin (the cross coupling is all in the nonlinear
/// terms), while `u1` reaches the azimuth subsystem through the reaction torque (the paper's
/// Delta F_v terms).
#[test]
fn jacobian_at_origin_matches_the_corrected_linear_model() {
    let p = Ce150Parameters::default();
    let (a, b) = finite_difference_jacobian(&p, &[0.0; STATE_DIM], 0.0, 0.0);

    let a_h = [
        [0.0, 1.0, 0.0, 0.0],
        [-p.tau_g / p.i_psi, -p.b_psi / p.i_psi, p.b1 / p.i_psi, 0.0],
        [0.0, 0.0, -1.0 / p.t1, 1.0 / p.t1],
        [0.0, 0.0, 0.0, -1.0 / p.t1],
    ];
    let a_v = [
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, -p.b_phi / p.i_phi, p.b2 / p.i_phi, 0.0, -1.0 / p.i_phi],
        [0.0, 0.0, -1.0 / p.t2, 1.0 / p.t2, 0.0],
        [0.0, 0.0, 0.0, -1.0 / p.t2, 0.0],
        [0.0, 0.0, 0.0, 0.0, -1.0 / p.t_pr],
    ];
    let mut expected_a = [[0.0; STATE_DIM]; STATE_DIM];
    for i in 0..4 {
        for j in 0..4 {
            expected_a[i][j] = a_h[i][j];
        }
    }
    for i in 0..5 {
        for j in 0..5 {
            expected_a[4 + i][4 + j] = a_v[i][j];
        }
    }
    for i in 0..STATE_DIM {
        for j in 0..STATE_DIM {
            assert_close(&format!("A[{i}][{j}]"), a[i][j], expected_a[i][j], 1e-6);
        }
    }

    let b_h = [0.0, 0.0, 0.0, 1.0 / p.t1];
    let b_v = [0.0, 0.0, 0.0, 1.0 / p.t2, 0.0];
    // u1 -> azimuth subsystem: the direct reaction term of dx6 and the input of dx9.
    let coupling_u1_to_v = [
        0.0,
        -p.k_r * p.t_or / (p.t_pr * p.i_phi),
        0.0,
        0.0,
        p.k_r / p.t_pr - p.k_r * p.t_or / (p.t_pr * p.t_pr),
    ];
    for i in 0..4 {
        assert_close(&format!("B[{i}][u1]"), b[i][0], b_h[i], 1e-6);
        assert_close(&format!("B[{i}][u2]"), b[i][1], 0.0, 1e-6);
    }
    for i in 0..5 {
        assert_close(
            &format!("B[{}][u1]", 4 + i),
            b[4 + i][0],
            coupling_u1_to_v[i],
            1e-6,
        );
        assert_close(&format!("B[{}][u2]", 4 + i), b[4 + i][1], b_v[i], 1e-6);
    }
    // The coupling entries are really there (not an artefact of a zero comparison).
    assert!(
        b[5][0] > 7.0 && b[8][0] > 0.03,
        "u1 coupling: {} {}",
        b[5][0],
        b[8][0]
    );

    // The numbers printed in docs/model.md, to their printed precision (half a unit of the
    // last printed digit).
    let printed = [
        ("a_h21", a[1][0], -8.764, 5e-4),
        ("a_h22", a[1][1], -1.144, 5e-4),
        ("a_h23", a[1][2], -10.18, 5e-3),
        ("a_v22", a[5][5], -2.099, 5e-4),
        ("a_v23", a[5][6], 7.101, 5e-4),
        ("a_v25", a[5][8], -241.5, 5e-2),
        ("a_v55", a[8][8], -1.333, 5e-4),
    ];
    for (name, got, want, half_digit) in printed {
        println!("{name}: finite differences {got:.6}, printed {want}");
        assert!(
            (got - want).abs() <= half_digit,
            "{name}: finite differences give {got}, docs/model.md prints {want}"
        );
    }
}

/// The nonlinear terms (sin/cos of x1, the squares, the gyroscopic product) by their partial
/// derivatives at a state away from the origin, written out by hand from (4.1).
#[test]
fn jacobian_away_from_origin_matches_hand_derived_partials() {
    let p = Ce150Parameters::default();
    let x: State = [0.6, -0.3, 0.45, 0.5, 1.2, 0.8, -0.25, -0.2, 0.01];
    let (u1, u2) = (0.42, -0.3);
    let (a, b) = finite_difference_jacobian(&p, &x, u1, u2);
    let (x1, x3, x6, x7) = (x[0], x[2], x[5], x[6]);

    let mut expected = [[0.0; STATE_DIM]; STATE_DIM];
    expected[0][1] = 1.0;
    expected[1][0] = (-p.tau_g * x1.cos() + p.k_gyro * x1.sin() * x6 * u1) / p.i_psi;
    expected[1][1] = -p.b_psi / p.i_psi;
    expected[1][2] = (2.0 * p.a1 * x3 + p.b1) / p.i_psi;
    expected[1][5] = -p.k_gyro * x1.cos() * u1 / p.i_psi;
    expected[2][2] = -1.0 / p.t1;
    expected[2][3] = 1.0 / p.t1;
    expected[3][3] = -1.0 / p.t1;
    expected[4][5] = 1.0;
    expected[5][5] = -p.b_phi / p.i_phi;
    expected[5][6] = (2.0 * p.a2 * x7 + p.b2) / p.i_phi;
    expected[5][8] = -1.0 / p.i_phi;
    expected[6][6] = -1.0 / p.t2;
    expected[6][7] = 1.0 / p.t2;
    expected[7][7] = -1.0 / p.t2;
    expected[8][8] = -1.0 / p.t_pr;
    for i in 0..STATE_DIM {
        for j in 0..STATE_DIM {
            assert_close(&format!("A[{i}][{j}]"), a[i][j], expected[i][j], 1e-6);
        }
    }

    let mut expected_b = [[0.0; 2]; STATE_DIM];
    expected_b[1][0] = -p.k_gyro * x1.cos() * x6 / p.i_psi;
    expected_b[3][0] = 1.0 / p.t1;
    expected_b[5][0] = -p.k_r * p.t_or / (p.t_pr * p.i_phi);
    expected_b[7][1] = 1.0 / p.t2;
    expected_b[8][0] = p.k_r / p.t_pr - p.k_r * p.t_or / (p.t_pr * p.t_pr);
    for i in 0..STATE_DIM {
        for k in 0..2 {
            assert_close(&format!("B[{i}][{k}]"), b[i][k], expected_b[i][k], 1e-6);
        }
    }
}

/// The values of (4.1) themselves at one state, term by term (the Jacobian tests cannot see a
/// wrong constant offset).
#[test]
fn derivatives_at_a_state_match_the_equations_term_by_term() {
    let p = Ce150Parameters::default();
    // x3 < 0: the square is literal (x3^2, not x3 |x3|).
    let x: State = [0.3, 0.2, -0.5, 0.55, -0.4, -0.1, 0.2, 0.25, 0.004];
    let (u1, u2, d_psi, d_phi) = (0.6, 0.15, 0.05, -0.02);
    let f = derivatives(&p, &x, u1, u2, d_psi, d_phi);
    let dx2 = (-0.0383 * 0.3f64.sin() - 0.005 * 0.2 + 0.186 * 0.25 + 0.0445 * 0.5
        - 0.015 * 0.3f64.cos() * -0.1 * 0.6)
        / 0.00437
        + 0.05;
    let dx6 = (0.00869 * 0.1 + 0.033 * 0.04 + 0.0294 * 0.2 - 0.004 + 0.00891 * 2.7 / 0.75 * 0.6)
        / 0.00414
        - 0.02;
    let dx9 = -0.004 / 0.75 + (-0.00891 / 0.75 + 0.00891 * 2.7 / (0.75 * 0.75)) * 0.6;
    let expected = [
        0.2,
        dx2,
        (0.55 + 0.5) / 0.1,
        (0.6 - 0.55) / 0.1,
        -0.1,
        dx6,
        (0.25 - 0.2) / 0.25,
        (0.15 - 0.25) / 0.25,
        dx9,
    ];
    for i in 0..STATE_DIM {
        assert_close(&format!("dx{}", i + 1), f[i], expected[i], 1e-12);
    }
}

/// The tail command that balances the static reaction torque: `a2 u2^2 + b2 u2 = k_r u1`, the
/// root on the rising branch of the tail torque curve (above -b2/(2 a2)).
fn balancing_tail_command(p: &Ce150Parameters, u1: f64) -> f64 {
    let c = p.k_r * u1;
    (-p.b2 + (p.b2 * p.b2 + 4.0 * p.a2 * c).sqrt()) / (2.0 * p.a2)
}

/// docs/model.md section 2: `sin x1 = (a1 u1^2 + b1 u1)/tau_g` at rest. With the tail rotor
/// balancing the reaction torque, phi comes to rest too, and the motor and reaction-torque states
/// settle at their static values.
#[test]
fn steady_state_at_constant_main_rotor_command() {
    let p = Ce150Parameters::default();
    // 0.1 lies on the falling branch of the main torque (negative net torque: psi settles below
    // zero); 0.55 is close to the largest u1 with an equilibrium (about 0.589).
    for u1 in [0.1, 0.3, 0.45, 0.55] {
        let u2 = balancing_tail_command(&p, u1);
        let inputs = Ce150Inputs {
            u1,
            u2,
            d_psi: 0.0,
            d_phi: 0.0,
        };
        let mut x = [0.0; STATE_DIM];
        for _ in 0..150 {
            integrate(&p, &mut x, &inputs, 1.0).unwrap();
        }
        let sin_x1 = (p.a1 * u1 * u1 + p.b1 * u1) / p.tau_g;
        assert!(sin_x1.abs() < 1.0);
        assert!(
            (x[0].sin() - sin_x1).abs() < 1e-9,
            "u1 = {u1}: sin x1 = {}, formula {sin_x1}",
            x[0].sin()
        );
        assert!(
            (x[0] - sin_x1.asin()).abs() < 1e-9,
            "u1 = {u1}: x1 = {}",
            x[0]
        );
        assert!(x[1].abs() < 1e-9, "u1 = {u1}: x2 = {}", x[1]);
        assert!((x[2] - u1).abs() < 1e-12 && (x[3] - u1).abs() < 1e-12);
        assert!(
            x[5].abs() < 1e-9,
            "u1 = {u1}: phi still moves, x6 = {}",
            x[5]
        );
        assert!((x[6] - u2).abs() < 1e-12 && (x[7] - u2).abs() < 1e-12);
        let x9_static = p.k_r * (1.0 - p.t_or / p.t_pr) * u1;
        assert!((x[8] - x9_static).abs() < 1e-12, "u1 = {u1}: x9 = {}", x[8]);
    }
}

/// Above u1 of about 0.589 the main rotor beats gravity everywhere: no equilibrium, psi goes over
/// the top (the reachable range of docs/model.md section 2).
#[test]
fn no_equilibrium_above_the_largest_holding_command() {
    let p = Ce150Parameters::default();
    let largest = (-p.b1 + (p.b1 * p.b1 + 4.0 * p.a1 * p.tau_g).sqrt()) / (2.0 * p.a1);
    assert!(
        (largest - 0.589).abs() < 1e-3,
        "largest holding u1 = {largest}"
    );
    let inputs = Ce150Inputs {
        u1: 0.7,
        u2: balancing_tail_command(&p, 0.7),
        ..Ce150Inputs::default()
    };
    let mut x = [0.0; STATE_DIM];
    integrate(&p, &mut x, &inputs, 30.0).unwrap();
    assert!(
        x[0] > std::f64::consts::PI,
        "psi = {} after 30 s at u1 = 0.7",
        x[0]
    );
}

/// Classical RK4 is fourth order: halving `max_step` divides the global error by about 16.
#[test]
fn rk4_global_error_falls_sixteenfold_when_max_step_halves() {
    let inputs = Ce150Inputs {
        u1: 0.5,
        u2: 0.3,
        d_psi: 0.2,
        d_phi: -0.1,
    };
    let x0: State = [0.1, 0.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0];
    let horizon = 2.0;
    let run = |max_step: f64| {
        let p = Ce150Parameters {
            max_step,
            ..Ce150Parameters::default()
        };
        let mut x = x0;
        integrate(&p, &mut x, &inputs, horizon).unwrap();
        x
    };
    let reference = run(1e-4);
    let error = |max_step: f64| {
        let x = run(max_step);
        (0..STATE_DIM)
            .map(|i| (x[i] - reference[i]).abs())
            .fold(0.0, f64::max)
    };
    let errors = [error(0.02), error(0.01), error(0.005)];
    println!("RK4 global errors at max_step 0.02, 0.01, 0.005: {errors:?}");
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (12.0..=20.0).contains(&ratio),
            "errors {errors:?}: ratio {ratio} is not about 16"
        );
    }
    // And the method converges to the reference at all (the error is small, not just regular).
    assert!(errors[2] < 1e-6, "errors {errors:?}");
}

/// Commands outside the actuator range act exactly like the nearest bound, in every term.
#[test]
fn commands_are_clipped_to_the_actuator_range() {
    let p = Ce150Parameters::default();
    // A deterministic spread of states with nonzero psi, dphi/dt and x9, so that the gyroscopic
    // and reaction terms (which use u1 too) matter.
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..50 {
        let mut x = [0.0; STATE_DIM];
        for v in &mut x {
            *v = next();
        }
        let clipped = derivatives(&p, &x, 1.0, -1.0, 0.1, 0.2);
        assert_eq!(derivatives(&p, &x, 5.0, -1.0, 0.1, 0.2), clipped);
        assert_eq!(derivatives(&p, &x, 1.0, -7.0, 0.1, 0.2), clipped);
        assert_eq!(
            derivatives(&p, &x, 1e300, -f64::INFINITY, 0.1, 0.2),
            clipped
        );
        assert_ne!(derivatives(&p, &x, 0.99, -1.0, 0.1, 0.2), clipped);
        assert_eq!(
            derivatives(&p, &x, -3.0, 2.0, 0.0, 0.0),
            derivatives(&p, &x, -1.0, 1.0, 0.0, 0.0)
        );
    }

    // Over a whole simulation, bit for bit.
    let simulate = |u1: f64| {
        let mut x = [0.0; STATE_DIM];
        let inputs = Ce150Inputs {
            u1,
            u2: 0.2,
            ..Ce150Inputs::default()
        };
        integrate(&p, &mut x, &inputs, 3.0).unwrap();
        x
    };
    let at_bound = simulate(1.0);
    assert_eq!(simulate(5.0), at_bound);
    assert_ne!(simulate(0.95), at_bound);

    // A custom range.
    let narrow = Ce150Parameters {
        u_min: -0.5,
        u_max: 0.8,
        ..p
    };
    let x: State = [0.2, 0.1, 0.3, 0.3, 0.0, 0.4, 0.1, 0.1, 0.002];
    assert_eq!(
        derivatives(&narrow, &x, 0.9, -0.7, 0.0, 0.0),
        derivatives(&narrow, &x, 0.8, -0.5, 0.0, 0.0)
    );
    assert_eq!(clip_actuator(0.3, -0.5, 0.8), 0.3);
    // NaN is not clipped into range: it propagates, so the caller sees it.
    assert!(derivatives(&p, &x, f64::NAN, 0.0, 0.0, 0.0)[3].is_nan());
}

#[test]
fn substep_count_is_the_ceiling_with_rounding_slack() {
    assert_eq!(substep_count(0.003, 0.001), Ok(3));
    assert_eq!(substep_count(0.007, 0.001), Ok(7)); // 0.007 / 0.001 = 7.000000000000001
    assert_eq!(substep_count(0.001, 0.001), Ok(1));
    assert_eq!(substep_count(1e-3 + 1e-18, 1e-3), Ok(1)); // FMPy's grid arithmetic
    assert_eq!(substep_count(0.0005, 0.001), Ok(1));
    assert_eq!(substep_count(1e-9, 0.001), Ok(1));
    assert_eq!(substep_count(0.001 * (1.0 + 1e-6), 0.001), Ok(2));
    assert_eq!(substep_count(0.0025, 0.001), Ok(3));
    assert_eq!(substep_count(50.0, 0.001), Ok(50_000));
    assert_eq!(substep_count(0.0, 0.001), Ok(0));
    assert!(matches!(
        substep_count(-0.001, 0.001),
        Err(IntegrationError::InvalidStep { .. })
    ));
    assert!(matches!(
        substep_count(f64::NAN, 0.001),
        Err(IntegrationError::InvalidStep { .. })
    ));
    assert!(matches!(
        substep_count(f64::INFINITY, 0.001),
        Err(IntegrationError::InvalidStep { .. })
    ));
    assert!(matches!(
        substep_count(0.001, 0.0),
        Err(IntegrationError::InvalidMaxStep { .. })
    ));
    assert!(matches!(
        substep_count(0.001, f64::NAN),
        Err(IntegrationError::InvalidMaxStep { .. })
    ));
    assert!(matches!(
        substep_count(1e6, 1e-3),
        Err(IntegrationError::TooManySubsteps { .. })
    ));
    assert!(matches!(
        substep_count(1e300, 1e-300),
        Err(IntegrationError::TooManySubsteps { .. })
    ));
    assert_eq!(substep_count(MAX_SUBSTEPS as f64, 1.0), Ok(MAX_SUBSTEPS));
}

/// `integrate` over 3 ms with `max_step` 1 ms is exactly three RK4 steps of 1 ms (not four of
/// 0.75 ms, which give a different result), and a refused step leaves the state alone.
#[test]
fn integrate_takes_equal_substeps() {
    let p = Ce150Parameters::default();
    let inputs = Ce150Inputs {
        u1: 0.6,
        u2: -0.2,
        d_psi: 0.1,
        d_phi: 0.3,
    };
    let x0: State = [0.2, 0.5, 0.3, 0.6, -0.1, 0.7, 0.1, -0.2, 0.01];

    let mut x = x0;
    assert_eq!(integrate(&p, &mut x, &inputs, 0.003), Ok(3));
    let mut manual = x0;
    for _ in 0..3 {
        manual = rk4_step(&p, &manual, &inputs, 0.003 / 3.0);
    }
    assert_eq!(x, manual);
    let mut four = x0;
    for _ in 0..4 {
        four = rk4_step(&p, &four, &inputs, 0.003 / 4.0);
    }
    assert_ne!(x, four);

    // A step shorter than max_step is one RK4 step of that length.
    let mut short = x0;
    assert_eq!(integrate(&p, &mut short, &inputs, 0.0004), Ok(1));
    assert_eq!(short, rk4_step(&p, &x0, &inputs, 0.0004));

    let mut untouched = x0;
    assert!(integrate(&p, &mut untouched, &inputs, -1.0).is_err());
    assert!(integrate(&p, &mut untouched, &inputs, 1e9).is_err());
    assert_eq!(integrate(&p, &mut untouched, &inputs, 0.0), Ok(0));
    assert_eq!(untouched, x0);
}

/// Sanity of RK4 on the one part with a closed-form solution: the motor lags are linear with
/// held input, `x4(t) = u (1 - e^{-t/T1})`, `x3(t) = u (1 - (1 + t/T1) e^{-t/T1})` from rest.
#[test]
fn motor_lags_follow_their_closed_form() {
    let p = Ce150Parameters::default();
    let u = 0.4;
    let inputs = Ce150Inputs {
        u1: u,
        u2: u,
        ..Ce150Inputs::default()
    };
    let mut x = [0.0; STATE_DIM];
    let t = 0.7;
    integrate(&p, &mut x, &inputs, t).unwrap();
    let e1 = (-t / p.t1).exp();
    let e2 = (-t / p.t2).exp();
    assert!((x[3] - u * (1.0 - e1)).abs() < 1e-12, "x4 = {}", x[3]);
    assert!(
        (x[2] - u * (1.0 - (1.0 + t / p.t1) * e1)).abs() < 1e-12,
        "x3 = {}",
        x[2]
    );
    assert!((x[7] - u * (1.0 - e2)).abs() < 1e-12, "x8 = {}", x[7]);
    assert!(
        (x[6] - u * (1.0 - (1.0 + t / p.t2) * e2)).abs() < 1e-12,
        "x7 = {}",
        x[6]
    );
    // And x9 (first order, input u1): x9 = c t_pr u (1 - e^{-t/t_pr}), c = k_r/t_pr - k_r t_or/t_pr^2.
    let c = p.k_r / p.t_pr - p.k_r * p.t_or / (p.t_pr * p.t_pr);
    let x9 = c * p.t_pr * u * (1.0 - (-t / p.t_pr).exp());
    assert!((x[8] - x9).abs() < 1e-12, "x9 = {}, closed form {x9}", x[8]);
}
