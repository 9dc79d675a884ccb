//! Wrap surfaces: the geometry of a path segment over a cylinder, sphere,
//! ellipsoid or torus, and the path-level wrapping loop.
//!
//! A line-for-line port of OpenSim's `OpenSim/Simulation/Wrap/` algorithms
//! (`WrapCylinder::wrapLine`, `WrapSphere::wrapLine`,
//! `WrapEllipsoid::wrapLine`, `WrapTorus::wrapLine`, `WrapMath`) and of
//! `GeometryPath::applyWrapObjects` / `calcLengthAfterPathComputation`
//! ([`WrapWorkspace::apply`]). The shapes are pure geometry: [`wrap_segment`] takes the two
//! points already expressed in the wrap object's own frame.
//!
//! Everything is generic over the scalar ([`Real`]): `f64` for lengths,
//! [`num_dual::Dual64`] for their exact derivatives (the path module's
//! `moment_arms_exact`). Dual numbers compare by value, so both take the
//! same branches and iteration counts.
//!
//! What it assumes: OpenSim 4.6 behaviour, including its quirks (they are
//! kept on purpose so that path lengths match OpenSim; each is named where
//! it is ported). OpenSim's "previous wrap" that a `PathWrap` carries from
//! one evaluation to the next has no effect on any result: `WrapResult`'s
//! copy assignment resets `factor` to NaN (`WrapResult.cpp`), so every shape
//! starts from NaN tangent points, and the ellipsoid overwrites `c1`/`sv`
//! before use. This module therefore keeps no state between calls.

mod apply;
mod cylinder;
mod ellipsoid;
pub(crate) mod math;
mod scalar;
mod sphere;
mod torus;

pub use apply::{body_fixed_xyz_pose, ApplyOptions, PathElement, PathWrapSpec, WrapWorkspace};
pub use scalar::Real;

use msk_model::model::WrapShape;
use nalgebra::Vector3;

/// An error in a wrap property value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WrapError {
    /// `quadrant` is not one of the spellings OpenSim accepts.
    #[error("quadrant: expected all, x, +x, -x, y, +y, -y, z, +z or -z (any case OpenSim accepts), got `{0}`")]
    Quadrant(String),
    /// `method` is not one of the spellings OpenSim accepts.
    #[error("method: expected hybrid, midpoint or axial, got `{0}`")]
    Method(String),
}

/// The side of a wrap object on which wrapping may occur
/// (`WrapObject::WrapQuadrant`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quadrant {
    /// Unconstrained.
    All,
    /// Only where x >= 0.
    PosX,
    /// Only where x < 0.
    NegX,
    /// Only where y >= 0.
    PosY,
    /// Only where y < 0.
    NegY,
    /// Only where z >= 0.
    PosZ,
    /// Only where z < 0.
    NegZ,
}

impl Quadrant {
    /// Parse the `quadrant` property with the spellings
    /// `WrapObject::extendFinalizeFromProperties` accepts (`-x`, `-X`, `x`,
    /// `+x`, `X`, `+X`, ... for y and z, `all`, `ALL`, `All`, and the default
    /// `Unassigned`, meaning all). An empty string, which is what a reader
    /// produces for an absent property, also means all.
    pub fn parse(s: &str) -> Result<Self, WrapError> {
        Ok(match s {
            "-x" | "-X" => Self::NegX,
            "x" | "+x" | "X" | "+X" => Self::PosX,
            "-y" | "-Y" => Self::NegY,
            "y" | "+y" | "Y" | "+Y" => Self::PosY,
            "-z" | "-Z" => Self::NegZ,
            "z" | "+z" | "Z" | "+Z" => Self::PosZ,
            "all" | "ALL" | "All" | "Unassigned" | "" => Self::All,
            _ => return Err(WrapError::Quadrant(s.to_string())),
        })
    }

    /// OpenSim's `(_wrapAxis, _wrapSign)`; sign 0 means unconstrained.
    pub(crate) fn axis_sign(self) -> (usize, i32) {
        match self {
            Self::All => (0, 0),
            Self::NegX => (0, -1),
            Self::PosX => (0, 1),
            Self::NegY => (1, -1),
            Self::PosY => (1, 1),
            Self::NegZ => (2, -1),
            Self::PosZ => (2, 1),
        }
    }
}

/// The ellipsoid wrapping method (`PathWrap::WrapMethod`); the other shapes
/// ignore it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapMethod {
    /// Blend of the axial ("Frans") and fan techniques.
    Hybrid,
    /// Wrapping plane through the midpoint of the chord.
    Midpoint,
    /// Wrapping plane from the most parallel major axis.
    Axial,
}

impl WrapMethod {
    /// Parse the `method` property with the spellings
    /// `PathWrap::extendConnectToModel` accepts (`hybrid`, `Hybrid`,
    /// `HYBRID`, ... and `Unassigned`, meaning hybrid; empty means absent,
    /// hence hybrid).
    pub fn parse(s: &str) -> Result<Self, WrapError> {
        Ok(match s {
            "hybrid" | "Hybrid" | "HYBRID" | "Unassigned" | "" => Self::Hybrid,
            "midpoint" | "Midpoint" | "MIDPOINT" => Self::Midpoint,
            "axial" | "Axial" | "AXIAL" => Self::Axial,
            _ => return Err(WrapError::Method(s.to_string())),
        })
    }
}

