//! Debug: recover OpenSim's static pose from the standard model.
use msk_ik::{run, RunOptions, Settings, Tasks};
use msk_model::formats::setup::SetupFile;
use msk_model::kinematics::{self, Data};
use msk_scale::tool::{run_setup_file, ToolOptions};
use nalgebra::{Point3, Vector3};
fn objective(model: &msk_model::model::Model, tasks: &Tasks, frame: &[Vector3<f64>], q: &[f64]) -> f64 {
    let mut d = Data::new(model);
    kinematics::update_positions(model, &mut d, q);
    let mut w = 0.0; let mut s = 0.0;
    for t in &tasks.markers {
        let o = frame[t.column];
        if !o.iter().all(|v| v.is_finite()) { continue; }
        let m = &model.markers[t.marker];
        let p = d.body_pose[m.body] * Point3::from(m.location);
        s += t.weight * (p.coords - o).norm_squared(); w += t.weight;
    }
    let mut c = 0.0;
    for t in &tasks.coordinates {
        let r = match t.target { msk_ik::tasks::Target::Constant(v) => v, _ => 0.0 };
        c += t.weight * (q[t.coordinate] - r).powi(2);
    }
    s / (2.0 * w) + c / 2.0
}
fn main() {
    let dir = "/work/shared/reference/opensim-core/scale_gait2354";
    let tmp = std::env::temp_dir().join("scdbg");
    let mut options = ToolOptions { out_dir: Some(tmp.clone()), ..Default::default() }; options.placer.accuracy = std::env::var("ACC").map(|v| v.parse().unwrap()).unwrap_or(1e-9);
    let setup_path = format!("{dir}/subject01_Setup_Scale.xml");
    let run_ = run_setup_file(setup_path.as_ref(), &options).unwrap();
    let setup = SetupFile::read(setup_path.as_ref()).unwrap().scale().unwrap();
    let std = msk_model::osim::read(format!("{dir}/std_subject01_simbody.osim").as_ref()).unwrap().model;
    let scaled_text = &run_.outputs.iter().find(|o| o.what == "scaled model").unwrap().text;
    let mut scaled = msk_model::osim::parse(scaled_text, "x.osim".as_ref()).unwrap().model;
    let trial = msk_model::formats::read_trc(format!("{dir}/subject01_static.trc").as_ref()).unwrap().to_meters();
    msk_scale::markers::delete_unused_markers(&mut scaled, &trial.marker_names);
    let rows: Vec<usize> = (0..trial.nframes()).filter(|&i| trial.time[i] >= 1.0 && trial.time[i] <= 2.0).collect();
    let mut frame = vec![Vector3::zeros(); trial.nmarkers()];
    for &r in &rows { for (a, p) in frame.iter_mut().zip(trial.frame(r)) { *a += p; } }
    for a in &mut frame { *a /= rows.len() as f64; }
    println!("rows {} first {} last {}", rows.len(), trial.time[rows[0]], trial.time[*rows.last().unwrap()]);
    // Model with the standard's markers.
    let mut with_std = run_.model.clone();
    for m in &mut with_std.markers { m.location = std.markers.iter().find(|s| s.name == m.name).unwrap().location; }
    let pose = msk_model::formats::trc::MarkerTable { time: vec![1.0], frame_numbers: vec![1], positions: frame.clone(), orig_num_frames: 1, ..trial.clone() };
    let tasks0 = Tasks::resolve(&with_std, &trial.marker_names, &[], None, "t", "t").unwrap();
    let opts = RunOptions { settings: Settings { accuracy: 1e-10, ..Default::default() }, ..Default::default() };
    let r = run(&with_std, &pose, tasks0, &opts, "t").unwrap();
    println!("recovered pose errors {:?}", r.errors[0]);
    let qstar = r.q.clone();
    let ours = &run_.placement.as_ref().unwrap().q;
    let tasks = Tasks::resolve(&scaled, &trial.marker_names, &setup.marker_placer.tasks, None, "t", "t").unwrap();
    println!("objective at ours {:.9e}, at OpenSim's {:.9e}", objective(&scaled, &tasks, &frame, ours), objective(&scaled, &tasks, &frame, &qstar));
    for (k, c) in scaled.coordinates.iter().enumerate() {
        println!("{:20} ours {:10.5} opensim {:10.5}", c.name, ours[k].to_degrees(), qstar[k].to_degrees());
    }
}
