//! The series-parallel identifier on linear plants: its Lyapunov function (2.7) with P = I does
//! not increase, and with a persistently exciting input it converges to the true entries.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmu_controller::controller::{HS_ADAPTED_ENTRIES, VS_ADAPTED_ENTRIES};
use fmu_controller::identifier::{Adaptation, Identifier, IdentifierEstimate, IdentifierRates};
use fmu_controller::nominal::NominalPlant;
use nalgebra::{SMatrix, SVector};

/// A linear plant `dX/dt = A X + B u(t)` with its identifier, integrated together by classical
/// RK4 (the continuous-time system the Lyapunov argument is about).
struct LinearPlantWithIdentifier<const N: usize> {
    plant_matrix: SMatrix<f64, N, N>,
    identifier: Identifier<N>,
    x: SVector<f64, N>,
    estimate: IdentifierEstimate<N>,
    time: f64,
}

/// `u(t)`: a sum of sinusoids at incommensurate frequencies (persistently exciting).
fn exciting_input(t: f64) -> f64 {
    0.5 * (0.31 * t).sin()
        + 0.4 * (1.13 * t + 0.4).sin()
        + 0.3 * (2.9 * t + 1.1).sin()
        + 0.2 * (6.7 * t + 2.0).sin()
}

type JointRate<const N: usize> = (SVector<f64, N>, IdentifierRates<N>);

impl<const N: usize> LinearPlantWithIdentifier<N> {
    fn rates(&self, t: f64, x: &SVector<f64, N>, estimate: &IdentifierEstimate<N>) -> JointRate<N> {
        let u = exciting_input(t);
        let plant_rate = self.plant_matrix * x + self.identifier.input_vector * u;
        (plant_rate, self.identifier.rates(estimate, x, u))
    }

    fn shifted(&self, rate: &JointRate<N>, scale: f64) -> (SVector<f64, N>, IdentifierEstimate<N>) {
        (
            self.x + rate.0 * scale,
            IdentifierEstimate::new(
                self.estimate.state + rate.1.state * scale,
                self.estimate.system_matrix + rate.1.system_matrix * scale,
            ),
        )
    }

    fn rk4_step(&mut self, h: f64) {
        let t = self.time;
        let k1 = self.rates(t, &self.x, &self.estimate);
        let (x2, e2) = self.shifted(&k1, h / 2.0);
        let k2 = self.rates(t + h / 2.0, &x2, &e2);
        let (x3, e3) = self.shifted(&k2, h / 2.0);
        let k3 = self.rates(t + h / 2.0, &x3, &e3);
        let (x4, e4) = self.shifted(&k3, h);
        let k4 = self.rates(t + h, &x4, &e4);
        let combine = |a: SVector<f64, N>, b, c, d| (a + b * 2.0 + c * 2.0 + d) * (h / 6.0);
        self.x += combine(k1.0, k2.0, k3.0, k4.0);
        self.estimate.state += combine(k1.1.state, k2.1.state, k3.1.state, k4.1.state);
        self.estimate.system_matrix += (k1.1.system_matrix
            + k2.1.system_matrix * 2.0
            + k3.1.system_matrix * 2.0
            + k4.1.system_matrix)
            * (h / 6.0);
        self.time += h;
    }

    /// `V = e^T e + tr(Atilde^T Atilde) / gamma` (2.7) with P = I.
    fn lyapunov(&self) -> f64 {
        let e = self.estimate.estimation_error(&self.x);
        let atilde = self.estimate.system_matrix - self.plant_matrix;
        e.norm_squared() + atilde.norm_squared() / self.identifier.gamma
    }

    /// `-e^T Q e = -2 lambda |e|^2`, the derivative of V the update law is built to give.
    fn lyapunov_rate_bound(&self) -> f64 {
        -2.0 * self.identifier.lambda * self.estimate.estimation_error(&self.x).norm_squared()
    }
}

