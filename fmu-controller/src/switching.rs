//! The switching law `u_fs(sigma)` of the FISC (paper (3.11)-(3.12), Table 1; docs/model.md
//! section 5).
//!
//! Three laws share one signature, `u_fs = f(sigma; W, Phi)`:
//! - [`TakagiSugenoRuleBase`]: three rules with singleton consequents and weighted-average
//!   defuzzification. With the input partition of Fig. 1 it equals `-W sat(sigma / Phi)` exactly
//!   (the memberships sum to one and are linear between the breakpoints); it is implemented as the
//!   rule base all the same, so that the identity is a checked property, not an assumption.
//! - [`MamdaniRuleBase`]: the same input sets, triangular output sets, min implication, max
//!   aggregation and centroid defuzzification. The centroid is computed **analytically**: the
//!   aggregated membership is piecewise linear, every kink lies where two of its constituent lines
//!   cross, so the integrals are exact sums over those breakpoints (no sampling grid, no
//!   allocation, deterministic to rounding).
//! - [`sign_law`]: the plain sliding-mode switching `-W sgn(sigma)` of (3.7), kept to show the
//!   chattering the fuzzy laws remove.

/// Which switching law the controller uses (the FMU's `switching` enumeration).
use dual::Scalar;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SwitchingLaw {
    /// Three-rule Takagi-Sugeno rule base, weighted-average defuzzification (the paper's law).
    TakagiSugeno,
    /// Three-rule Mamdani rule base, centroid defuzzification.
    Mamdani,
    /// `-W sgn(sigma)`: the discontinuous law of classical sliding-mode control.
    Sign,
}

impl SwitchingLaw {
    /// Every law, in the order of their enumeration codes.
    pub const ALL: [SwitchingLaw; 3] = [Self::TakagiSugeno, Self::Mamdani, Self::Sign];

    /// The FMI enumeration item value (FMI enumerations conventionally start at 1).
    pub const fn code(self) -> i32 {
        match self {
            Self::TakagiSugeno => 1,
            Self::Mamdani => 2,
            Self::Sign => 3,
        }
    }

    /// The law with enumeration item value `code`, if there is one.
    pub const fn from_code(code: i32) -> Option<Self> {
        match code {
            1 => Some(Self::TakagiSugeno),
            2 => Some(Self::Mamdani),
            3 => Some(Self::Sign),
            _ => None,
        }
    }

    /// The FMI enumeration item name.
    pub const fn item_name(self) -> &'static str {
        match self {
            Self::TakagiSugeno => "takagi_sugeno",
            Self::Mamdani => "mamdani",
            Self::Sign => "sign",
        }
    }
}

/// A switching law with its two design constants: the output scale `W` (the switching gain, in
/// the units of `u_fs`) and the input scale `Phi` (the boundary-layer width on sigma).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchingParameters {
    /// Which law.
    pub law: SwitchingLaw,
    /// Output scale `W >= 0`: the law saturates at `+-W`.
    pub w: f64,
    /// Input scale `Phi > 0`: the fuzzy laws are linear-ish for `|sigma| < Phi` and saturated
    /// beyond. Ignored by [`SwitchingLaw::Sign`].
    pub phi: f64,
}

impl SwitchingParameters {
    /// `u_fs(sigma)`. Allocation-free; the rule bases are built on the stack per call (a handful
    /// of numbers), so a change of `W` or `Phi` takes effect at once.
    ///
    /// Generic over the scalar (forward differentiation, [`dual`]): on `f64` the law, on
    /// [`dual::Dual`] also its derivative, that of the branch evaluated at a breakpoint.
    pub fn switching_output<S: Scalar>(&self, sigma: S) -> S {
        match self.law {
            SwitchingLaw::TakagiSugeno => TakagiSugenoRuleBase::fisc(self.w, self.phi).infer(sigma),
            SwitchingLaw::Mamdani => MamdaniRuleBase::fisc(self.w, self.phi).infer(sigma),
            SwitchingLaw::Sign => sign_law(self.w, sigma),
        }
    }
}

/// `-W sgn(sigma)` with `sgn(0) = 0`.
pub fn sign_law<S: Scalar>(w: f64, sigma: S) -> S {
    if sigma.value() > 0.0 {
        S::constant(-w)
    } else if sigma.value() < 0.0 {
        S::constant(w)
    } else {
        S::constant(0.0)
    }
}

