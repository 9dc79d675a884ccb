//! Acceptance 3: `Schutte1993Muscle_Deprecated` fibre lengths of BothLegs
//! (opensim-core/muscleanalysis_bothlegs, OpenSim's testAnalyzeTool /
//! PlotterTool.xml with `solve_for_equilibrium_for_auxiliary_states`)
//! against `std_BothLegs_fiberLength.sto` within 1e-4 m (OpenSim's
//! tolerance). The states file gives each frame's coordinates (radians)
//! and each muscle's activation; AnalyzeTool equilibrates the muscles every
//! frame, so the fibre length is the isometric equilibrium at that
//! activation and path length; it also assembles the model, so the file's
//! constant patella coordinates follow the knee through their couplers
//! (without that, the quadriceps are up to 47 mm too long).

use msk_formats::storage::read_storage;
use msk_mechanics::kinematics::{update_positions, Data};
use msk_model::coupling::Coupling;
use msk_model::osim;
use msk_muscle::path::{evaluate_path, PathSet, PathWorkspace};
use msk_muscle::SchutteMuscle;
use msk_test_support::reference::reference_file;

#[test]
fn bothlegs_schutte_fiber_lengths_match_opensim() {
    let test = "bothlegs_schutte_fiber_lengths_match_opensim";
    let dir = "opensim-core/muscleanalysis_bothlegs";
    let (Some(model_path), Some(states), Some(std)) = (
        reference_file(test, &format!("{dir}/BothLegs.osim")),
        reference_file(test, &format!("{dir}/plotterGeneratedStates.sto")),
        reference_file(test, &format!("{dir}/std_BothLegs_fiberLength.sto")),
    ) else {
        return;
    };
    let model = osim::read(&model_path).expect("model").model;
    let paths = PathSet::new(&model).expect("paths");
    let states = read_storage(&states).expect("states");
    let std = read_storage(&std).expect("standard");
    let coordinate_columns: Vec<Option<usize>> = model
        .coordinates
        .iter()
        .map(|c| states.column_index(&c.name))
        .collect();
    let mut q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    let mut coupling = Coupling::new(&model).expect("couplers");
    let mut data = Data::new(&model);
    let mut ws = PathWorkspace::new(&model);
    let mut worst = 0.0f64;
    let mut compared = 0;
    for name in ["RF", "VASINT"] {
        let force = model
            .forces
            .iter()
            .find(|f| f.name == name)
            .expect("muscle");
        let muscle = SchutteMuscle::from_force(force).expect("Schutte muscle");
        let path = paths.paths.iter().find(|p| p.name == name).expect("path");
        let a_col = states
            .column_index(&format!("{name}.activation"))
            .expect("activation column");
        let std_col = std.column_index(name).expect("std column");
        for i in 0..std.nrows() {
            let t = std.time[i];
            let row = states
                .time
                .iter()
                .position(|&s| (s - t).abs() < 1e-9)
                .expect("state at the standard's time");
            for (k, c) in coordinate_columns.iter().enumerate() {
                if let Some(c) = c {
                    q[k] = states.row(row)[*c];
                }
            }
            // AnalyzeTool assembles the model: the patella coordinates of
            // the file are constants, its couplers move them with the knee.
            coupling.update(&q);
            coupling.apply_positions(&mut q);
            update_positions(&model, &mut data, &q);
            let length = evaluate_path(&model, &data, path, &mut ws).length;
            let a = states.row(row)[a_col];
            let lf = muscle.isometric_equilibrium(length, a).fiber_length;
            let d = (lf - std.row(i)[std_col]).abs();
            worst = worst.max(d);
            compared += 1;
        }
    }
    eprintln!("BothLegs Schutte fibre lengths: {compared} values, max |d lf| = {worst:.3e} m");
    assert_eq!(compared, 2 * std.nrows());
    assert!(worst < 1e-4, "max |d lf| {worst:e}");
}