/// The elevation plant's structure with its uncertain entries moved away from the nominal ones.
fn perturbed_elevation_plant(nominal: &NominalPlant) -> SMatrix<f64, 4, 4> {
    let mut a = nominal.elevation_jacobian();
    a[(1, 0)] *= 1.3;
    a[(1, 1)] *= 0.6;
    a[(1, 2)] *= 1.25;
    a
}

fn elevation_setup(
    gamma: f64,
    lambda: f64,
    adaptation: Adaptation,
    plant_matrix: SMatrix<f64, 4, 4>,
) -> LinearPlantWithIdentifier<4> {
    let nominal = NominalPlant::default();
    let x0 = SVector::<f64, 4>::new(0.05, -0.1, 0.2, 0.1);
    LinearPlantWithIdentifier {
        plant_matrix,
        identifier: Identifier {
            gamma,
            lambda,
            mask: adaptation.mask(&HS_ADAPTED_ENTRIES),
            input_vector: nominal.elevation_input_vector(),
        },
        x: x0,
        // Xhat(0) off the plant so that e starts non-zero.
        estimate: IdentifierEstimate::new(SVector::zeros(), nominal.elevation_jacobian()),
        time: 0.0,
    }
}

/// Runs `duration` seconds and checks, step by step, that V does not increase and that its
/// change matches `integral of -2 lambda |e|^2` (trapezoid) to within the integration error.
/// Returns `(V(0), V(end))`.
fn check_lyapunov_decrease<const N: usize>(
    system: &mut LinearPlantWithIdentifier<N>,
    h: f64,
    duration: f64,
) -> (f64, f64) {
    let v0 = system.lyapunov();
    let mut v = v0;
    let mut rate = system.lyapunov_rate_bound();
    let steps = (duration / h).round() as usize;
    let mut worst_mismatch: f64 = 0.0;
    let mut steepest_rate: f64 = 0.0;
    for k in 0..steps {
        system.rk4_step(h);
        let v_next = system.lyapunov();
        let rate_next = system.lyapunov_rate_bound();
        assert!(
            v_next <= v + 1e-12 * v0,
            "V increased at t = {:.3}: {v} -> {v_next} (step {k})",
            system.time
        );
        let expected_change = 0.5 * h * (rate + rate_next);
        worst_mismatch = worst_mismatch.max((v_next - v - expected_change).abs());
        steepest_rate = steepest_rate.max(rate.abs());
        v = v_next;
        rate = rate_next;
    }
    // The trapezoid rule's own error is O(h^3); a wrong update law would leave O(h) terms.
    eprintln!(
        "V(0) = {v0:.3e}, steepest dV/dt = {steepest_rate:.3e}, worst per-step mismatch \
         {worst_mismatch:.3e} (h = {h})"
    );
    assert!(
        worst_mismatch <= 1e-4 * h * steepest_rate,
        "dV/dt departs from -2 lambda |e|^2 by {worst_mismatch} over a step"
    );
    (v0, v)
}

#[test]
fn lyapunov_function_does_not_increase_with_the_masked_update() {
    let nominal = NominalPlant::default();
    let mut system = elevation_setup(
        20.0,
        5.0,
        Adaptation::Masked,
        perturbed_elevation_plant(&nominal),
    );
    let (v0, v_end) = check_lyapunov_decrease(&mut system, 1e-3, 40.0);
    eprintln!("HS masked: V(0) = {v0:.6}, V(40 s) = {v_end:.6}");
    assert!(v_end < 0.5 * v0, "V barely moved: {v0} -> {v_end}");
}

