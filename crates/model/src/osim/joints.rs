//! Joints: every OpenSim joint class as a six-axis SpatialTransform, and
//! its coordinates with the MotionType OpenSim computes.

use std::collections::HashMap;

use nalgebra::Vector3;

use super::functions::function_property;
use crate::function::Function;
use crate::model::{Coordinate, JointKind, MotionType, TransformAxis};
use msk_formats::xml::{Element, Reading, XmlError};

/// The joint class of a tag, if it is one we model.
pub fn joint_kind(tag: &str) -> Option<JointKind> {
    Some(match tag {
        "CustomJoint" => JointKind::Custom,
        "PinJoint" => JointKind::Pin,
        "SliderJoint" => JointKind::Slider,
        "WeldJoint" => JointKind::Weld,
        "BallJoint" => JointKind::Ball,
        "FreeJoint" => JointKind::Free,
        "UniversalJoint" => JointKind::Universal,
        "GimbalJoint" => JointKind::Gimbal,
        "PlanarJoint" => JointKind::Planar,
        _ => return None,
    })
}

/// Which axes each fixed-class joint drives, in coordinate order:
/// (axis slot 0..6, unit axis, motion type).
fn fixed_layout(kind: JointKind) -> &'static [(usize, [f64; 3], MotionType)] {
    use MotionType::{Rotational as R, Translational as T};
    const X: [f64; 3] = [1.0, 0.0, 0.0];
    const Y: [f64; 3] = [0.0, 1.0, 0.0];
    const Z: [f64; 3] = [0.0, 0.0, 1.0];
    match kind {
        JointKind::Custom | JointKind::Weld => &[],
        JointKind::Pin => &[(0, Z, R)],
        JointKind::Slider => &[(3, X, T)],
        JointKind::Ball | JointKind::Gimbal => &[(0, X, R), (1, Y, R), (2, Z, R)],
        JointKind::Free => &[
            (0, X, R),
            (1, Y, R),
            (2, Z, R),
            (3, X, T),
            (4, Y, T),
            (5, Z, T),
        ],
        JointKind::Universal => &[(0, X, R), (1, Y, R)],
        JointKind::Planar => &[(0, Z, R), (3, X, T), (4, Y, T)],
    }
}