/// `-W sat(sigma / Phi)`: the closed form the Takagi-Sugeno rule base reduces to (used as the
/// reference in tests and in documentation; the controller runs the rule base).
pub fn saturated_linear_law(w: f64, phi: f64, sigma: f64) -> f64 {
    -w * (sigma / phi).clamp(-1.0, 1.0)
}

/// A membership function of an input fuzzy set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MembershipFunction {
    /// 1 for `x <= full_until`, 0 for `x >= zero_from`, linear in between.
    LeftShoulder {
        /// Where the plateau at 1 ends.
        full_until: f64,
        /// Where the membership has fallen to 0.
        zero_from: f64,
    },
    /// 0 outside `(set.left, set.right)`, 1 at `set.peak`, linear in between.
    Triangle(TriangularSet),
    /// 0 for `x <= zero_until`, 1 for `x >= full_from`, linear in between.
    RightShoulder {
        /// Where the membership starts to rise from 0.
        zero_until: f64,
        /// Where the plateau at 1 begins.
        full_from: f64,
    },
}

impl MembershipFunction {
    /// The degree of membership of `x`, in [0, 1].
    pub fn degree<S: Scalar>(&self, x: S) -> S {
        match *self {
            Self::LeftShoulder {
                full_until,
                zero_from,
            } => {
                if x.value() <= full_until {
                    S::constant(1.0)
                } else if x.value() >= zero_from {
                    S::constant(0.0)
                } else {
                    (S::constant(zero_from) - x) / (zero_from - full_until)
                }
            }
            Self::Triangle(set) => set.degree(x),
            Self::RightShoulder {
                zero_until,
                full_from,
            } => {
                if x.value() >= full_from {
                    S::constant(1.0)
                } else if x.value() <= zero_until {
                    S::constant(0.0)
                } else {
                    (x - zero_until) / (full_from - zero_until)
                }
            }
        }
    }
}

/// A triangular fuzzy set `(left, peak, right)` with `left <= peak <= right`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangularSet {
    /// Left foot (membership 0).
    pub left: f64,
    /// Apex (membership 1).
    pub peak: f64,
    /// Right foot (membership 0).
    pub right: f64,
}

impl TriangularSet {
    /// The degree of membership of `x`, in [0, 1]; a zero-width side is a vertical edge.
    pub fn degree<S: Scalar>(&self, x: S) -> S {
        let v = x.value();
        if v == self.peak {
            S::constant(1.0)
        } else if v <= self.left || v >= self.right {
            S::constant(0.0)
        } else if v < self.peak {
            (x - self.left) / (self.peak - self.left)
        } else {
            (S::constant(self.right) - x) / (self.right - self.peak)
        }
    }

    /// The rising side as a line `(slope, intercept)`, or `None` when it is vertical.
    fn rising_side(&self) -> Option<Line> {
        Line::through((self.left, 0.0), (self.peak, 1.0))
    }

    /// The falling side as a line `(slope, intercept)`, or `None` when it is vertical.
    fn falling_side(&self) -> Option<Line> {
        Line::through((self.peak, 1.0), (self.right, 0.0))
    }
}

/// The three input sets on sigma of Fig. 1(a): N (left shoulder from `-Phi` to 0), ZE (triangle
/// `-Phi, 0, Phi`), P (right shoulder from 0 to `Phi`). They form a partition of unity.
pub fn sigma_partition(phi: f64) -> [MembershipFunction; 3] {
    [
        MembershipFunction::LeftShoulder {
            full_until: -phi,
            zero_from: 0.0,
        },
        MembershipFunction::Triangle(TriangularSet {
            left: -phi,
            peak: 0.0,
            right: phi,
        }),
        MembershipFunction::RightShoulder {
            zero_until: 0.0,
            full_from: phi,
        },
    ]
}

/// `IF sigma is <antecedent> THEN u_fs = <consequent>` with a singleton consequent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TakagiSugenoRule {
    /// The input set on sigma.
    pub antecedent: MembershipFunction,
    /// The singleton output value.
    pub consequent: f64,
}

/// A zero-order Takagi-Sugeno rule base with weighted-average defuzzification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TakagiSugenoRuleBase {
    /// Table 1, in the order N, ZE, P of the input sets.
    pub rules: [TakagiSugenoRule; 3],
}