#[test]
fn lyapunov_function_does_not_increase_with_the_full_matrix_update() {
    // Azimuth structure, every entry perturbed: only adapt_full_matrix makes (2.11) exact here.
    let nominal = NominalPlant::default();
    let plant_matrix = nominal.azimuth_jacobian()
        + SMatrix::<f64, 5, 5>::from_fn(|i, j| 0.3 * ((i * 5 + j) as f64).sin());
    let mut azimuth_input = nominal.azimuth_input_vector();
    azimuth_input[4] = 0.5; // let u excite x9 too, as the main rotor does on the CE150
    let mut system = LinearPlantWithIdentifier {
        plant_matrix,
        identifier: Identifier {
            gamma: 5.0,
            lambda: 3.0,
            mask: Adaptation::FullMatrix.mask(&VS_ADAPTED_ENTRIES),
            input_vector: azimuth_input,
        },
        x: SVector::<f64, 5>::from([0.1, 0.0, -0.2, 0.1, 0.05]),
        estimate: IdentifierEstimate::new(SVector::zeros(), nominal.azimuth_jacobian()),
        time: 0.0,
    };
    let (v0, v_end) = check_lyapunov_decrease(&mut system, 1e-3, 20.0);
    eprintln!("VS full matrix: V(0) = {v0:.6}, V(20 s) = {v_end:.6}");
    assert!(v_end < v0);
}

#[test]
fn identifier_converges_to_the_true_masked_entries_under_persistent_excitation() {
    let nominal = NominalPlant::default();
    let truth = perturbed_elevation_plant(&nominal);
    let mut system = elevation_setup(GAMMA, LAMBDA, Adaptation::Masked, truth);
    let h = 5e-3;
    let steps = (DURATION / h).round() as usize;
    for _ in 0..steps {
        system.rk4_step(h);
    }
    let estimate = system.estimate.system_matrix;
    for &(i, j) in &HS_ADAPTED_ENTRIES {
        let relative_error = ((estimate[(i, j)] - truth[(i, j)]) / truth[(i, j)]).abs();
        eprintln!(
            "a_h{}{}: true {:.5}, identified {:.5}, nominal {:.5}, relative error {:.2e}",
            i + 1,
            j + 1,
            truth[(i, j)],
            estimate[(i, j)],
            nominal.elevation_jacobian()[(i, j)],
            relative_error
        );
        assert!(
            relative_error < 0.01,
            "a_h{}{} off by {relative_error}",
            i + 1,
            j + 1
        );
    }
    // Unmasked entries never move.
    for i in 0..4 {
        for j in 0..4 {
            if !HS_ADAPTED_ENTRIES.contains(&(i, j)) {
                assert_eq!(estimate[(i, j)], nominal.elevation_jacobian()[(i, j)]);
            }
        }
    }
}

const GAMMA: f64 = 20.0;
const LAMBDA: f64 = 5.0;
/// Within 1 % from about 50 s on with these gains; 120 s leaves a margin of two decades.
const DURATION: f64 = 120.0;