/// Unused axes: rotations complete the first free rotation axes to a
/// right-handed, non-collinear set; translations are X, Y, Z.
fn default_axis(slot: usize, kind: JointKind) -> Vector3<f64> {
    let rot_defaults: [[f64; 3]; 3] = match kind {
        JointKind::Pin | JointKind::Planar => [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        _ => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let v = if slot < 3 {
        rot_defaults[slot]
    } else {
        let mut t = [0.0; 3];
        t[slot - 3] = 1.0;
        t
    };
    Vector3::from(v)
}

/// Read one `<Coordinate>`.
pub fn read_coordinate(
    r: &Reading<'_>,
    e: &Element,
    joint_name: &str,
) -> Result<Coordinate, XmlError> {
    let range = match e.child("range") {
        Some(c) => r.f64_n::<2>(c)?,
        None => [-10.0, 10.0],
    };
    let name = e.name().to_string();
    let context = || format!("<prescribed_function> of coordinate {name} of joint {joint_name}");
    Ok(Coordinate {
        name: name.clone(),
        joint: 0,
        motion_type: MotionType::Coupled,
        default_value: r.child_f64_or(e, "default_value", 0.0)?,
        default_speed: r.child_f64_or(e, "default_speed_value", 0.0)?,
        range,
        clamped: r.child_bool_or(e, "clamped", false)?,
        locked: r.child_bool_or(e, "locked", false)?,
        prescribed: r.child_bool_or(e, "prescribed", false)?,
        prescribed_function: function_property(r, e, "prescribed_function", &context)?,
        free_to_satisfy_constraints: r.child_bool_or(e, "is_free_to_satisfy_constraints", false)?,
    })
}

/// The joint's axes and its coordinates in OpenSim's order (local indices
/// into the returned coordinate list).
pub struct JointAxes {
    /// Axes with coordinate indices local to `coordinates`.
    pub axes: [TransformAxis; 6],
    /// Coordinates in their final order, with motion types.
    pub coordinates: Vec<Coordinate>,
}

const AXIS_NAMES: [&str; 6] = [
    "rotation1",
    "rotation2",
    "rotation3",
    "translation1",
    "translation2",
    "translation3",
];

fn unit(axis: Vector3<f64>) -> Vector3<f64> {
    let n = axis.norm();
    // Already-unit axes are kept bit for bit, so writing and reading back is exact.
    if n > 0.0 && (n - 1.0).abs() > 4.0 * f64::EPSILON {
        axis / n
    } else {
        axis
    }
}

/// Build the axes of a joint from its element and the coordinates it lists.
pub fn build_axes(
    r: &Reading<'_>,
    e: &Element,
    kind: JointKind,
    listed: Vec<Coordinate>,
    warnings: &mut Vec<String>,
) -> Result<JointAxes, XmlError> {
    let joint_name = e.name();
    if kind != JointKind::Custom {
        let layout = fixed_layout(kind);
        let mut coordinates = listed;
        if coordinates.len() > layout.len() {
            return Err(r.error(
                e,
                format!(
                    "a {} has {} coordinates, found {}",
                    kind.class_name(),
                    layout.len(),
                    coordinates.len()
                ),
            ));
        }
        while coordinates.len() < layout.len() {
            let name = format!("{joint_name}_coord_{}", coordinates.len());
            warnings.push(format!(
                "joint {joint_name}: coordinate {name} created with defaults"
            ));
            coordinates.push(default_coordinate(name));
        }
        let mut axes: [TransformAxis; 6] = std::array::from_fn(|slot| TransformAxis {
            coordinates: Vec::new(),
            axis: default_axis(slot, kind),
            function: Function::Constant(0.0),
        });
        for (i, (slot, axis, motion)) in layout.iter().enumerate() {
            axes[*slot] = TransformAxis {
                coordinates: vec![i],
                axis: Vector3::from(*axis),
                function: Function::identity(),
            };
            coordinates[i].motion_type = *motion;
        }
        return Ok(JointAxes { axes, coordinates });
    }

    let st = r.required(e, "SpatialTransform")?;
    let mut by_name: HashMap<String, usize> = HashMap::new();
    for (i, c) in listed.iter().enumerate() {
        by_name.insert(c.name.clone(), i);
    }
    let mut listed: Vec<Option<Coordinate>> = listed.into_iter().map(Some).collect();
    // Coordinates in order of first appearance in the transform (issue #3191).
    let mut order: Vec<Coordinate> = Vec::new();
    let mut local: HashMap<String, usize> = HashMap::new();
    let mut axes_raw = Vec::with_capacity(6);
    for (slot, axis_name) in AXIS_NAMES.iter().enumerate() {
        let ta = st
            .children_named("TransformAxis")
            .find(|t| t.name() == *axis_name);
        let names: Vec<String> = ta
            .and_then(|t| t.child_text("coordinates"))
            .map(|t| t.split_whitespace().map(str::to_string).collect())
            .unwrap_or_default();
        let mut indices = Vec::with_capacity(names.len());
        for n in &names {
            let idx = match local.get(n) {
                Some(&i) => i,
                None => {
                    let c = match by_name.get(n).and_then(|&i| listed[i].take()) {
                        Some(c) => c,
                        None => {
                            warnings.push(format!(
                                "joint {joint_name}: coordinate {n} of {axis_name} is not listed; created with defaults"
                            ));
                            default_coordinate(n.clone())
                        }
                    };
                    order.push(c);
                    local.insert(n.clone(), order.len() - 1);
                    order.len() - 1
                }
            };
            indices.push(idx);
        }
        let axis = match ta.and_then(|t| t.child("axis")) {
            Some(a) => unit(Vector3::from(r.f64_n::<3>(a)?)),
            None => default_axis(slot, kind),
        };
        let context = || format!("<TransformAxis name={axis_name}> of joint {joint_name}");
        let function = match ta {
            Some(t) => function_property(r, t, "function", &context)?,
            None => None,
        };
        // TransformAxis's default function is Constant(0), coordinates or not
        // (TransformAxis.cpp): such an axis does not move.
        let function = function.unwrap_or(Function::Constant(0.0));
        axes_raw.push(TransformAxis {
            coordinates: indices,
            axis,
            function,
        });
    }
    // Listed coordinates that no axis uses stay, after the used ones.
    for c in listed.into_iter().flatten() {
        warnings.push(format!(
            "joint {joint_name}: coordinate {} does not appear in the SpatialTransform",
            c.name
        ));
        order.push(c);
    }
    let axes: [TransformAxis; 6] = match axes_raw.try_into() {
        Ok(a) => a,
        Err(_) => return Err(r.error(st, "expected six transform axes")),
    };
    check_independent(r, st, joint_name, &axes)?;
    for (i, c) in order.iter_mut().enumerate() {
        c.motion_type = custom_motion_type(&axes, i);
    }
    Ok(JointAxes {
        axes,
        coordinates: order,
    })
}

/// `CustomJoint::constructCoordinates`: the last pure (slope +-1 linear)
/// axis decides; otherwise Coupled.
fn custom_motion_type(axes: &[TransformAxis; 6], coord: usize) -> MotionType {
    let mut mt: Option<MotionType> = None;
    for (j, axis) in axes.iter().enumerate() {
        if !axis.coordinates.contains(&coord) {
            continue;
        }
        let pure = matches!(axis.function, Function::Linear { slope, .. } if slope == 1.0 || slope == -1.0);
        if pure {
            mt = Some(if j < 3 {
                MotionType::Rotational
            } else {
                MotionType::Translational
            });
        } else if mt.is_none() {
            mt = Some(MotionType::Coupled);
        }
    }
    mt.unwrap_or(MotionType::Coupled)
}

/// Rotation axes (and translation axes) must be pairwise non-collinear
/// (`SpatialTransform::connectToJoint`).
fn check_independent(
    r: &Reading<'_>,
    st: &Element,
    joint: &str,
    axes: &[TransformAxis; 6],
) -> Result<(), XmlError> {
    for group in [0, 3] {
        for i in group..group + 3 {
            for k in i + 1..group + 3 {
                if axes[i].axis.cross(&axes[k].axis).norm() < 1e-5 {
                    return Err(r.error(
                        st,
                        format!(
                            "joint {joint}: axes {} and {} are collinear",
                            AXIS_NAMES[i], AXIS_NAMES[k]
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn default_coordinate(name: String) -> Coordinate {
    Coordinate {
        name,
        joint: 0,
        motion_type: MotionType::Coupled,
        default_value: 0.0,
        default_speed: 0.0,
        range: [-10.0, 10.0],
        clamped: false,
        locked: false,
        prescribed: false,
        prescribed_function: None,
        free_to_satisfy_constraints: false,
    }
}
