//! The law (3.10) against its defining property, `dsigma/dt = u_fs` on the identifier's linear
//! model, and the open-loop sanity checks of issue 3.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmu_controller::controller::ControllerConfig;
use fmu_controller::sliding::{LawEvaluation, Reference};
use fmu_controller::subsystem::{Subsystem, SubsystemState};
use fmu_controller::switching::SwitchingLaw;
use nalgebra::{SMatrix, SVector};

/// `r(t) = r0 + r1 t + r2 t^2 / 2` as a [`Reference`] at time `t`.
fn quadratic_reference(coefficients: [f64; 3], t: f64) -> Reference {
    let [r0, r1, r2] = coefficients;
    Reference {
        value: r0 + r1 * t + 0.5 * r2 * t * t,
        rate: r1 + r2 * t,
        acceleration: r2,
    }
}

/// Wide output limits, so that the law is never clipped.
fn unlimited<const N: usize>(mut subsystem: Subsystem<N>, law: SwitchingLaw) -> Subsystem<N> {
    subsystem.law.u_min = -1e9;
    subsystem.law.u_max = 1e9;
    subsystem.law.switching.law = law;
    subsystem
}

/// `sigma(t)` along the linear model `dX/dt = Ahat X + B u`, `dz/dt = X - Xd(t)` with `u` held,
/// integrated by RK4 from `t = 0` to `t = h` (negative `h` integrates backwards).
fn sigma_after<const N: usize>(
    subsystem: &Subsystem<N>,
    state: &SubsystemState<N>,
    x: SVector<f64, N>,
    reference: [f64; 3],
    u: f64,
    h: f64,
) -> f64 {
    let ahat = state.estimate.system_matrix;
    let b = subsystem.identifier.input_vector;
    let rates = |t: f64, x: &SVector<f64, N>| {
        let desired = subsystem.desired(&quadratic_reference(reference, t));
        (ahat * x + b * u, x - desired.state)
    };
    let (k1x, k1z) = rates(0.0, &x);
    let (k2x, k2z) = rates(h / 2.0, &(x + k1x * (h / 2.0)));
    let (k3x, k3z) = rates(h / 2.0, &(x + k2x * (h / 2.0)));
    let (k4x, k4z) = rates(h, &(x + k3x * h));
    let x_h = x + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * (h / 6.0);
    let z_h = state.error_integral + (k1z + k2z * 2.0 + k3z * 2.0 + k4z) * (h / 6.0);
    let desired = subsystem.desired(&quadratic_reference(reference, h));
    subsystem.law.surface.sigma(&(x_h - desired.state), &z_h)
}

/// Checks `dsigma/dt = u_fs` by central differences; returns `(u_fs, dsigma/dt)`.
fn check_sliding_dynamics<const N: usize>(
    subsystem: &Subsystem<N>,
    state: &SubsystemState<N>,
    x: SVector<f64, N>,
    reference: [f64; 3],
) -> (f64, f64) {
    let evaluation = subsystem.control(state, &x, &quadratic_reference(reference, 0.0));
    assert_eq!(
        evaluation.limited, evaluation.unlimited,
        "the law must not be clipped here"
    );
    let h = 1e-5;
    let forward = sigma_after(subsystem, state, x, reference, evaluation.unlimited, h);
    let backward = sigma_after(subsystem, state, x, reference, evaluation.unlimited, -h);
    let sigma_rate = (forward - backward) / (2.0 * h);
    assert!(
        (sigma_rate - evaluation.switching).abs() <= 1e-6 * (1.0 + evaluation.switching.abs()),
        "dsigma/dt = {sigma_rate}, u_fs = {} (sigma = {})",
        evaluation.switching,
        evaluation.sigma
    );
    // The equivalent control alone would hold sigma still: the check can tell the two apart.
    let forward_eq = sigma_after(subsystem, state, x, reference, evaluation.equivalent, h);
    let backward_eq = sigma_after(subsystem, state, x, reference, evaluation.equivalent, -h);
    assert!(((forward_eq - backward_eq) / (2.0 * h)).abs() <= 1e-6);
    (evaluation.switching, sigma_rate)
}

