//! The scalar type and the only caller of `libm`.
//!
//! All transcendentals go through `libm` (never the platform's) so that every target
//! computes the same bits for the same inputs.

/// The scalar used throughout the core's public API.
#[cfg(not(feature = "f64"))]
pub type Real = f32;
/// The scalar used throughout the core's public API.
#[cfg(feature = "f64")]
pub type Real = f64;

use core::ops::{Add, Div, Mul, Neg, Sub};

/// A floating-point scalar the model kernels are generic over, so that the host can run
/// the very same equations in `f64` (e.g. inside a least-squares fit) while the public
/// API stays on [`Real`].
pub trait Scalar:
    Copy
    + PartialOrd
    + core::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// Lossy conversion from an `f64` literal or value (rounds to nearest).
    fn of(v: f64) -> Self;
    /// The value as an `f64` (exact).
    fn to_f64(self) -> f64;
    /// `e^x`, through libm.
    fn exp(self) -> Self;
    /// Natural logarithm, through libm.
    fn ln(self) -> Self;
    /// `x^e`, through libm.
    fn powf(self, e: Self) -> Self;
    /// Square root, through libm.
    fn sqrt(self) -> Self;
    /// Sine, through libm.
    fn sin(self) -> Self;
    /// Cosine, through libm.
    fn cos(self) -> Self;
    /// The angle of (x, self), through libm.
    fn atan2(self, x: Self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// Neither NaN nor infinite.
    fn is_finite(self) -> bool;
    /// The larger (`self` where equal).
    fn max(self, o: Self) -> Self {
        if o > self { o } else { self }
    }
    /// The smaller (`self` where equal).
    fn min(self, o: Self) -> Self {
        if o < self { o } else { self }
    }
}

impl Scalar for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    #[inline]
    fn of(v: f64) -> Self {
        v as f32
    }
    #[inline]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn exp(self) -> Self {
        libm::expf(self)
    }
    #[inline]
    fn ln(self) -> Self {
        libm::logf(self)
    }
    #[inline]
    fn powf(self, e: Self) -> Self {
        libm::powf(self, e)
    }
    #[inline]
    fn sqrt(self) -> Self {
        libm::sqrtf(self)
    }
    #[inline]
    fn sin(self) -> Self {
        libm::sinf(self)
    }
    #[inline]
    fn cos(self) -> Self {
        libm::cosf(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2f(self, x)
    }
    #[inline]
    fn abs(self) -> Self {
        libm::fabsf(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
}

impl Scalar for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    #[inline]
    fn of(v: f64) -> Self {
        v
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline]
    fn exp(self) -> Self {
        libm::exp(self)
    }
    #[inline]
    fn ln(self) -> Self {
        libm::log(self)
    }
    #[inline]
    fn powf(self, e: Self) -> Self {
        libm::pow(self, e)
    }
    #[inline]
    fn sqrt(self) -> Self {
        libm::sqrt(self)
    }
    #[inline]
    fn sin(self) -> Self {
        libm::sin(self)
    }
    #[inline]
    fn cos(self) -> Self {
        libm::cos(self)
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        libm::atan2(self, x)
    }
    #[inline]
    fn abs(self) -> Self {
        libm::fabs(self)
    }
    #[inline]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}

/// `Real` from an `f64` constant.
#[inline]
pub fn r(v: f64) -> Real {
    Real::of(v)
}

/// A `Real` widened to the f64 of the running sums (exact).
#[inline]
pub fn wide(v: Real) -> f64 {
    v.to_f64()
}
