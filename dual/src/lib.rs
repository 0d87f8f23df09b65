//! Forward-mode automatic differentiation for the models' exact directional derivatives
//! (`fmi2GetDirectionalDerivative`): a [`Dual`] number `value + derivative * eps` with
//! `eps^2 = 0`, and the [`Scalar`] trait that the models' physics and control laws are generic
//! over. Evaluated on `f64` the generic code is the model itself (monomorphized: the same
//! operations in the same order, so the same bits); evaluated on [`Dual`] with the direction in
//! the derivative parts it gives the Jacobian times the direction, exactly (to rounding), in one
//! pass through the same code.
//!
//! Branches (a saturation, a rule's breakpoint, a sign) are taken on [`Scalar::value`], so the
//! derivative at a switching point is that of the branch the model evaluates there.
//!
//! Operations with an `f64` on the right (`x * 2.0`, `x / t`) treat it as a constant; write a
//! constant on the left as `x * c` (floating-point `*` and `+` commute exactly) or
//! `S::constant(c) / x`.

#![forbid(unsafe_code)]

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// What the models compute with: `f64` (the simulation) or [`Dual`] (its derivatives).
pub trait Scalar:
    Copy
    + Debug
    + PartialEq
    + Send
    + Sync
    + 'static
    + num_traits::Zero
    + num_traits::One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
{
    /// A constant (derivative 0).
    fn constant(value: f64) -> Self;
    /// The value (what the model's branches look at).
    fn value(self) -> f64;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
    /// `self^n`.
    fn powi(self, n: i32) -> Self;
    /// The smaller by value, with `f64::min`'s rule for NaN (the other is returned).
    fn min(self, other: Self) -> Self;
    /// The larger by value, with `f64::max`'s rule for NaN.
    fn max(self, other: Self) -> Self;
}

impl Scalar for f64 {
    #[inline(always)]
    fn constant(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn value(self) -> f64 {
        self
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
}

/// `value + derivative * eps`, `eps^2 = 0`: a value and its derivative along one direction.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dual {
    pub value: f64,
    pub derivative: f64,
}

impl Dual {
    pub const fn new(value: f64, derivative: f64) -> Self {
        Self { value, derivative }
    }
}

impl Scalar for Dual {
    #[inline]
    fn constant(value: f64) -> Self {
        Self::new(value, 0.0)
    }
    #[inline]
    fn value(self) -> f64 {
        self.value
    }
    #[inline]
    fn sin(self) -> Self {
        Self::new(self.value.sin(), self.derivative * self.value.cos())
    }
    #[inline]
    fn cos(self) -> Self {
        Self::new(self.value.cos(), -self.derivative * self.value.sin())
    }
    #[inline]
    fn powi(self, n: i32) -> Self {
        let derivative = if n == 0 {
            0.0
        } else {
            f64::from(n) * self.value.powi(n - 1) * self.derivative
        };
        Self::new(self.value.powi(n), derivative)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        if other.value.is_nan() || self.value <= other.value {
            self
        } else {
            other
        }
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        if other.value.is_nan() || self.value >= other.value {
            self
        } else {
            other
        }
    }
}

impl num_traits::Zero for Dual {
    fn zero() -> Self {
        Self::new(0.0, 0.0)
    }
    fn is_zero(&self) -> bool {
        self.value == 0.0 && self.derivative == 0.0
    }
}

impl num_traits::One for Dual {
    fn one() -> Self {
        Self::new(1.0, 0.0)
    }
}

impl Add for Dual {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.value + o.value, self.derivative + o.derivative)
    }
}
impl Sub for Dual {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.value - o.value, self.derivative - o.derivative)
    }
}
impl Mul for Dual {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.value * o.value,
            self.derivative * o.value + self.value * o.derivative,
        )
    }
}
impl Div for Dual {
    type Output = Self;
    #[inline]
    fn div(self, o: Self) -> Self {
        let value = self.value / o.value;
        Self::new(value, (self.derivative - value * o.derivative) / o.value)
    }
}
impl Neg for Dual {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.value, -self.derivative)
    }
}
impl Add<f64> for Dual {
    type Output = Self;
    #[inline]
    fn add(self, c: f64) -> Self {
        Self::new(self.value + c, self.derivative)
    }
}
impl Sub<f64> for Dual {
    type Output = Self;
    #[inline]
    fn sub(self, c: f64) -> Self {
        Self::new(self.value - c, self.derivative)
    }
}
impl Mul<f64> for Dual {
    type Output = Self;
    #[inline]
    fn mul(self, c: f64) -> Self {
        Self::new(self.value * c, self.derivative * c)
    }
}
impl Div<f64> for Dual {
    type Output = Self;
    #[inline]
    fn div(self, c: f64) -> Self {
        Self::new(self.value / c, self.derivative / c)
    }
}

macro_rules! assign {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for Dual {
            #[inline]
            fn $method(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    };
}
assign!(AddAssign, add_assign, +);
assign!(SubAssign, sub_assign, -);
assign!(MulAssign, mul_assign, *);
assign!(DivAssign, div_assign, /);

#[cfg(test)]
mod tests {
    use super::*;

    /// Each rule against the derivative of a known function, at a point where nothing cancels.
    #[test]
    fn the_rules_give_known_derivatives() {
        let x = Dual::new(0.7, 1.0);
        let f = (x * x * 3.0 - x / 2.0 + 1.0) / (x + 2.0) - x.sin() * x.cos();
        let v = 0.7_f64;
        let exact = ((6.0 * v - 0.5) * (v + 2.0) - (3.0 * v * v - v / 2.0 + 1.0))
            / (v + 2.0).powi(2)
            - (v.cos() * v.cos() - v.sin() * v.sin());
        assert!(
            (f.derivative - exact).abs() < 1e-14,
            "{} vs {exact}",
            f.derivative
        );
        let value = (v * v * 3.0 - v / 2.0 + 1.0) / (v + 2.0) - v.sin() * v.cos();
        assert_eq!(f.value, value);
        let mut y = Dual::new(2.0, 1.0);
        y *= Dual::new(3.0, 0.0);
        y -= Dual::constant(1.0);
        y /= Dual::new(5.0, 0.0);
        y += -Dual::new(1.0, 0.0);
        assert_eq!(y, Dual::new(0.0, 3.0 / 5.0));
        let p = Dual::new(1.5, 1.0).powi(3);
        assert_eq!(p, Dual::new(1.5_f64.powi(3), 3.0 * 1.5 * 1.5));
        let (a, b) = (Dual::new(1.0, 2.0), Dual::new(3.0, 4.0));
        assert_eq!((a.min(b), a.max(b)), (a, b));
        let nan = Dual::new(f64::NAN, 0.0);
        assert_eq!((nan.max(a), a.max(nan)), (a, a));
    }

    /// On f64 the trait is the plain arithmetic.
    #[test]
    fn f64_is_itself() {
        let x = 0.3_f64;
        assert_eq!(Scalar::sin(x), x.sin());
        assert_eq!(<f64 as Scalar>::constant(2.5), 2.5);
        assert_eq!(Scalar::value(x), x);
    }
}
