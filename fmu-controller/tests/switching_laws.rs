//! The switching laws against their defining properties (issue 3, "How we will know it works").
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmu_controller::switching::{
    MamdaniRuleBase, MembershipFunction, SwitchingLaw, SwitchingParameters, TakagiSugenoRuleBase,
    saturated_linear_law, sigma_partition, sign_law,
};

/// `(W, Phi)` pairs the properties are checked for: the paper's, the robust preset's and some
/// far from them.
const DESIGNS: [(f64, f64); 6] = [
    (1.0, 0.09),
    (2.0, 0.09),
    (0.3, 1.0),
    (5.0, 0.01),
    (1.0, 7.5),
    (0.001, 0.2),
];

/// A dense grid over `[-3 Phi, 3 Phi]` that also holds the breakpoints 0 and +-Phi exactly.
fn sigma_grid(phi: f64) -> Vec<f64> {
    let n = 6000;
    let mut grid: Vec<f64> = (0..=n)
        .map(|i| -3.0 * phi + 6.0 * phi * i as f64 / n as f64)
        .collect();
    grid.extend([
        0.0,
        -phi,
        phi,
        -0.0,
        1e-300,
        -1e-300,
        100.0 * phi,
        -100.0 * phi,
    ]);
    grid.sort_by(f64::total_cmp);
    grid
}

fn mamdani(w: f64, phi: f64, sigma: f64) -> f64 {
    MamdaniRuleBase::fisc(w, phi).infer(sigma)
}

#[test]
fn input_sets_have_the_shapes_of_fig_1_and_partition_unity() {
    let phi = 0.09;
    let [n, ze, p] = sigma_partition(phi);
    let expectations = [
        (-1.0, [1.0, 0.0, 0.0]),
        (-phi, [1.0, 0.0, 0.0]),
        (-phi / 2.0, [0.5, 0.5, 0.0]),
        (0.0, [0.0, 1.0, 0.0]),
        (phi / 4.0, [0.0, 0.75, 0.25]),
        (phi, [0.0, 0.0, 1.0]),
        (3.0, [0.0, 0.0, 1.0]),
    ];
    for (sigma, [mu_n, mu_ze, mu_p]) in expectations {
        assert!((n.degree(sigma) - mu_n).abs() < 1e-15, "N({sigma})");
        assert!((ze.degree(sigma) - mu_ze).abs() < 1e-15, "ZE({sigma})");
        assert!((p.degree(sigma) - mu_p).abs() < 1e-15, "P({sigma})");
    }
    for sigma in sigma_grid(phi) {
        let total = n.degree(sigma) + ze.degree(sigma) + p.degree(sigma);
        assert!(
            (total - 1.0).abs() < 1e-15,
            "sum of memberships at {sigma} is {total}"
        );
    }
    assert!(matches!(n, MembershipFunction::LeftShoulder { .. }));
    assert!(matches!(ze, MembershipFunction::Triangle(_)));
    assert!(matches!(p, MembershipFunction::RightShoulder { .. }));
}

#[test]
fn takagi_sugeno_rule_base_equals_minus_w_sat_sigma_over_phi() {
    let mut checked = 0;
    for (w, phi) in DESIGNS {
        let rule_base = TakagiSugenoRuleBase::fisc(w, phi);
        for sigma in sigma_grid(phi) {
            let inferred = rule_base.infer(sigma);
            let closed_form = saturated_linear_law(w, phi, sigma);
            assert!(
                (inferred - closed_form).abs() <= 1e-12,
                "W={w} Phi={phi} sigma={sigma}: rule base {inferred}, -W sat = {closed_form}"
            );
            checked += 1;
        }
    }
    assert!(checked > 30_000);
}

#[test]
fn takagi_sugeno_rules_follow_table_1() {
    let rule_base = TakagiSugenoRuleBase::fisc(2.0, 0.5);
    let consequents: Vec<f64> = rule_base.rules.iter().map(|r| r.consequent).collect();
    assert_eq!(consequents, [2.0, 0.0, -2.0], "N -> P, ZE -> ZE, P -> N");
    // Each rule's antecedent is fully active where the rule alone fires.
    assert_eq!(rule_base.rules[0].antecedent.degree(-0.5), 1.0);
    assert_eq!(rule_base.rules[1].antecedent.degree(0.0), 1.0);
    assert_eq!(rule_base.rules[2].antecedent.degree(0.5), 1.0);
}

#[test]
fn mamdani_law_is_odd() {
    for (w, phi) in DESIGNS {
        for sigma in sigma_grid(phi) {
            let (plus, minus) = (mamdani(w, phi, sigma), mamdani(w, phi, -sigma));
            assert!(
                (plus + minus).abs() <= 1e-12 * w.max(1.0),
                "W={w} Phi={phi}: u({sigma}) = {plus}, u(-sigma) = {minus}"
            );
        }
    }
}

#[test]
fn mamdani_law_is_monotone_non_increasing() {
    for (w, phi) in DESIGNS {
        let grid = sigma_grid(phi);
        let values: Vec<f64> = grid.iter().map(|&s| mamdani(w, phi, s)).collect();
        for (pair, sigmas) in values.windows(2).zip(grid.windows(2)) {
            assert!(
                pair[1] <= pair[0] + 1e-12 * w,
                "W={w} Phi={phi}: u rises from {} at {} to {} at {}",
                pair[0],
                sigmas[0],
                pair[1],
                sigmas[1]
            );
        }
        // Strictly decreasing inside the boundary layer (it is not a constant).
        assert!(mamdani(w, phi, -0.5 * phi) > mamdani(w, phi, 0.5 * phi));
    }
}

