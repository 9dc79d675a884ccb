//! The MCAP read back with the `mcap` crate: channels and schema names,
//! one message per frame, body poses equal to msk-model's BodyKinematics
//! to 1e-9, muscle polylines equal to the path points, activation colours,
//! deterministic bytes; and the CLI's exit codes and atomic output.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use msk_analyze::kinematics::BodyKinematics;
use msk_mechanics::kinematics::{self, Data};
use msk_mechanics::motion::{MotionOptions, StatesMotion};
use msk_muscle::path::{evaluate_path, PathSet, PathWorkspace};
use msk_view::carried_box::carried_box;
use msk_view::export::{export, Extras};
use msk_view::inputs::{outline, read_markers, read_model, read_series};
use msk_view::pose::Poser;
use serde_json::Value;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn fixture(rel: &str) -> PathBuf {
    root().join("fixtures").join(rel)
}

/// A synthetic activation file: muscle k at time t has a = (k mod 10)/10 + 0.05 sin t.
fn write_activations(dir: &Path, muscles: &[String], time: &[f64]) -> PathBuf {
    let path = dir.join("activation.sto");
    let mut s = format!(
        "Static Optimization\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader\ntime",
        time.len(),
        muscles.len() + 1
    );
    for m in muscles {
        s.push('\t');
        s.push_str(m);
    }
    s.push('\n');
    for &t in time {
        s.push_str(&format!("{t}"));
        for k in 0..muscles.len() {
            s.push_str(&format!("\t{}", activation(k, t)));
        }
        s.push('\n');
    }
    std::fs::write(&path, s).unwrap();
    path
}

fn activation(k: usize, t: f64) -> f64 {
    (k % 10) as f64 / 10.0 + 0.05 * t.sin()
}

struct Read {
    /// topic -> (schema name, schema encoding, message encoding)
    channels: BTreeMap<String, (String, String, String)>,
    /// topic -> messages (log time, JSON)
    messages: BTreeMap<String, Vec<(u64, Value)>>,
}

fn read_back(bytes: &[u8]) -> Read {
    let mut r = Read {
        channels: BTreeMap::new(),
        messages: BTreeMap::new(),
    };
    for m in mcap::MessageStream::new(bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        r.channels.insert(
            m.channel.topic.clone(),
            (
                schema.name.clone(),
                schema.encoding.clone(),
                m.channel.message_encoding.clone(),
            ),
        );
        r.messages
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, serde_json::from_slice(&m.data).unwrap()));
    }
    r
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

/// Body-fixed XYZ angles of a quaternion (x, y, z, w), as BodyKinematics reports them.
fn xyz_angles(q: [f64; 4]) -> ([f64; 3], [[f64; 3]; 3]) {
    let [x, y, z, w] = q;
    let r = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - z * w),
            2.0 * (x * z + y * w),
        ],
        [
            2.0 * (x * y + z * w),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - x * w),
        ],
        [
            2.0 * (x * z - y * w),
            2.0 * (y * z + x * w),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    let b = r[0][2].clamp(-1.0, 1.0).asin();
    let a = (-r[1][2]).atan2(r[2][2]);
    let c = (-r[0][1]).atan2(r[0][0]);
    ([a, b, c], r)
}

