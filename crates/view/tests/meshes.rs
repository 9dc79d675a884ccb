//! Mesh files as triangle lists: the readers on hand-written fixtures
//! (tests/data: a tetrahedron as ascii, inline binary and appended base64
//! VTK PolyData, two pieces with a triangle strip, a cube as ASCII and
//! binary STL and as OBJ quads), and the export of a model whose bodies
//! name them: `/meshes` vertices in ground equal the body poses applied to
//! the files' points (scaled, through the mesh's offset frame) to 1e-9,
//! a missing file warned about by name and its body drawn by simple shapes.

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::motion::{MotionOptions, StatesMotion};
use msk_model::rotation::rotation_xyz;
use msk_view::export::{export, Extras};
use msk_view::inputs::{attach_meshes, outline, read_model};
use msk_view::mesh::{read_mesh, MeshError, TriangleMesh};
use msk_view::pose::Poser;
use nalgebra::{Point3, Quaternion, UnitQuaternion, Vector3};
use predicates::str::contains;
use serde_json::Value;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn fixture(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(rel)
}

/// The triangles as coordinate triples.
fn triangles(m: &TriangleMesh) -> Vec<[[f64; 3]; 3]> {
    m.indices
        .chunks_exact(3)
        .map(|t| [0, 1, 2].map(|k| m.points[t[k] as usize]))
        .collect()
}

#[test]
fn the_three_vtp_encodings_give_the_same_tetrahedron() {
    let ascii = read_mesh(&data("tetra_ascii.vtp")).unwrap();
    assert_eq!(
        ascii.points,
        [
            [0.0, 0.0, 0.0],
            [0.125, 0.0, 0.0],
            [0.0, 0.25, 0.0],
            [0.0, 0.0, 0.5]
        ]
    );
    assert_eq!(ascii.indices, [0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3]);
    for f in ["tetra_binary.vtp", "tetra_appended.vtp"] {
        assert_eq!(read_mesh(&data(f)).unwrap(), ascii, "{f}");
    }
}

#[test]
fn vtp_pieces_and_strips_are_triangulated() {
    let m = read_mesh(&data("pieces_strips.vtp")).unwrap();
    assert_eq!(m.points.len(), 7);
    // The strip 0 1 2 3 is (0 1 2) and (2 1 3); the second piece's points
    // follow the first's.
    assert_eq!(m.indices, [0, 1, 2, 2, 1, 3, 4, 5, 6]);
    assert_eq!(m.points[4], [0.0, 0.0, 1.0]);
}

#[test]
fn stl_and_obj_cubes_are_the_same_twelve_triangles() {
    let ascii = read_mesh(&data("cube_ascii.stl")).unwrap();
    let binary = read_mesh(&data("cube_binary.stl")).unwrap();
    let obj = read_mesh(&data("cube.obj")).unwrap();
    assert_eq!(ascii.triangles(), 12);
    assert_eq!(triangles(&ascii), triangles(&binary));
    assert_eq!(triangles(&ascii), triangles(&obj));
    assert_eq!(obj.points.len(), 8);
    // Every vertex is a corner of the 0.125 m cube.
    assert!(ascii
        .points
        .iter()
        .all(|p| p.iter().all(|v| v.abs() == 0.0625)));
}

#[test]
fn unreadable_meshes_are_typed_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("absent.vtp");
    assert!(matches!(read_mesh(&missing), Err(MeshError::Io { .. })));
    let ply = dir.path().join("x.ply");
    std::fs::write(&ply, "ply\n").unwrap();
    assert!(matches!(read_mesh(&ply), Err(MeshError::Format { .. })));
    let text = std::fs::read_to_string(data("tetra_ascii.vtp")).unwrap();
    let compressed = dir.path().join("z.vtp");
    std::fs::write(
        &compressed,
        text.replace(
            "byte_order=\"LittleEndian\"",
            "byte_order=\"LittleEndian\" compressor=\"vtkZLibDataCompressor\"",
        ),
    )
    .unwrap();
    let e = read_mesh(&compressed).unwrap_err().to_string();
    assert!(e.contains("vtkZLibDataCompressor"), "{e}");
    let bad = dir.path().join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nf 1 2 3\n").unwrap();
    assert!(read_mesh(&bad)
        .unwrap_err()
        .to_string()
        .contains("vertex 2"));
}