impl TakagiSugenoRuleBase {
    /// Table 1 with singleton outputs: N -> P = +W, ZE -> ZE = 0, P -> N = -W.
    pub fn fisc(w: f64, phi: f64) -> Self {
        let [negative, zero, positive] = sigma_partition(phi);
        Self {
            rules: [
                TakagiSugenoRule {
                    antecedent: negative,
                    consequent: w,
                },
                TakagiSugenoRule {
                    antecedent: zero,
                    consequent: 0.0,
                },
                TakagiSugenoRule {
                    antecedent: positive,
                    consequent: -w,
                },
            ],
        }
    }

    /// `sum(mu_i c_i) / sum(mu_i)`; 0 when no rule fires (cannot happen with the FISC partition).
    pub fn infer<S: Scalar>(&self, sigma: S) -> S {
        let (weighted, total) = self
            .rules
            .iter()
            .map(|rule| (rule.antecedent.degree(sigma), rule.consequent))
            .fold((S::zero(), S::zero()), |(weighted, total), (mu, c)| {
                (weighted + mu * c, total + mu)
            });
        if total.value() > 0.0 {
            weighted / total
        } else {
            S::zero()
        }
    }
}

/// `IF sigma is <antecedent> THEN u_fs is <consequent>` with a triangular output set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MamdaniRule {
    /// The input set on sigma.
    pub antecedent: MembershipFunction,
    /// The output set on u_fs.
    pub consequent: TriangularSet,
}

/// A Mamdani rule base: min implication, max aggregation, centroid defuzzification.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MamdaniRuleBase {
    /// Table 1, in the order N, ZE, P of the input sets.
    pub rules: [MamdaniRule; 3],
}

/// The lines the aggregated output of three rules is built from: two sides and a clip level per
/// rule, and zero.
const MAX_LINES: usize = 3 * 3 + 1;

/// The most breakpoints the aggregated output of three rules can have: the three corners of each
/// output set and every pairwise crossing of its lines.
const MAX_BREAKPOINTS: usize = 3 * 3 + MAX_LINES * (MAX_LINES - 1) / 2;

impl MamdaniRuleBase {
    /// Table 1 with triangular outputs N (-2W, -W, 0), ZE (-W, 0, W), P (0, W, 2W).
    pub fn fisc(w: f64, phi: f64) -> Self {
        let [negative, zero, positive] = sigma_partition(phi);
        let output_positive = TriangularSet {
            left: 0.0,
            peak: w,
            right: 2.0 * w,
        };
        let output_zero = TriangularSet {
            left: -w,
            peak: 0.0,
            right: w,
        };
        let output_negative = TriangularSet {
            left: -2.0 * w,
            peak: -w,
            right: 0.0,
        };
        Self {
            rules: [
                MamdaniRule {
                    antecedent: negative,
                    consequent: output_positive,
                },
                MamdaniRule {
                    antecedent: zero,
                    consequent: output_zero,
                },
                MamdaniRule {
                    antecedent: positive,
                    consequent: output_negative,
                },
            ],
        }
    }

    /// The firing strength of each rule for `sigma`.
    fn firing_strengths<S: Scalar>(&self, sigma: S) -> [S; 3] {
        self.rules.map(|rule| rule.antecedent.degree(sigma))
    }

    /// The aggregated output membership `max_i min(w_i, mu_i(y))` at `y`.
    fn aggregated_membership<S: Scalar>(&self, strengths: &[S; 3], y: S) -> S {
        self.rules
            .iter()
            .zip(strengths)
            .map(|(rule, &w)| w.min(rule.consequent.degree(y)))
            .fold(S::zero(), S::max)
    }

    /// The centroid of the aggregated output for `sigma`; 0 when no rule fires or every output
    /// set is degenerate (W = 0).
    ///
    /// Generic over the scalar: the breakpoints that are crossings with a clip level move with
    /// sigma, and so do the integrals; on `f64` the same operations as ever.
    pub fn infer<S: Scalar>(&self, sigma: S) -> S {
        let strengths = self.firing_strengths(sigma);
        let mut breakpoints = [S::zero(); MAX_BREAKPOINTS];
        let count = self.breakpoints(&strengths, &mut breakpoints);
        let breakpoints = &mut breakpoints[..count];
        breakpoints.sort_unstable_by(|a, b| a.value().total_cmp(&b.value()));
        let (area, moment) = breakpoints
            .windows(2)
            .filter(|pair| pair[1].value() > pair[0].value())
            .map(|pair| self.segment_integrals(&strengths, pair[0], pair[1]))
            .fold((S::zero(), S::zero()), |(area, moment), (da, dm)| {
                (area + da, moment + dm)
            });
        if area.value() > 0.0 {
            moment / area
        } else {
            S::zero()
        }
    }

