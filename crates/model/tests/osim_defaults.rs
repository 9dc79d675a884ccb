//! Properties a model file leaves out take OpenSim 4.6's values: the class
//! defaults (checked against OpenSim's getters when these tests were
//! written, see `osim::defaults`), and the document's `<defaults>` block.

use std::path::Path;

use msk_model::function::Function;
use msk_model::model::{ForceKind, Model, Muscle, PointActuator};
use msk_model::osim;

const PATH: &str = r#"<GeometryPath name="path"><PathPointSet><objects>
<PathPoint name="p1"><socket_parent_frame>/ground</socket_parent_frame><location>0 0.1 0</location></PathPoint>
<PathPoint name="p2"><socket_parent_frame>/bodyset/b</socket_parent_frame><location>0 -0.1 0</location></PathPoint>
</objects></PathPointSet></GeometryPath>"#;

fn muscle(class: &str, name: &str, own: &str) -> String {
    format!(r#"<{class} name="{name}">{own}{PATH}</{class}>"#)
}

fn document(version: u32, defaults: &str, forces: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="{version}"><Model name="probe">{defaults}
<BodySet><objects><Body name="b"><mass>1</mass><inertia>0.1 0.1 0.1 0 0 0</inertia></Body></objects></BodySet>
<JointSet><objects><PinJoint name="j"><socket_parent_frame>/ground</socket_parent_frame>
<socket_child_frame>/bodyset/b</socket_child_frame><coordinates><Coordinate name="q"/></coordinates></PinJoint></objects></JointSet>
<ForceSet><objects>{forces}</objects></ForceSet>
</Model></OpenSimDocument>"#
    )
}

fn parse(text: &str) -> osim::Loaded {
    osim::parse(text, Path::new("probe.osim")).unwrap_or_else(|e| panic!("{e}"))
}

fn muscle_of<'m>(model: &'m Model, name: &str) -> &'m Muscle {
    model
        .muscles()
        .find(|(f, _)| f.name == name)
        .map(|(_, m)| m)
        .unwrap_or_else(|| panic!("no muscle {name}"))
}

fn optimal_force(model: &Model, name: &str) -> f64 {
    match model
        .forces
        .iter()
        .find(|f| f.name == name)
        .map(|f| &f.kind)
    {
        Some(ForceKind::CoordinateActuator { optimal_force, .. }) => *optimal_force,
        other => panic!("{name} is not a coordinate actuator: {other:?}"),
    }
}

#[test]
fn min_control_without_an_element_is_the_class_default() {
    // OpenSim 4.6's getMinControl() on these elements (issue 18, defect 1).
    let cases = [
        ("Thelen2003Muscle", 0.01),
        ("Millard2012EquilibriumMuscle", 0.01),
        ("DeGrooteFregly2016Muscle", 0.0),
        ("RigidTendonMuscle", 0.0),
        ("Millard2012AccelerationMuscle", 0.0),
        ("Schutte1993Muscle_Deprecated", 0.0),
    ];
    let forces: String = cases.iter().map(|(c, _)| muscle(c, c, "")).collect();
    let model = parse(&document(40000, "", &forces)).model;
    for (class, expected) in cases {
        assert_eq!(muscle_of(&model, class).control, [expected, 1.0], "{class}");
    }
}

#[test]
fn millard_min_control_stays_0_01_with_minimum_activation_0() {
    // constructProperties sets min_control from minimum_activation's default;
    // reading minimum_activation later leaves it alone.
    let forces = muscle(
        "Millard2012EquilibriumMuscle",
        "m",
        "<minimum_activation>0</minimum_activation>",
    );
    let loaded = parse(&document(40000, "", &forces));
    let m = muscle_of(&loaded.model, "m");
    assert_eq!(m.control[0], 0.01);
    assert_eq!(m.parameter("minimum_activation"), Some(0.0));
}

#[test]
fn a_min_control_below_minimum_activation_is_reported() {
    let forces = muscle(
        "Thelen2003Muscle",
        "t",
        "<minimum_activation>0.05</minimum_activation>",
    );
    let loaded = parse(&document(40000, "", &forces));
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("muscle t") && w.contains("below minimum_activation")),
        "{:?}",
        loaded.warnings
    );
}