/// Pelvis: the tetrahedron (Geometry/, scaled 2 1 0.5), a missing file, and
/// the OBJ cube on an offset frame; sacrum: the binary STL; lumbar5: only
/// a missing file (simple shapes).
const PELVIS_GEOMETRY: &str = r#"<Body name="pelvis">
    <attached_geometry>
        <Mesh name="pelvis_tetra">
            <socket_frame>..</socket_frame>
            <scale_factors>2 1 0.5</scale_factors>
            <Appearance><opacity>0.5</opacity><color>1 0.9 0.8</color></Appearance>
            <mesh_file>tetra.vtp</mesh_file>
        </Mesh>
        <Mesh name="pelvis_absent"><mesh_file>absent_pelvis.vtp</mesh_file></Mesh>
    </attached_geometry>
    <components>
        <PhysicalOffsetFrame name="pelvis_cube_frame">
            <socket_parent>..</socket_parent>
            <translation>0.01 -0.02 0.03</translation>
            <orientation>0.3 -0.2 0.1</orientation>
            <attached_geometry>
                <Mesh name="pelvis_cube"><scale_factors>1 2 3</scale_factors><mesh_file>cube.obj</mesh_file></Mesh>
            </attached_geometry>
        </PhysicalOffsetFrame>
    </components>"#;

const SACRUM_GEOMETRY: &str = r#"<Body name="sacrum">
    <attached_geometry>
        <Mesh name="sacrum_cube"><mesh_file>cube_binary.stl</mesh_file></Mesh>
    </attached_geometry>"#;

const LUMBAR5_GEOMETRY: &str = r#"<Body name="lumbar5">
    <attached_geometry>
        <Mesh name="l5"><mesh_file>absent_l5.stl</mesh_file></Mesh>
    </attached_geometry>"#;

/// A copy of the lifting model with mesh files next to it.
fn model_with_meshes(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(fixture("models/lifting_75kg.osim")).unwrap();
    let text = text
        .replacen("<Body name=\"pelvis\">", PELVIS_GEOMETRY, 1)
        .replacen("<Body name=\"sacrum\">", SACRUM_GEOMETRY, 1)
        .replacen("<Body name=\"lumbar5\">", LUMBAR5_GEOMETRY, 1);
    let path = dir.join("model.osim");
    std::fs::write(&path, text).unwrap();
    std::fs::create_dir(dir.join("Geometry")).unwrap();
    std::fs::copy(data("tetra_ascii.vtp"), dir.join("Geometry/tetra.vtp")).unwrap();
    std::fs::copy(
        data("cube_binary.stl"),
        dir.join("Geometry/cube_binary.stl"),
    )
    .unwrap();
    std::fs::copy(data("cube.obj"), dir.join("cube.obj")).unwrap();
    path
}

/// A body, its mesh's points in the body frame and its triangles.
type Expected<'a> = (&'a str, Vec<Vector3<f64>>, &'a [u32]);

fn v3(v: &Value) -> Vector3<f64> {
    Vector3::new(
        v["x"].as_f64().unwrap(),
        v["y"].as_f64().unwrap(),
        v["z"].as_f64().unwrap(),
    )
}