    /// `(integral of mu, integral of y mu)` over `[a, b]`, where the aggregate `mu` is linear on
    /// the open interval. It is sampled at the quarter points (never at the ends, where a
    /// vertical edge could make it jump); two points determine the line, so this is exact.
    fn segment_integrals<S: Scalar>(&self, strengths: &[S; 3], a: S, b: S) -> (S, S) {
        let width = b - a;
        let middle = (a + b) * 0.5;
        let mu_first_quarter = self.aggregated_membership(strengths, a + width * 0.25);
        let mu_third_quarter = self.aggregated_membership(strengths, a + width * 0.75);
        let mu_middle = (mu_first_quarter + mu_third_quarter) * 0.5;
        let slope = (mu_third_quarter - mu_first_quarter) / (width * 0.5);
        let area = width * mu_middle;
        let moment = width * mu_middle * middle + slope * width.powi(3) / 12.0;
        (area, moment)
    }

    /// Fills `out` with every abscissa where the aggregated output may have a kink or a jump
    /// (the corners of the active output sets and the pairwise crossings of the aggregate's
    /// constituent lines inside the support); returns how many were written. Between two
    /// consecutive breakpoints the aggregate is linear.
    fn breakpoints<S: Scalar>(&self, strengths: &[S; 3], out: &mut [S; MAX_BREAKPOINTS]) -> usize {
        let mut lines = [Line::<S>::zero(); MAX_LINES];
        let mut line_count = 1; // lines[0] is the zero line
        let mut count = 0;
        let mut support = (f64::INFINITY, f64::NEG_INFINITY);
        for (rule, &w) in self.rules.iter().zip(strengths) {
            let set = rule.consequent;
            if w.value() <= 0.0 || set.right <= set.left {
                continue; // contributes nothing to the aggregate
            }
            support = (support.0.min(set.left), support.1.max(set.right));
            for corner in [set.left, set.peak, set.right] {
                out[count] = S::constant(corner);
                count += 1;
            }
            let sides_and_clip = [
                set.rising_side().map(Line::lift),
                set.falling_side().map(Line::lift),
                Some(Line::constant(w)),
            ];
            for line in sides_and_clip.into_iter().flatten() {
                lines[line_count] = line;
                line_count += 1;
            }
        }
        for i in 0..line_count {
            for j in (i + 1)..line_count {
                if let Some(y) = lines[i].crossing(&lines[j])
                    && y.value() > support.0
                    && y.value() < support.1
                {
                    out[count] = y;
                    count += 1;
                }
            }
        }
        count
    }
}

/// A line `mu = slope * y + intercept` of the output universe (a clip level moves with sigma
/// when differentiated: `S`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Line<S = f64> {
    slope: S,
    intercept: S,
}

impl<S: Scalar> Line<S> {
    fn zero() -> Self {
        Self {
            slope: S::zero(),
            intercept: S::zero(),
        }
    }

    fn constant(level: S) -> Self {
        Self {
            slope: S::zero(),
            intercept: level,
        }
    }

    fn lift(line: Line<f64>) -> Self {
        Self {
            slope: S::constant(line.slope),
            intercept: S::constant(line.intercept),
        }
    }

    /// The abscissa where two lines cross, `None` for parallel lines.
    fn crossing(&self, other: &Self) -> Option<S> {
        let slope_difference = self.slope - other.slope;
        (slope_difference.value() != 0.0)
            .then(|| (other.intercept - self.intercept) / slope_difference)
    }
}

impl Line {
    /// The line through two points, `None` when they share an abscissa (a vertical edge: its
    /// abscissa is a set corner, which is a breakpoint anyway).
    fn through((y0, mu0): (f64, f64), (y1, mu1): (f64, f64)) -> Option<Self> {
        if y1 == y0 {
            return None;
        }
        let slope = (mu1 - mu0) / (y1 - y0);
        Some(Self {
            slope,
            intercept: mu0 - slope * y0,
        })
    }
}