#[test]
fn lifting_trial_reads_back_as_exported() {
    let model_path = fixture("models/lifting_75kg.osim");
    let coords = fixture("trials/stoop_natural_coordinates.mot");
    let trc = fixture("trials/stoop_natural_markers.trc");
    let loads = fixture("trials/stoop_natural_grf.xml");
    let (model, _) = read_model(&model_path).unwrap();
    let o = outline(&model);
    let lowpass = Some(6.0);
    let motion = StatesMotion::read(&model, &coords, &MotionOptions::default(), lowpass)
        .unwrap()
        .motion;
    let dir = tempfile::tempdir().unwrap();
    let act_path = write_activations(dir.path(), &o.muscles, &motion.time);
    let markers = read_markers(&trc).unwrap();
    let extras = Extras {
        markers: Some(markers.clone()),
        activations: Some(read_series(&act_path).unwrap()),
        signals: vec![
            ("coordinates".into(), read_series(&coords).unwrap()),
            ("activations".into(), read_series(&act_path).unwrap()),
        ],
        joint_loads: None,
        carried_box: carried_box(&markers),
    };
    let mut poser = Poser::new(&model, &coords, lowpass, Some(&loads)).unwrap();
    let (bytes, summary) = export(&o, &mut poser, &extras).unwrap();
    let frames = motion.len();
    assert!(frames > 600, "{frames} frames");

    let r = read_back(&bytes);
    let expect = [
        ("/tf", "foxglove.FrameTransforms"),
        ("/bodies", "foxglove.SceneUpdate"),
        ("/muscles", "foxglove.SceneUpdate"),
        ("/markers/model", "foxglove.SceneUpdate"),
        ("/markers/experimental", "foxglove.SceneUpdate"),
        ("/box", "foxglove.SceneUpdate"),
        ("/loads", "foxglove.SceneUpdate"),
        ("/signals", "msk.TrialSignals"),
    ];
    assert_eq!(r.channels.len(), expect.len(), "{:?}", r.channels.keys());
    for (topic, schema) in expect {
        let (name, enc, msg_enc) = &r.channels[topic];
        assert_eq!(name, schema, "{topic}");
        assert_eq!(enc, "jsonschema", "{topic}");
        assert_eq!(msg_enc, "json", "{topic}");
        let n = r.messages[topic].len();
        let want = if topic == "/markers/experimental" || topic == "/box" {
            markers.time.len()
        } else {
            frames
        };
        assert_eq!(n, want, "{topic}: messages");
        assert_eq!(summary.messages[topic], want as u64, "{topic}: summary");
    }

    // The box: a cube at the centroid of the eight BOX_* corners, its edges
    // the corners' spacing (the fixture's box is 0.30 x 0.25 x 0.40 m).
    let corners: Vec<usize> = (0..markers.names.len())
        .filter(|&k| markers.names[k].starts_with("BOX_"))
        .collect();
    assert_eq!(corners.len(), 8, "{:?}", markers.names);
    let n = markers.names.len();
    let mut drawn = 0;
    for (i, (_, msg)) in r.messages["/box"].iter().enumerate() {
        let cubes = msg["entities"][0]["cubes"].as_array().unwrap();
        let frame = &markers.positions[i * n..(i + 1) * n];
        if corners
            .iter()
            .any(|&k| frame[k].iter().any(|v| !v.is_finite()))
        {
            assert!(cubes.is_empty(), "frame {i}: a box without its corners");
            continue;
        }
        assert_eq!(cubes.len(), 1, "frame {i}");
        let centre: Vec<f64> = (0..3)
            .map(|a| corners.iter().map(|&k| frame[k][a]).sum::<f64>() / 8.0)
            .collect();
        let p = &cubes[0]["pose"]["position"];
        for (a, key) in ["x", "y", "z"].iter().enumerate() {
            assert!((f(&p[key]) - centre[a]).abs() < 1e-9, "frame {i}: {key}");
        }
        let s = &cubes[0]["size"];
        for (key, want) in [("x", 0.30), ("y", 0.25), ("z", 0.40)] {
            assert!(
                (f(&s[key]) - want).abs() < 2e-3,
                "frame {i}: size {key} {}",
                s[key]
            );
        }
        drawn += 1;
    }
    assert!(drawn > 600, "{drawn} frames with the box");

    // Message time = trial time.
    for (k, (t, _)) in r.messages["/tf"].iter().enumerate() {
        let want = (motion.time[k].max(0.0) * 1e9).round() as u64;
        assert!(t.abs_diff(want) <= 1, "frame {k}: {t} ns vs {want}");
    }

    // Body poses: mass-centre positions and body-fixed XYZ angles against BodyKinematics.
    let bk = BodyKinematics::new(&model, &["all".to_string()], false, false).unwrap();
    let out = bk.run(&model, &motion).unwrap();
    let pos = &out[0].table;
    let mut worst = 0.0f64;
    for (k, (_, msg)) in r.messages["/tf"].iter().enumerate() {
        let tf = msg["transforms"].as_array().unwrap();
        assert_eq!(tf.len(), model.bodies.len() - 1);
        for (b, t) in tf.iter().enumerate() {
            let body = &model.bodies[b + 1];
            assert_eq!(t["child_frame_id"], body.name.as_str());
            assert_eq!(t["parent_frame_id"], "ground");
            let tr = &t["translation"];
            let q = &t["rotation"];
            let q = [f(&q["x"]), f(&q["y"]), f(&q["z"]), f(&q["w"])];
            let (angles, rot) = xyz_angles(q);
            let c = body.mass_center;
            let com: Vec<f64> = (0..3)
                .map(|i| {
                    [f(&tr["x"]), f(&tr["y"]), f(&tr["z"])][i]
                        + rot[i][0] * c.x
                        + rot[i][1] * c.y
                        + rot[i][2] * c.z
                })
                .collect();
            let col = |s: &str| pos.column_index(&format!("{}_{s}", body.name)).unwrap();
            let row = pos.row(k);
            for (i, s) in ["X", "Y", "Z"].iter().enumerate() {
                worst = worst.max((com[i] - row[col(s)]).abs());
            }
            for (i, s) in ["Ox", "Oy", "Oz"].iter().enumerate() {
                worst = worst.max((angles[i] - row[col(s)]).abs());
            }
        }
    }
    assert!(worst < 1e-9, "largest pose difference {worst:e}");

    // Muscle polylines: the path points of msk-model's path evaluation
    // (written to the micrometre, SCENE_RESOLUTION).
    let paths = PathSet::new(&model).unwrap();
    let mut ws = PathWorkspace::new(&model);
    let mut data = Data::new(&model);
    for k in (0..frames).step_by(50) {
        kinematics::update_positions(&model, &mut data, motion.q(k));
        let entities = r.messages["/muscles"][k].1["entities"]
            .as_array()
            .unwrap()
            .clone();
        assert_eq!(entities.len(), o.muscles.len());
        for (m, (e, path)) in entities.iter().zip(&paths.paths).enumerate() {
            assert_eq!(e["id"], o.muscles[m].as_str());
            assert_eq!(e["frame_id"], "ground");
            let state = evaluate_path(&model, &data, path, &mut ws);
            let line = &e["lines"][0];
            assert_eq!(line["type"], 0, "line strip");
            let points = line["points"].as_array().unwrap();
            assert_eq!(points.len(), state.points.len(), "{}", o.muscles[m]);
            for (p, q) in points.iter().zip(state.points) {
                for (a, b) in [(f(&p["x"]), q.x), (f(&p["y"]), q.y), (f(&p["z"]), q.z)] {
                    assert!(
                        (a - b).abs() <= 0.5e-6 + 1e-12,
                        "{}: {a} vs {b}",
                        o.muscles[m]
                    );
                }
            }
            // Colour from the activation at this frame: red rises with it.
            let a = activation(m, motion.time[k]).clamp(0.0, 1.0);
            let red = f(&line["color"]["r"]);
            assert!(
                (red - (0.2 + 0.7 * a)).abs() < 1e-9,
                "{}: red {red} for a {a}",
                o.muscles[m]
            );
        }
    }

    // Signals carry the coordinates and activations by name.
    let s0 = &r.messages["/signals"][10].1;
    let j = o
        .coordinates
        .iter()
        .position(|c| c == "knee_angle_r")
        .unwrap();
    assert!(s0["coordinates"].get(&o.coordinates[j]).is_some());
    assert!(s0["activations"].get(&o.muscles[3]).is_some());

    // Ground reactions as arrows in ground.
    let loads0 = &r.messages["/loads"][frames / 2].1["entities"];
    assert!(!loads0.as_array().unwrap().is_empty());
    assert_eq!(loads0[0]["frame_id"], "ground");
    assert!(f(&loads0[0]["arrows"][0]["shaft_length"]) > 0.0);

    // Same inputs, same bytes.
    let mut poser = Poser::new(&model, &coords, lowpass, Some(&loads)).unwrap();
    let (again, _) = export(&o, &mut poser, &extras).unwrap();
    assert!(again == bytes, "two exports of the same inputs differ");

    // Chunked and zstd-compressed.
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(!summary.chunk_indexes.is_empty());
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
}