/// A system matrix away from the nominal one (as after some adaptation) and a non-zero `z`.
fn adapted_state<const N: usize>(
    nominal_a: SMatrix<f64, N, N>,
    z: SVector<f64, N>,
) -> SubsystemState<N> {
    let mut state = SubsystemState::initial(SVector::zeros(), nominal_a);
    state.estimate.system_matrix += SMatrix::from_fn(|i, j| 0.2 * ((3 * i + j) as f64).cos());
    state.error_integral = z;
    state
}

#[test]
fn law_makes_dsigma_dt_equal_u_fs_on_the_linear_model() {
    let mut saw_linear_region = false;
    let mut saw_saturation = false;
    for velocity_reference in [false, true] {
        let mut config = ControllerConfig {
            velocity_reference,
            ..ControllerConfig::default()
        };
        // The identifier matrix is the one in `state`; the nominal one only sets B here.
        config.nominal.t1 = 0.12;
        for law in SwitchingLaw::ALL {
            let hs = unlimited(config.hs_subsystem(), law);
            let vs = unlimited(config.vs_subsystem(), law);
            let hs_state = adapted_state(
                config.nominal.elevation_jacobian(),
                SVector::<f64, 4>::new(0.02, -0.01, 0.3, 0.1),
            );
            let vs_state = adapted_state(
                config.nominal.azimuth_jacobian(),
                SVector::<f64, 5>::from([-0.03, 0.02, 0.1, 0.0, -0.2]),
            );
            let cases_h = [
                SVector::<f64, 4>::new(0.45, 0.05, 0.1, 0.12),
                SVector::<f64, 4>::new(0.49, 0.01, 0.02, 0.0),
                SVector::<f64, 4>::new(-0.2, 0.7, -0.4, 0.5),
            ];
            for x in cases_h {
                let (u_fs, _) = check_sliding_dynamics(&hs, &hs_state, x, [0.5, 0.03, -0.2]);
                saw_linear_region |= u_fs.abs() > 0.01 && u_fs.abs() < 0.99;
                saw_saturation |= u_fs.abs() == 1.0;
            }
            let cases_v = [
                SVector::<f64, 5>::from([0.3, 0.1, 0.2, -0.1, 0.01]),
                SVector::<f64, 5>::from([0.5, 0.0, 0.01, 0.02, 0.0]),
                SVector::<f64, 5>::from([-0.5, -0.3, 0.5, 0.6, 0.05]),
            ];
            for x in cases_v {
                check_sliding_dynamics(&vs, &vs_state, x, [0.5, -0.1, 0.4]);
            }
        }
    }
    assert!(
        saw_linear_region && saw_saturation,
        "the cases must cover both regimes"
    );
}

fn evaluate_at_rest(
    config: &ControllerConfig,
    x_h: SVector<f64, 4>,
    reference: Reference,
) -> LawEvaluation {
    let hs = config.hs_subsystem();
    let state = SubsystemState::initial(x_h, config.nominal.elevation_jacobian());
    hs.control(&state, &x_h, &reference)
}