#[test]
fn mesh_vertices_in_ground_are_the_posed_file_points() {
    let dir = tempfile::tempdir().unwrap();
    let model_path = model_with_meshes(dir.path());
    let (model, _) = read_model(&model_path).unwrap();
    let mut o = outline(&model);
    let warnings = attach_meshes(&mut o, &model, &model_path);
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].contains("pelvis") && warnings[0].contains("absent_pelvis.vtp"));
    assert!(warnings[1].contains("lumbar5") && warnings[1].contains("absent_l5.stl"));

    let coords = fixture("trials/stoop_natural_coordinates.mot");
    let mut poser = Poser::new(&model, &coords, Some(6.0), None).unwrap();
    let (bytes, summary) = export(&o, &mut poser, &Extras::default()).unwrap();
    assert_eq!(summary.messages["/meshes"], 1);

    // Expected points in each body's frame, from the files.
    let tetra = read_mesh(&data("tetra_ascii.vtp")).unwrap();
    let cube_obj = read_mesh(&data("cube.obj")).unwrap();
    let cube_stl = read_mesh(&data("cube_binary.stl")).unwrap();
    let r = rotation_xyz(&Vector3::new(0.3, -0.2, 0.1));
    let t = Vector3::new(0.01, -0.02, 0.03);
    let scaled = |m: &TriangleMesh, s: [f64; 3]| -> Vec<Vector3<f64>> {
        m.points
            .iter()
            .map(|p| Vector3::new(p[0] * s[0], p[1] * s[1], p[2] * s[2]))
            .collect()
    };
    let expected: Vec<Expected<'_>> = vec![
        ("pelvis", scaled(&tetra, [2.0, 1.0, 0.5]), &tetra.indices),
        (
            "pelvis",
            scaled(&cube_obj, [1.0, 2.0, 3.0])
                .into_iter()
                .map(|p| r * p + t)
                .collect(),
            &cube_obj.indices,
        ),
        ("sacrum", scaled(&cube_stl, [1.0; 3]), &cube_stl.indices),
    ];

    let mut meshes = None;
    let mut tf = Vec::new();
    let mut bodies = None;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        match m.channel.topic.as_str() {
            "/meshes" => meshes = Some(v),
            "/tf" => tf.push(v),
            "/bodies" if bodies.is_none() => bodies = Some(v),
            _ => {}
        }
    }
    let meshes = meshes.unwrap();
    let entities = meshes["entities"].as_array().unwrap();
    assert_eq!(entities.len(), 2, "pelvis and sacrum");
    let lists: Vec<(&str, &Value)> = entities
        .iter()
        .flat_map(|e| {
            assert_eq!(e["frame_locked"], true);
            assert_eq!(e["frame_id"], e["id"]);
            let body = e["frame_id"].as_str().unwrap();
            e["triangles"]
                .as_array()
                .unwrap()
                .iter()
                .map(move |l| (body, l))
        })
        .collect();
    assert_eq!(lists.len(), expected.len());
    assert_eq!(lists[0].1["color"]["a"], 0.5);
    // Bodies with a drawn mesh have no simple shapes; lumbar5 (file missing) has.
    let bodies = bodies.unwrap();
    let drawn: Vec<&str> = bodies["entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert!(!drawn.contains(&"pelvis") && !drawn.contains(&"sacrum"));
    assert!(drawn.contains(&"lumbar5"));

    let motion = StatesMotion::read(&model, &coords, &MotionOptions::default(), Some(6.0))
        .unwrap()
        .motion;
    let mut d = Data::new(&model);
    let mut worst = 0.0f64;
    for k in (0..motion.len()).step_by(100) {
        kinematics::update_positions(&model, &mut d, motion.q(k));
        let transforms = tf[k]["transforms"].as_array().unwrap();
        for ((body, list), (want_body, points, indices)) in lists.iter().zip(&expected) {
            assert_eq!(body, want_body);
            let b = model.body_index(body).unwrap();
            let pose = transforms
                .iter()
                .find(|t| t["child_frame_id"] == *body)
                .unwrap();
            let q = &pose["rotation"];
            let rot = UnitQuaternion::from_quaternion(Quaternion::new(
                q["w"].as_f64().unwrap(),
                q["x"].as_f64().unwrap(),
                q["y"].as_f64().unwrap(),
                q["z"].as_f64().unwrap(),
            ));
            let origin = v3(&pose["translation"]);
            let got = list["points"].as_array().unwrap();
            assert_eq!(got.len(), points.len());
            let idx: Vec<u32> = list["indices"]
                .as_array()
                .unwrap()
                .iter()
                .map(|i| i.as_u64().unwrap() as u32)
                .collect();
            assert_eq!(&idx[..], *indices);
            for (g, p) in got.iter().zip(points) {
                let in_ground = rot * v3(g) + origin;
                let want = d.body_pose[b] * Point3::from(*p);
                worst = worst.max((in_ground - want.coords).norm());
            }
        }
    }
    assert!(worst < 1e-9, "largest vertex difference {worst:e}");
}

#[test]
fn the_cli_names_a_missing_mesh_file() {
    let dir = tempfile::tempdir().unwrap();
    model_with_meshes(dir.path());
    std::fs::copy(
        fixture("trials/stoop_natural_coordinates.mot"),
        dir.path().join("c.mot"),
    )
    .unwrap();
    Command::cargo_bin("msk-view")
        .unwrap()
        .current_dir(dir.path())
        .args([
            "mcap",
            "--model",
            "model.osim",
            "--coordinates",
            "c.mot",
            "--out",
            "t.mcap",
        ])
        .assert()
        .success()
        .stderr(contains(
            "warning: pelvis: mesh file absent_pelvis.vtp not found",
        ))
        .stderr(contains("absent_l5.stl"))
        .stderr(contains("/meshes 1"));
    assert!(dir.path().join("t.mcap").is_file());
}