#[test]
fn joint_reactions_become_arrows_in_their_frame() {
    let model_path = fixture("models/lifting_75kg.osim");
    let coords = fixture("trials/stoop_natural_coordinates.mot");
    let (model, _) = read_model(&model_path).unwrap();
    let o = outline(&model);
    let dir = tempfile::tempdir().unwrap();
    let jra = dir.path().join("jra.sto");
    let cols = ["fx", "fy", "fz", "px", "py", "pz"]
        .map(|s| format!("L5_S1_on_lumbar5_in_lumbar5_{s}"))
        .join("\t");
    std::fs::write(
        &jra,
        format!("jra\nversion=1\nnRows=2\nnColumns=7\ninDegrees=no\nendheader\ntime\t{cols}\n0\t10\t-2000\t5\t0\t0.01\t0\n10\t10\t-2000\t5\t0\t0.01\t0\n"),
    )
    .unwrap();
    let extras = Extras {
        joint_loads: Some(read_series(&jra).unwrap()),
        ..Extras::default()
    };
    let mut poser = Poser::new(&model, &coords, None, None).unwrap();
    let (bytes, _) = export(&o, &mut poser, &extras).unwrap();
    let r = read_back(&bytes);
    let e = &r.messages["/loads"][0].1["entities"][0];
    assert_eq!(e["frame_id"], "lumbar5");
    assert_eq!(e["id"], "L5_S1");
    assert_eq!(e["frame_locked"], true);
    let a = &e["arrows"][0];
    assert_eq!(f(&a["pose"]["position"]["y"]), 0.01);
    let len = f(&a["shaft_length"]) + f(&a["head_length"]);
    let n = (10.0f64 * 10.0 + 2000.0 * 2000.0 + 25.0).sqrt();
    assert!((len - n * msk_view::export::ARROW_SCALE).abs() < 1e-9);
    assert!(!r.channels.contains_key("/muscles") || !o.muscles.is_empty());
    assert!(
        !r.channels.contains_key("/signals"),
        "no signal groups given"
    );
}

#[test]
fn cli_exit_codes_and_atomic_output() {
    #[allow(deprecated)]
    let bin = assert_cmd::cargo::cargo_bin("msk-view");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t.mcap");
    // Bad input: exit 2, the shared error line naming the file, no file.
    let run = std::process::Command::new(&bin)
        .args(["mcap", "--model"])
        .arg(fixture("models/lifting_75kg.osim"))
        .arg("--coordinates")
        .arg(dir.path().join("missing.mot"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.starts_with("msk-view: error: ") && stderr.contains("missing.mot"),
        "{stderr}"
    );
    assert!(!out.exists());
    // Usage error: exit 2.
    let status = std::process::Command::new(&bin)
        .arg("mcap")
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(2));
    // Unwritable output (a folder that does not exist): exit 1.
    let status = std::process::Command::new(&bin)
        .args(["report", "--dir"])
        .arg(dir.path())
        .args(["--trial", "none", "--out"])
        .arg(dir.path().join("no/such/dir/r.html"))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(1));
    // Success leaves only the output (no temporary file).
    let status = std::process::Command::new(&bin)
        .args(["report", "--dir"])
        .arg(dir.path())
        .args(["--trial", "none", "--out"])
        .arg(dir.path().join("r.html"))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["r.html"]);
}