#[test]
fn mamdani_law_saturates_at_plus_minus_w() {
    for (w, phi) in DESIGNS {
        for sigma in sigma_grid(phi) {
            let u = mamdani(w, phi, sigma);
            assert!(
                u.abs() <= w * (1.0 + 1e-12),
                "|u({sigma})| = {} > W = {w}",
                u.abs()
            );
            if sigma <= -phi {
                assert!((u - w).abs() <= 1e-12 * w, "u({sigma}) = {u}, not +W = {w}");
            }
            if sigma >= phi {
                assert!(
                    (u + w).abs() <= 1e-12 * w,
                    "u({sigma}) = {u}, not -W = -{w}"
                );
            }
        }
    }
}

#[test]
fn mamdani_law_stays_within_five_percent_of_w_of_the_takagi_sugeno_law() {
    for (w, phi) in DESIGNS {
        let worst = sigma_grid(phi)
            .into_iter()
            .map(|s| (mamdani(w, phi, s) - saturated_linear_law(w, phi, s)).abs())
            .fold(0.0, f64::max);
        eprintln!("W={w} Phi={phi}: max |Mamdani - TS| = {:.5} W", worst / w);
        assert!(worst <= 0.05 * w, "W={w} Phi={phi}: deviation {worst}");
        // ... and it is a different law: centroid defuzzification bends the line.
        assert!(worst > 0.005 * w, "W={w} Phi={phi}: deviation only {worst}");
    }
}

/// An independent, brute-force Mamdani inference: the aggregated output sampled on a fine grid
/// and integrated by the midpoint rule.
fn mamdani_by_sampling(w: f64, phi: f64, sigma: f64) -> f64 {
    let triangle = |left: f64, peak: f64, right: f64, y: f64| -> f64 {
        if y <= left || y >= right {
            0.0
        } else if y <= peak {
            (y - left) / (peak - left)
        } else {
            (right - y) / (right - peak)
        }
    };
    let s = (sigma / phi).clamp(-1.0, 1.0);
    let (fire_n, fire_ze, fire_p) = ((-s).max(0.0), 1.0 - s.abs(), s.max(0.0));
    let n = 400_000;
    let (lo, hi) = (-2.0 * w, 2.0 * w);
    let dy = (hi - lo) / n as f64;
    let (mut area, mut moment) = (0.0, 0.0);
    for i in 0..n {
        let y = lo + (i as f64 + 0.5) * dy;
        let mu = fire_n
            .min(triangle(0.0, w, 2.0 * w, y))
            .max(fire_ze.min(triangle(-w, 0.0, w, y)))
            .max(fire_p.min(triangle(-2.0 * w, -w, 0.0, y)));
        area += mu * dy;
        moment += y * mu * dy;
    }
    moment / area
}

#[test]
fn mamdani_centroid_is_exact() {
    for (w, phi) in [(1.0, 0.09), (2.5, 0.4)] {
        for k in -12..=12 {
            let sigma = phi * k as f64 / 10.0;
            let analytic = mamdani(w, phi, sigma);
            let sampled = mamdani_by_sampling(w, phi, sigma);
            assert!(
                (analytic - sampled).abs() <= 1e-6 * w,
                "W={w} Phi={phi} sigma={sigma}: analytic {analytic}, sampled {sampled}"
            );
        }
    }
    // Hand-computed: at sigma = -Phi/2 both clipped sets are symmetric about W/2.
    assert!((mamdani(1.0, 0.09, -0.045) - 0.5).abs() < 1e-14);
    assert_eq!(mamdani(1.0, 0.09, 0.0), 0.0);
}

#[test]
fn sign_law_is_minus_w_sgn_sigma() {
    for w in [0.0, 0.5, 1.0, 2.0] {
        assert_eq!(sign_law(w, 0.0), 0.0);
        assert_eq!(sign_law(w, -0.0), 0.0);
        for sigma in [1e-300, 1e-9, 0.05, 1.0, 1e9] {
            assert_eq!(sign_law(w, sigma), -w);
            assert_eq!(sign_law(w, -sigma), w);
        }
    }
}

#[test]
fn switching_parameters_dispatch_to_the_chosen_law() {
    let (w, phi, sigma) = (1.5, 0.2, 0.07);
    let output = |law| SwitchingParameters { law, w, phi }.switching_output(sigma);
    assert_eq!(
        output(SwitchingLaw::TakagiSugeno),
        TakagiSugenoRuleBase::fisc(w, phi).infer(sigma)
    );
    assert_eq!(output(SwitchingLaw::Mamdani), mamdani(w, phi, sigma));
    assert_eq!(output(SwitchingLaw::Sign), -w);
    for law in SwitchingLaw::ALL {
        assert_eq!(SwitchingLaw::from_code(law.code()), Some(law));
    }
    assert_eq!(SwitchingLaw::from_code(0), None);
    assert_eq!(SwitchingLaw::from_code(4), None);
}

#[test]
fn a_zero_gain_switches_nothing() {
    for law in SwitchingLaw::ALL {
        let parameters = SwitchingParameters {
            law,
            w: 0.0,
            phi: 0.09,
        };
        for sigma in [-1.0, -0.01, 0.0, 0.02, 3.0] {
            assert_eq!(
                parameters.switching_output(sigma),
                0.0,
                "{law:?} at {sigma}"
            );
        }
    }
}