/// arm26 (opensim-core's StaticOptimization test model) has Thelen muscles
/// with minimum_activation 0, which OpenSim 4.6 refuses to load.
#[test]
fn a_thelen_minimum_activation_below_0_01_is_reported_and_used() {
    let forces = muscle(
        "Thelen2003Muscle",
        "t",
        "<minimum_activation>0</minimum_activation><min_control>0.00001</min_control>",
    );
    let loaded = parse(&document(40000, "", &forces));
    let named = |text: &str| {
        loaded
            .warnings
            .iter()
            .filter(|w| w.contains("muscle t") && w.contains(text))
            .count()
    };
    assert_eq!(
        named("minimum_activation 0 is below 0.01"),
        1,
        "{:?}",
        loaded.warnings
    );
    assert_eq!(
        named("below minimum_activation"),
        0,
        "{:?}",
        loaded.warnings
    );
    let m = muscle_of(&loaded.model, "t");
    assert_eq!(m.parameter("minimum_activation"), Some(0.0));
    assert_eq!(m.control[0], 0.00001);
    // Millard accepts a minimum activation of 0.
    let millard = muscle(
        "Millard2012EquilibriumMuscle",
        "m",
        "<minimum_activation>0</minimum_activation>",
    );
    let loaded = parse(&document(40000, "", &millard));
    assert!(
        !loaded.warnings.iter().any(|w| w.contains("is below 0.01")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn class_parameters_are_filled_and_unknown_numbers_kept_as_xml() {
    let forces = muscle(
        "Thelen2003Muscle",
        "t",
        "<KshapeActive>0.5</KshapeActive><Vmax>10</Vmax>",
    );
    let model = parse(&document(40000, "", &forces)).model;
    let m = muscle_of(&model, "t");
    assert_eq!(m.parameter("KshapeActive"), Some(0.5));
    assert_eq!(m.parameter("FmaxTendonStrain"), Some(0.04));
    assert_eq!(m.parameter("minimum_activation"), Some(0.01));
    assert_eq!(m.parameter("maximum_pennation_angle"), Some(0.1_f64.acos()));
    assert_eq!(m.parameter("Vmax"), None, "Thelen2003Muscle has no Vmax");
    let force = model.forces.iter().find(|f| f.name == "t").expect("t");
    assert!(force.extra.iter().any(|e| e.tag == "Vmax"));
    assert_eq!(
        (
            m.max_isometric_force,
            m.optimal_fiber_length,
            m.tendon_slack_length
        ),
        (1000.0, 0.1, 0.2),
        "Muscle's defaults"
    );
}

#[test]
fn the_defaults_block_applies_and_a_components_own_property_wins() {
    let defaults = r#"<defaults>
<Millard2012EquilibriumMuscle name="default"><min_control>0.2</min_control><max_isometric_force>546</max_isometric_force></Millard2012EquilibriumMuscle>
<CoordinateActuator name="default"><optimal_force>300</optimal_force><coordinate>Unassigned</coordinate></CoordinateActuator>
<Coordinate name="default"><range>-1 1</range></Coordinate>
<Schutte1993Muscle name="default"><time_scale>0.5</time_scale></Schutte1993Muscle>
</defaults>"#;
    let forces = [
        muscle("Millard2012EquilibriumMuscle", "from_defaults", ""),
        muscle(
            "Millard2012EquilibriumMuscle",
            "own",
            "<min_control>0.3</min_control><max_isometric_force>100</max_isometric_force>",
        ),
        muscle("Schutte1993Muscle_Deprecated", "renamed_class", ""),
        r#"<CoordinateActuator name="ca"><coordinate>q</coordinate></CoordinateActuator>
<CoordinateActuator name="ca_own"><coordinate>q</coordinate><optimal_force>5</optimal_force></CoordinateActuator>"#
            .to_string(),
    ]
    .concat();
    let model = parse(&document(40000, defaults, &forces)).model;
    let from_defaults = muscle_of(&model, "from_defaults");
    assert_eq!(from_defaults.control[0], 0.2);
    assert_eq!(from_defaults.max_isometric_force, 546.0);
    let own = muscle_of(&model, "own");
    assert_eq!(own.control[0], 0.3);
    assert_eq!(own.max_isometric_force, 100.0);
    assert_eq!(optimal_force(&model, "ca"), 300.0);
    assert_eq!(optimal_force(&model, "ca_own"), 5.0);
    assert_eq!(model.coordinates[0].range, [-1.0, 1.0]);
    // Only concrete class names count (OpenSim renames, then looks up the new name).
    assert_eq!(
        muscle_of(&model, "renamed_class").parameter("time_scale"),
        Some(0.1)
    );
}

#[test]
fn muscles_before_30513_drop_min_control_0_in_elements_and_defaults() {
    // Muscle::updateFromXMLNode: a pre-30513 min_control of 0 was a mistake
    // of the writers of the time; the class default replaces it.
    let forces = [
        muscle("Thelen2003Muscle", "zero", "<min_control>0</min_control>"),
        muscle(
            "Thelen2003Muscle",
            "kept",
            "<min_control>0.02</min_control>",
        ),
    ]
    .concat();
    let model = parse(&document(30000, "", &forces)).model;
    assert_eq!(muscle_of(&model, "zero").control, [0.01, 1.0]);
    assert_eq!(muscle_of(&model, "kept").control[0], 0.02);
    let newer = parse(&document(30513, "", &forces)).model;
    assert_eq!(muscle_of(&newer, "zero").control[0], 0.0);
}

#[test]
fn an_actuator_file_sees_its_own_defaults_over_the_models() {
    let dir = tempfile::tempdir().expect("temp dir");
    let defaults = r#"<defaults><CoordinateActuator name="default"><optimal_force>300</optimal_force></CoordinateActuator>
<PointActuator name="default"><optimal_force>1000</optimal_force></PointActuator></defaults>"#;
    let model = dir.path().join("m.osim");
    std::fs::write(&model, document(40000, defaults, "")).expect("write");
    let plain = dir.path().join("plain.xml");
    std::fs::write(
        &plain,
        r#"<OpenSimDocument Version="40000"><ForceSet name="r"><objects>
<CoordinateActuator name="r1"><coordinate>q</coordinate></CoordinateActuator></objects></ForceSet></OpenSimDocument>"#,
    )
    .expect("write");
    let own = dir.path().join("own.xml");
    std::fs::write(
        &own,
        r#"<OpenSimDocument Version="40000"><ForceSet name="r"><defaults>
<CoordinateActuator name="default"><optimal_force>77</optimal_force></CoordinateActuator></defaults><objects>
<CoordinateActuator name="r2"><coordinate>q</coordinate></CoordinateActuator>
<PointActuator name="r3"><body>b</body></PointActuator></objects></ForceSet></OpenSimDocument>"#,
    )
    .expect("write");
    let loaded = osim::read_with_force_sets(&model, &[plain, own], false).expect("read");
    assert_eq!(optimal_force(&loaded.model, "r1"), 300.0);
    assert_eq!(optimal_force(&loaded.model, "r2"), 77.0);
    let point = loaded.model.forces.iter().find(|f| f.name == "r3");
    assert!(
        matches!(point.map(|f| &f.kind), Some(ForceKind::PointActuator(PointActuator { optimal_force, .. })) if *optimal_force == 1000.0)
    );
}

#[test]
fn bodies_transform_axes_and_path_points_take_opensims_defaults() {
    let text = r#"<OpenSimDocument Version="40000"><Model name="m">
<BodySet><objects><Body name="b"><mass>0</mass><inertia>1 1 1 0 0 0</inertia></Body><Body name="c"><mass>1</mass></Body></objects></BodySet>
<JointSet><objects>
<CustomJoint name="j"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
<coordinates><Coordinate name="q"/></coordinates>
<SpatialTransform><TransformAxis name="rotation1"><coordinates>q</coordinates><axis>1 0 0</axis></TransformAxis></SpatialTransform></CustomJoint>
<PinJoint name="k"><socket_parent_frame>/bodyset/b</socket_parent_frame><socket_child_frame>/bodyset/c</socket_child_frame>
<coordinates><Coordinate name="r"/></coordinates></PinJoint></objects></JointSet>
<ForceSet><objects><Thelen2003Muscle name="m"><GeometryPath name="path"><PathPointSet><objects>
<PathPoint name="p1"><socket_parent_frame>/ground</socket_parent_frame></PathPoint>
<ConditionalPathPoint name="p2"><socket_parent_frame>/bodyset/b</socket_parent_frame><socket_coordinate>/jointset/j/q</socket_coordinate></ConditionalPathPoint>
<PathPoint name="p3"><socket_parent_frame>/bodyset/c</socket_parent_frame></PathPoint>
</objects></PathPointSet></GeometryPath></Thelen2003Muscle></objects></ForceSet>
</Model></OpenSimDocument>"#;
    let loaded = parse(text);
    let model = &loaded.model;
    // Body::getInertia: a massless body's inertia is reset to zero.
    assert_eq!(model.bodies[1].inertia, [0.0; 6]);
    assert!(loaded.warnings.iter().any(|w| w.contains("massless")));
    // TransformAxis's default function is Constant 0, so q moves nothing.
    assert_eq!(model.joints[0].axes[0].function, Function::Constant(0.0));
    assert_eq!(
        model.coordinates[0].motion_type,
        msk_model::model::MotionType::Coupled
    );
    let m = muscle_of(model, "m");
    assert!(matches!(
        m.path.points[1].kind,
        msk_model::model::PathPointKind::Conditional { range, .. } if range == [0.0, 0.0]
    ));
}

#[test]
fn a_body_without_mass_is_rejected_as_opensim_rejects_it() {
    let text = document(40000, "", "").replace("<mass>1</mass>", "");
    let message = osim::parse(&text, Path::new("probe.osim"))
        .expect_err("no mass")
        .to_string();
    assert!(
        message.contains("probe.osim") && message.contains("mass"),
        "{message}"
    );
}

#[test]
fn pre_30500_inertia_is_rounded_to_six_digits_from_1_1_1() {
    // Body::updateFromXMLNode writes the components through an ostream.
    let text = r#"<OpenSimDocument Version="20302"><Model name="m"><BodySet><objects>
<Body name="ground"><mass>0</mass></Body>
<Body name="b"><mass>2</mass><inertia_xx>0.10423309</inertia_xx><inertia_xy>0.001234567</inertia_xy>
<Joint><PinJoint name="j"><parent_body>ground</parent_body><location_in_parent>0.0724375965748 -0.0677245422 0</location_in_parent>
<CoordinateSet><objects><Coordinate name="q"/></objects></CoordinateSet></PinJoint></Joint></Body>
</objects></BodySet></Model></OpenSimDocument>"#;
    let model = parse(text).model;
    assert_eq!(
        model.bodies[1].inertia,
        [0.104233, 1.0, 1.0, 0.00123457, 0.0, 0.0]
    );
    let t = model.joints[0].parent_frame.translation;
    assert_eq!([t.x, t.y, t.z], [0.0724376, -0.0677245, 0.0]);
}

#[test]
fn a_model_with_defaults_round_trips_with_every_default_written() {
    let defaults = r#"<defaults><Thelen2003Muscle name="default"><KshapeActive>0.3</KshapeActive></Thelen2003Muscle></defaults>"#;
    let forces = [
        muscle("Thelen2003Muscle", "t", ""),
        muscle("Millard2012EquilibriumMuscle", "m", ""),
        muscle("DeGrooteFregly2016Muscle", "d", ""),
        r#"<CoordinateActuator name="ca"><coordinate>q</coordinate></CoordinateActuator>"#.into(),
    ]
    .concat();
    let first = parse(&document(40000, defaults, &forces)).model;
    let text = osim::to_string(&first);
    assert!(
        !text.contains("<defaults"),
        "the block is applied, not kept"
    );
    // The written muscle names its min_control, so OpenSim reads 0.01 too.
    let thelen = &text[text.find(r#"<Thelen2003Muscle name="t">"#).expect("t")..];
    let thelen = &thelen[..thelen.find("</Thelen2003Muscle>").expect("end")];
    assert!(
        thelen.contains("<min_control>0.01</min_control>"),
        "{thelen}"
    );
    assert!(
        thelen.contains("<KshapeActive>0.3</KshapeActive>"),
        "{thelen}"
    );
    let second = parse(&text).model;
    for name in ["t", "m", "d"] {
        let (a, b) = (muscle_of(&first, name), muscle_of(&second, name));
        assert_eq!(a.control, b.control, "{name}");
        assert_eq!(a.parameters, b.parameters, "{name}");
        assert_eq!(a.max_isometric_force, b.max_isometric_force, "{name}");
    }
    assert_eq!(optimal_force(&second, "ca"), 1.0);
    let ca = second.forces.iter().find(|f| f.name == "ca").expect("ca");
    assert!(matches!(
        ca.kind,
        ForceKind::CoordinateActuator { control, .. } if control == [f64::NEG_INFINITY, f64::INFINITY]
    ));
}

#[test]
fn written_functions_use_the_spelling_every_opensim_property_reads() {
    // OpenSim ignores <SimmSpline name="coupled_coordinates_function"> for an
    // optional property and <X name="function"> inside a MultiplierFunction:
    // it then failed with "no Function is defined" / "_osFunction is NULL".
    let text = r#"<OpenSimDocument Version="40000"><Model name="m">
<BodySet><objects><Body name="b"><mass>1</mass></Body></objects></BodySet>
<JointSet><objects><CustomJoint name="j"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>
<coordinates><Coordinate name="q"/><Coordinate name="r"><prescribed_function><Constant><value>0.5</value></Constant></prescribed_function></Coordinate></coordinates>
<SpatialTransform>
<TransformAxis name="rotation1"><coordinates>q</coordinates><axis>1 0 0</axis><LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
<TransformAxis name="translation1"><coordinates>q</coordinates><axis>1 0 0</axis>
<MultiplierFunction name="function"><function><SimmSpline><x>0 1 2</x><y>0 1 4</y></SimmSpline></function><scale>2</scale></MultiplierFunction></TransformAxis>
<TransformAxis name="translation2"><coordinates>r</coordinates><axis>0 1 0</axis><LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction></TransformAxis>
</SpatialTransform></CustomJoint></objects></JointSet>
<ConstraintSet><objects><CoordinateCouplerConstraint name="c">
<coupled_coordinates_function><LinearFunction><coefficients>2 0</coefficients></LinearFunction></coupled_coordinates_function>
<independent_coordinate_names>q</independent_coordinate_names><dependent_coordinate_name>r</dependent_coordinate_name>
</CoordinateCouplerConstraint></objects></ConstraintSet>
</Model></OpenSimDocument>"#;
    let first = parse(text).model;
    let written = osim::to_string(&first);
    let doc = msk_formats::xml::Document::parse(&written, Path::new("w.osim")).expect("xml");
    let mut wrapped = 0;
    let mut stack = vec![&doc.root];
    while let Some(e) = stack.pop() {
        for prop in [
            "coupled_coordinates_function",
            "prescribed_function",
            "function",
        ] {
            if let Some(p) = e.child(prop) {
                assert_eq!(p.children.len(), 1, "<{prop}> holds one function object");
                wrapped += 1;
            }
            assert!(
                !e.children.iter().any(|c| c.attr("name") == Some(prop)),
                "abbreviated <Class name=\"{prop}\"> in <{}>",
                e.tag
            );
        }
        stack.extend(e.children.iter());
    }
    // Six transform axes, the multiplier's inner function, the coupler, the prescribed function.
    assert_eq!(wrapped, 9);
    let second = parse(&written).model;
    assert_eq!(first.constraints, second.constraints);
    assert_eq!(first.joints, second.joints);
    assert_eq!(first.coordinates, second.coordinates);
}
