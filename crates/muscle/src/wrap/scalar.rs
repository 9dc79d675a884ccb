//! The scalar the wrap geometry is written over: `f64` for lengths, a
//! forward-mode dual number ([`num_dual::Dual64`]) for their exact
//! derivatives.
//!
//! Dual numbers compare by their real part, so a dual evaluation takes
//! exactly the branches (and iteration counts) of the `f64` evaluation at
//! the same point, and its derivative part is the derivative of the very
//! function OpenSim computes there, iterations included.

use nalgebra::RealField;
use num_dual::Dual64;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Sub, SubAssign};

/// A real scalar of the wrap geometry: `f64` or [`Dual64`].
///
/// Only std operator traits with `f64` are added to nalgebra's
/// `RealField`, so that method names (`sqrt`, `acos`, ...) stay unambiguous.
pub trait Real:
    RealField
    + Copy
    + From<f64>
    + PartialOrd<f64>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign<f64>
    + SubAssign<f64>
    + MulAssign<f64>
    + DivAssign<f64>
{
    /// The real part (the value).
    fn re(self) -> f64;
}

impl Real for f64 {
    #[inline]
    fn re(self) -> f64 {
        self
    }
}

impl Real for Dual64 {
    #[inline]
    fn re(self) -> f64 {
        self.re
    }
}

/// `x` as a `T`.
#[inline]
pub(crate) fn c<T: Real>(x: f64) -> T {
    T::from(x)
}