/// What happened to a segment (`WrapObject::WrapAction`, same order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapOutcome {
    /// The segment does not touch the object.
    NoWrap,
    /// One or both points are inside the object.
    InsideRadius,
    /// A wrap, which may not be the best one along the path.
    Wrapped,
    /// A wrap that must be used (the segment intersects the object).
    MandatoryWrap,
}

/// The wrap of one segment, in the wrap object's frame
/// (OpenSim's `WrapResult`), over the scalar `T` (`f64`, or a dual
/// number carrying derivatives).
#[derive(Debug, Clone)]
pub struct WrapResult<T: Real = f64> {
    /// Tangent point nearest the first point.
    pub r1: Vector3<T>,
    /// Tangent point nearest the second point.
    pub r2: Vector3<T>,
    /// Path length on the surface from `r1` to `r2`.
    pub length: T,
    /// Sampled surface points from `r1` towards `r2` (OpenSim's `wrap_pts`).
    /// An empty list after a `Wrapped` outcome makes the path loop treat the
    /// wrap as absent, as OpenSim does.
    pub surface_points: Vec<Vector3<T>>,
    /// OpenSim's `aFlag`: whether `r1`, `r2` and the surface points are in
    /// the wrap object's frame. When false (only in degenerate torus cases)
    /// OpenSim uses them untransformed, as if they were in the body frame.
    pub in_object_frame: bool,
    /// Ellipsoid wrapping-plane point (scaled coordinates, internal).
    pub(crate) c1: Vector3<T>,
    /// Ellipsoid plane seed point (scaled coordinates, internal).
    pub(crate) sv: Vector3<T>,
}

impl<T: Real> Default for WrapResult<T> {
    fn default() -> Self {
        let nan = Vector3::repeat(T::from(f64::NAN));
        Self {
            r1: nan,
            r2: nan,
            length: T::zero(),
            surface_points: Vec::new(),
            in_object_frame: false,
            c1: nan,
            sv: nan,
        }
    }
}

impl<T: Real> WrapResult<T> {
    /// The state every shape starts from: NaN tangent points (OpenSim's
    /// `previousWrap.r1 * previousWrap.factor` with `factor` NaN), zero
    /// length, no points. Keeps the point buffer's capacity.
    pub(crate) fn reset(&mut self) {
        let nan = Vector3::repeat(T::from(f64::NAN));
        self.r1 = nan;
        self.r2 = nan;
        self.c1 = nan;
        self.sv = nan;
        self.length = T::zero();
        self.surface_points.clear();
        self.in_object_frame = false;
    }

    /// Copy `other` into `self`, reusing `self`'s point buffer.
    pub fn copy_from(&mut self, other: &WrapResult<T>) {
        self.r1 = other.r1;
        self.r2 = other.r2;
        self.length = other.length;
        self.surface_points.clear();
        self.surface_points.extend_from_slice(&other.surface_points);
        self.in_object_frame = other.in_object_frame;
        self.c1 = other.c1;
        self.sv = other.sv;
    }
}

/// Options that change OpenSim's sampling of a cylinder wrap.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SegmentOptions {
    /// OpenSim's shortcut in `WrapCylinder::_make_spiral_path` taken when
    /// the model's visualization is disabled and the path has exactly one
    /// `PathWrap`: two surface points (and, as `single_wrap` implies, no
    /// tangent-point adjustment).
    pub cylinder_single_wrap_fast: bool,
    /// OpenSim's `WrapResult::singleWrap`: the path has exactly one
    /// `PathWrap`. Cylinders then skip `_adjust_tangent_point` (since
    /// OpenSim 4.4, WrapCylinder.cpp `_make_spiral_path`); with several
    /// wraps they adjust.
    pub single_wrap: bool,
}

/// Wrap the segment `p1`-`p2` (both in the wrap object's frame) over
/// `shape`. Fills `out` (its buffer is reused) and returns OpenSim's action.
/// With dual-number points, `out` carries the derivatives of the tangent
/// points and of the length along the points' seeded direction.
pub fn wrap_segment<T: Real>(
    shape: &WrapShape,
    quadrant: Quadrant,
    method: WrapMethod,
    p1: Vector3<T>,
    p2: Vector3<T>,
    options: SegmentOptions,
    out: &mut WrapResult<T>,
) -> WrapOutcome {
    out.reset();
    let (axis, sign) = quadrant.axis_sign();
    match *shape {
        WrapShape::Cylinder { radius, length } => {
            let cyl = cylinder::Cylinder {
                radius,
                length,
                wrap_axis: axis,
                wrap_sign: sign,
            };
            cyl.wrap_line(&p1, &p2, options, out)
        }
        WrapShape::Sphere { radius } => sphere::wrap_line(radius, axis, sign, &p1, &p2, out),
        WrapShape::Ellipsoid { dimensions } => {
            ellipsoid::wrap_line(&dimensions, axis, sign, method, &p1, &p2, out)
        }
        WrapShape::Torus {
            inner_radius,
            outer_radius,
        } => torus::wrap_line(
            inner_radius,
            outer_radius,
            (axis, sign),
            &p1,
            &p2,
            options.single_wrap,
            out,
        ),
    }
}
