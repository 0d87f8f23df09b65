//! The Jacobian of a whole Model Exchange system ([`ContinuousSystem`]): the chain rule through
//! the connections in feedthrough order, against an analytic answer (a loop of the test FMUs
//! Integrator and Gain) and against central differences of the system's own right-hand side
//! (CE150, the packaged FMU, at an off-trim point with open inputs).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod me_support;
mod packaged;

use cosim_master::me::jacobian::find_output;
use cosim_master::{ModelExchangeSettings, OpenInput, OpenSystem};
use fmi_import::JacobianMethod;

/// y' = u, u = -k y with k = 2: A = -2, and the output gain.u has C = -2.
#[test]
fn a_loop_of_two_fmus_has_the_chain_rule_jacobian() {
    let root = tempfile::tempdir().unwrap();
    for identifier in ["Gain", "Integrator"] {
        me_support::pack(root.path(), identifier);
    }
    let ssd = root.path().join("loop.ssd");
    std::fs::write(&ssd, me_support::LOOP_SSD).unwrap();
    let locator = cosim_master::session::locator(&[], vec![]).unwrap();
    let open = OpenSystem::open(&ssd, &locator).unwrap();
    let output = find_output(&open.system, "gain.u").unwrap();
    for fallback in [
        JacobianMethod::ForwardDifference,
        JacobianMethod::CentralDifference,
    ] {
        let mut system = open
            .continuous_system(
                ModelExchangeSettings::new(0.0, 2.0, 0.1),
                &[],
                &[output],
                fallback,
            )
            .unwrap();
        assert_eq!(system.state_names(), ["integrator.y"]);
        assert_eq!(system.initial_states(), [1.0]);
        let mut jacobian = [0.0; 2];
        system.jacobian(&[0.3], &mut jacobian).unwrap();
        let tolerance = if fallback == JacobianMethod::ForwardDifference {
            1e-7
        } else {
            1e-10
        };
        for value in jacobian {
            assert!(
                (value + 2.0).abs() < tolerance,
                "{fallback:?}: {jacobian:?}"
            );
        }
        let (mut dx, mut y) = ([0.0], [0.0]);
        system.derivatives(&[0.3], &mut dx).unwrap();
        system.outputs(&[0.3], &mut y).unwrap();
        assert_eq!((dx[0], y[0]), (-0.6, -0.6));
        system.terminate().unwrap();
    }
}

/// Central differences of `f` (the system's derivatives, then the chosen outputs) with respect to
/// the states and the open inputs, with steps `eps^(1/3) max(|v|, 1)`.
fn central_differences(
    system: &mut cosim_master::ContinuousSystem,
    x: &[f64],
    u: &[f64],
) -> Vec<f64> {
    let (n, m, p) = (x.len(), u.len(), system.output_names().len());
    let columns = n + m;
    let mut result = vec![0.0; (n + p) * columns];
    let evaluate = |system: &mut cosim_master::ContinuousSystem, x: &[f64], u: &[f64]| {
        system.set_inputs(u).unwrap();
        let mut f = vec![0.0; n + p];
        system.derivatives(x, &mut f[..n]).unwrap();
        system.outputs(x, &mut f[n..]).unwrap();
        f
    };
    for j in 0..columns {
        let (mut x_plus, mut u_plus) = (x.to_vec(), u.to_vec());
        let (mut x_minus, mut u_minus) = (x.to_vec(), u.to_vec());
        let value = if j < n { x[j] } else { u[j - n] };
        let h = f64::EPSILON.cbrt() * value.abs().max(1.0);
        if j < n {
            x_plus[j] += h;
            x_minus[j] -= h;
        } else {
            u_plus[j - n] += h;
            u_minus[j - n] -= h;
        }
        let plus = evaluate(system, &x_plus, &u_plus);
        let minus = evaluate(system, &x_minus, &u_minus);
        for i in 0..n + p {
            result[i * columns + j] = (plus[i] - minus[i]) / (2.0 * h);
        }
    }
    system.set_inputs(u).unwrap();
    result
}

/// The CE150 alone (9 states; open inputs u1, u2, d_psi, d_phi; outputs x[1], x[5], psi, phi):
/// its Jacobian through the system path comes from the FMU's exact directional derivatives
/// (it declares `providesDirectionalDerivative`) and equals central differences of its
/// right-hand side at an off-trim point, entry by entry; the outputs x[1] and psi have the unit
/// row of the state x[1].
#[test]
fn ce150_jacobian_matches_central_differences_at_an_off_trim_point() {
    let Some((_, fmus)) = packaged::packaged_system() else {
        return;
    };
    let plant = fmus
        .into_iter()
        .find(|f| f.model_identifier() == "CE150")
        .unwrap();
    let open = OpenSystem::single_fmu(plant).unwrap();
    let open_inputs: Vec<OpenInput> = ["u1", "u2", "d_psi", "d_phi"]
        .iter()
        .map(|name| OpenInput::find(&open.system, name).unwrap())
        .collect();
    // psi and phi copy x[1] and x[5]: their ModelStructure declares those states.
    let outputs: Vec<(usize, usize)> = ["x[1]", "x[5]", "psi", "phi"]
        .iter()
        .map(|name| find_output(&open.system, name).unwrap())
        .collect();
    let mut system = open
        .continuous_system(
            ModelExchangeSettings::new(0.0, 1.0, 0.1),
            &open_inputs,
            &outputs,
            JacobianMethod::CentralDifference,
        )
        .unwrap();
    let n = system.initial_states().len();
    assert_eq!(n, 9);
    let x = [0.31, -0.2, 0.35, 0.42, 0.12, 0.05, -0.15, -0.1, 0.002];
    let u = [0.45, -0.17, 0.1, -0.05];
    system.set_inputs(&u).unwrap();
    let columns = n + u.len();
    let rows = n + outputs.len();
    let mut jacobian = vec![0.0; rows * columns];
    system.jacobian(&x, &mut jacobian).unwrap();
    let reference = central_differences(&mut system, &x, &u);
    let mut worst = 0.0_f64;
    for i in 0..rows {
        let scale = (0..columns)
            .map(|j| reference[i * columns + j].abs())
            .fold(1.0, f64::max);
        for j in 0..columns {
            let (got, want) = (jacobian[i * columns + j], reference[i * columns + j]);
            let error = (got - want).abs() / scale;
            worst = worst.max(error);
            assert!(
                error < 1e-6,
                "d row {i} / d column {j}: {got} against central differences {want} (row scale \
                 {scale})"
            );
        }
    }
    println!(
        "CE150 system Jacobian ({:?}): worst relative gap to central differences {worst:.2e}",
        system.methods()
    );
    assert_eq!(
        system.methods(),
        [JacobianMethod::DirectionalDerivatives],
        "the packaged CE150 provides directional derivatives"
    );
    // d(dx1)/d(x2) = 1; the outputs x[1] and psi are the state x[1], phi is x[5].
    assert_eq!(jacobian[1], 1.0);
    for (row, state) in [(n, 0), (n + 2, 0), (n + 3, 4)] {
        assert_eq!(jacobian[row * columns + state], 1.0, "row {row}");
        assert!((0..columns).all(|j| j == state || jacobian[row * columns + j] == 0.0));
    }
    system.terminate().unwrap();
}