#[test]
fn with_zero_error_and_zero_integral_u_is_the_equivalent_control() {
    for law in SwitchingLaw::ALL {
        let mut config = ControllerConfig::default();
        config.hs.law.switching.law = law;
        config.hs.law.u_min = -100.0;
        config.hs.law.u_max = 100.0;
        let reference = Reference {
            value: 0.5,
            rate: 0.2,
            acceleration: 0.0,
        };
        // X = Xd = [r, 0, 0, 0]: E = 0, z = 0, so sigma = 0 and u_fs = 0.
        let evaluation = evaluate_at_rest(
            &config,
            SVector::<f64, 4>::new(0.5, 0.0, 0.0, 0.0),
            reference,
        );
        assert_eq!(evaluation.sigma, 0.0);
        assert_eq!(evaluation.switching, 0.0);
        assert_eq!(evaluation.limited, evaluation.equivalent);
        // u_eq = -(alpha1 . B)^-1 (alpha1 A Xd - alpha1 . dXd), written out for Xd = [r,0,0,0]:
        // alpha1 A Xd = r (alpha1_2 a21), alpha1 . dXd = alpha1_1 r', alpha1 . B = alpha1_4 / T1.
        let (a1, t1, a21) = (
            config.hs.law.surface.alpha1,
            config.nominal.t1,
            config.nominal.elevation_jacobian()[(1, 0)],
        );
        let by_hand = -(a1[1] * a21 * 0.5 - a1[0] * 0.2) / (a1[3] / t1);
        assert!(
            (evaluation.equivalent - by_hand).abs() < 1e-12,
            "{} vs {by_hand}",
            evaluation.equivalent
        );
    }
}

#[test]
fn positive_sigma_gives_negative_u_fs_and_pulls_u_below_u_eq() {
    for law in SwitchingLaw::ALL {
        let mut config = ControllerConfig::default();
        config.hs.law.switching.law = law;
        let reference = Reference::default();
        for (x1, sign) in [(0.01, -1.0), (0.3, -1.0), (-0.01, 1.0), (-0.3, 1.0)] {
            // sigma = alpha1_1 x1 > 0 for x1 > 0 (everything else zero).
            let evaluation = evaluate_at_rest(
                &config,
                SVector::<f64, 4>::new(x1, 0.0, 0.0, 0.0),
                reference,
            );
            assert_eq!(evaluation.sigma.signum(), x1.signum());
            assert_eq!(
                evaluation.switching.signum(),
                sign,
                "{law:?}, sigma {}",
                evaluation.sigma
            );
            // alpha1 . B > 0: a negative u_fs lowers u below the equivalent control.
            assert_eq!(
                (evaluation.unlimited - evaluation.equivalent).signum(),
                sign
            );
        }
    }
}

#[test]
fn output_is_limited_and_the_limits_are_reported_apart() {
    let mut config = ControllerConfig::default();
    config.hs.law.u_min = -0.04;
    config.hs.law.u_max = 0.05;
    let at_rest = |x: [f64; 4]| evaluate_at_rest(&config, SVector::from(x), Reference::default());
    // Falling fast below the reference: the law pushes up (u about +0.11) and is clipped.
    let high = at_rest([-0.5, -2.0, 0.0, 0.0]);
    assert!(high.unlimited > 0.1, "{high:?}");
    assert_eq!(high.limited, 0.05);
    let low = at_rest([0.5, 2.0, 0.0, 0.0]);
    assert!(low.unlimited < -0.1, "{low:?}");
    assert_eq!(low.limited, -0.04);
    let inside = at_rest([0.001, 0.0, 0.0, 0.0]);
    assert!(inside.unlimited.abs() < 0.04);
    assert_eq!(inside.limited, inside.unlimited);
}

#[test]
fn velocity_reference_changes_the_desired_trajectory() {
    let reference = Reference {
        value: 0.4,
        rate: 0.1,
        acceleration: -0.05,
    };
    let paper = ControllerConfig::default()
        .hs_subsystem()
        .desired(&reference);
    assert_eq!(paper.state.as_slice(), &[0.4, 0.0, 0.0, 0.0]);
    assert_eq!(paper.rate.as_slice(), &[0.1, 0.0, 0.0, 0.0]);
    let config = ControllerConfig {
        velocity_reference: true,
        ..ControllerConfig::default()
    };
    let with_velocity = config.vs_subsystem().desired(&reference);
    assert_eq!(with_velocity.state.as_slice(), &[0.4, 0.1, 0.0, 0.0, 0.0]);
    assert_eq!(with_velocity.rate.as_slice(), &[0.1, -0.05, 0.0, 0.0, 0.0]);
}
