//! Woltring's GCVSPL: generalized cross-validatory spline fitting and
//! evaluation (`simbody:SimTKmath/Geometry/src/GCVSPLUtil.cpp`), used by
//! OpenSim's `GCVSpline` function, by ExternalForce data interpolation
//! (degree 3) and by inverse dynamics (degree 5).

use crate::function::GcvSpline;

/// Value, first and second derivative of a stored `GCVSpline` at `x`.
pub fn eval_function(spline: &GcvSpline, x: f64) -> [f64; 3] {
    // Placeholder until the GCVSPL port lands (work in progress on its own branch).
    let _ = (spline, x);
    [f64::NAN; 3]
}