/// The identifier as the FMU runs it: sampled every `h` with `x_k`, `u_k` held, one forward-Euler
/// step per communication step, while the plant integrates (RK4) with `u_k` held. Sampling and
/// Euler leave a bias of order h (about 0.5 % on a_h22 at h = 1 ms), still inside 1 %.
#[test]
fn sampled_identifier_converges_to_the_true_masked_entries() {
    let nominal = NominalPlant::default();
    let truth = perturbed_elevation_plant(&nominal);
    let system = elevation_setup(GAMMA, LAMBDA, Adaptation::Masked, truth);
    let (identifier, mut x, mut estimate) = (system.identifier, system.x, system.estimate);
    let h = 1e-3;
    let b = identifier.input_vector;
    let plant = |x: &SVector<f64, 4>, u: f64| truth * x + b * u;
    for k in 0..(DURATION / h).round() as usize {
        let u = exciting_input(k as f64 * h);
        identifier.euler_step(&mut estimate, &x, u, h);
        let k1 = plant(&x, u);
        let k2 = plant(&(x + k1 * (h / 2.0)), u);
        let k3 = plant(&(x + k2 * (h / 2.0)), u);
        let k4 = plant(&(x + k3 * h), u);
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    for &(i, j) in &HS_ADAPTED_ENTRIES {
        let relative_error =
            ((estimate.system_matrix[(i, j)] - truth[(i, j)]) / truth[(i, j)]).abs();
        eprintln!(
            "sampled a_h{}{}: relative error {relative_error:.2e}",
            i + 1,
            j + 1
        );
        assert!(
            relative_error < 0.01,
            "a_h{}{} off by {relative_error}",
            i + 1,
            j + 1
        );
    }
}

#[test]
fn rates_match_the_update_law_written_out() {
    // N = 2, by hand: A_m = -2 I, e = X - Xhat = [1, -1].
    let identifier = Identifier::<2> {
        gamma: 3.0,
        lambda: 2.0,
        mask: SMatrix::<f64, 2, 2>::new(1.0, 0.0, 1.0, 1.0),
        input_vector: SVector::<f64, 2>::new(0.0, 4.0),
    };
    let estimate = IdentifierEstimate::new(
        SVector::<f64, 2>::new(1.0, 3.0),
        SMatrix::<f64, 2, 2>::new(0.0, 1.0, -5.0, -1.0),
    );
    let x = SVector::<f64, 2>::new(2.0, 2.0);
    let rates = identifier.rates(&estimate, &x, 0.5);
    // dXhat = -2 Xhat + (Ahat + 2 I) X + B u
    //       = [-2, -6] + [[2, 1], [-5, 1]] [2, 2] + [0, 2] = [-2 + 6, -6 - 8 + 2] = [4, -12]
    assert_eq!(rates.state, SVector::<f64, 2>::new(4.0, -12.0));
    // dAhat = 3 * e X^T .* M = 3 [[2, 2], [-2, -2]] .* [[1, 0], [1, 1]]
    assert_eq!(
        rates.system_matrix,
        SMatrix::<f64, 2, 2>::new(6.0, 0.0, -6.0, -6.0)
    );
    // Euler step: h times the rates.
    let mut stepped = estimate;
    identifier.euler_step(&mut stepped, &x, 0.5, 0.25);
    assert_eq!(stepped.state, SVector::<f64, 2>::new(2.0, 0.0));
    assert_eq!(
        stepped.system_matrix,
        SMatrix::<f64, 2, 2>::new(1.5, 1.0, -6.5, -2.5)
    );
}

#[test]
fn adaptation_modes_select_the_mask() {
    let masked: SMatrix<f64, 5, 5> = Adaptation::Masked.mask(&VS_ADAPTED_ENTRIES);
    assert_eq!(masked.sum(), 4.0);
    for (i, j) in [(1, 1), (1, 2), (1, 4), (4, 4)] {
        assert_eq!(masked[(i, j)], 1.0);
    }
    assert_eq!(
        Adaptation::FullMatrix.mask::<5>(&VS_ADAPTED_ENTRIES).sum(),
        25.0
    );
    assert_eq!(Adaptation::Frozen.mask::<5>(&VS_ADAPTED_ENTRIES).sum(), 0.0);
    assert_eq!(Adaptation::from_options(false, true), Adaptation::Frozen);
    assert_eq!(Adaptation::from_options(true, false), Adaptation::Masked);
    assert_eq!(Adaptation::from_options(true, true), Adaptation::FullMatrix);
}

#[test]
fn frozen_identifier_keeps_its_matrix_but_tracks_the_state() {
    let nominal = NominalPlant::default();
    let mut system = elevation_setup(
        20.0,
        5.0,
        Adaptation::Frozen,
        perturbed_elevation_plant(&nominal),
    );
    for _ in 0..2000 {
        system.rk4_step(1e-3);
    }
    assert_eq!(system.estimate.system_matrix, nominal.elevation_jacobian());
    assert!(system.estimate.state.norm() > 0.0);
}
