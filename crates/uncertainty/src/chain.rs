//! The lifting trial's chain in process, as `tools/pipeline/Makefile`
//! runs it on one trial, with every sampled input applied where it enters:
//!
//! 1. markers (metres) + soft-tissue artefact and noise -> IK
//!    (`msk_ik::run`, the model's marker weights), the coordinates as
//!    msk-ik writes them (8 decimals);
//! 2. plates x calibration gain -> low-pass at the sampled cutoff
//!    (`msk_id::filter_loads::lowpass_columns`, as msk-filter-loads);
//! 3. the motion cycle from the (perturbed) hand markers
//!    (`msk_ehfm::trial::detect_cycle`) and the hand loads of the sampled
//!    EHF&M approach merged with the plates (`msk_ehfm::loads`);
//! 4. SO (`msk_so::ModelSo`, the pipeline's residual actuators, the
//!    sampled cutoff) on the model with the sampled segment masses, mass
//!    centres and maximum isometric forces;
//! 5. JRA (`msk_jra::tool::run`) at L5/S1, L4/L5, L1/L2 on the lower
//!    vertebra in its frame, compression and shear, as msk-jra writes it;
//! 6. the curves time-normalized over the handling phase as the phases
//!    file prints it (`msk_normalize::timenorm::resample`, 101 points),
//!    the peaks, and the L5/S1 peak normalized by body weight (BWPCN,
//!    `y / BW^b`, with the sampled exponent b).
//!
//! No subprocess runs; the stages that take file paths (the ExternalLoads
//! of SO and JRA, JRA's coordinates and forces) get files in a scratch
//! folder per run, written as the binaries write them, so that a run with
//! nominal inputs reproduces the pipeline's files (the anchor,
//! [`Chain::nominal`] against `<trial>_curves.sto`).
//!
//! ID is not run: the L5/S1 loads do not depend on it (SO computes its own
//! inverse dynamics per frame).

use std::path::{Path, PathBuf};

use msk_ehfm::approach1::Hands;
use msk_ehfm::boxspec::BoxSpec;
use msk_ehfm::trial::{detect_cycle, parse_handling, CycleSettings};
use msk_formats::storage::write_storage_to;
use msk_formats::{
    parse_storage, read_external_loads, read_storage, read_trc, write_external_loads,
    write_storage, ExternalLoads, MarkerTable, Precision, Table, WriteOptions,
};
use msk_jra::tool::{JraInputs, KinematicInput};
use msk_jra::{Accelerations, Decompose, OutputOptions};
use msk_mechanics::motion::{frames, CoordinateOptions};
use msk_model::model::{ForceKind, Model};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use nalgebra::Vector3;

use crate::mc::{Draw, Sampled};
use crate::sources::{Source, Spreads};
use crate::UncertaintyError;

/// The pipeline's joints and the columns of its curves file.
pub const JOINTS: [&str; 3] = ["L5_S1", "L4_L5", "L1_L2"];
/// Curves time-normalized, as `tools/pipeline` writes `<trial>_curves.sto`.
pub const CURVES: [&str; 7] = [
    "L5_S1_compression",
    "L5_S1_shear_x",
    "L5_S1_shear_z",
    "L4_L5_compression",
    "L4_L5_shear_x",
    "L1_L2_compression",
    "L1_L2_shear_x",
];
/// Scalars: the peak compression of each level, the largest anterior-
/// posterior shear magnitude of each level, and the L5/S1 peak normalized
/// by body weight (BWPCN).
pub const SCALARS: [&str; 7] = [
    "L5_S1_compression_peak",
    "L4_L5_compression_peak",
    "L1_L2_compression_peak",
    "L5_S1_shear_x_peak",
    "L4_L5_shear_x_peak",
    "L1_L2_shear_x_peak",
    "L5_S1_compression_peak_bwpcn",
];
/// Points over the cycle.
pub const POINTS: usize = 101;
/// Markers on the box (rigid, not on skin) start with this and are not
/// perturbed: approach 5 differentiates them twice, and their own noise is
/// already in the recording.
pub const BOX_MARKER_PREFIX: &str = "BOX_";

/// Where the trial's files are and how the pipeline runs it.
#[derive(Debug, Clone)]
pub struct TrialFiles {
    /// The model (.osim).
    pub model: PathBuf,
    /// Markers (.trc).
    pub markers: PathBuf,
    /// Force plates (ExternalLoads .xml with its data file).
    pub grf: PathBuf,
    /// Residual actuators appended to the model for SO and JRA.
    pub actuators: PathBuf,
    /// Box mass (kg).
    pub box_mass: f64,
    /// Time window of SO and JRA (the pipeline's `--time 0 <duration>`).
    pub time: [f64; 2],
    /// Nominal low-pass cutoff (Hz).
    pub lowpass: f64,
    /// Nominal EHF&M approach (1, 2 or 5).
    pub approach: u8,
    /// Frames of SO and JRA: every n-th row (1: all, as the pipeline).
    pub step: usize,
}

/// The trial loaded once, with what does not change between runs.
#[derive(Debug)]
pub struct Chain {
    files: TrialFiles,
    /// The model as read (IK's).
    model: Model,
    /// The model with the residual actuators (SO's and JRA's).
    so_model: Model,
    markers: MarkerTable,
    grf: ExternalLoads,
    grf_table: Table,
    /// Columns of the plate data the filter treats, and those the gain scales.
    filtered: Vec<usize>,
    scaled: Vec<usize>,
    spreads: Spreads,
    sources: Vec<Source>,
    /// The IK coordinates of the unperturbed markers (when markers are not sampled).
    nominal_ik: Option<Table>,
    /// Approaches 3 and 4's welds, from the nominal run (when either can run).
    welds: Option<msk_ehfm::trial::Welds>,
    body_weight: f64,
    /// Time spent in each stage over all runs (ns): [`STAGES`].
    stage_ns: [AtomicU64; STAGES.len()],
}

/// The nominal (unsampled) value of everything [`Chain::run_with`] varies.
#[derive(Debug, Clone)]
pub struct Inputs {
    /// Per marker, per axis: a constant offset (m), the soft-tissue artefact.
    pub marker_offsets: Vec<Vector3<f64>>,
    /// Per frame and marker: white noise SD (m) and its stream (`None`: none).
    pub marker_noise: Option<(f64, crate::rng::Stream)>,
    /// Per body: the mass factor before the total is restored.
    pub mass_factors: Vec<f64>,
    /// Per body: the mass-centre shift (m).
    pub com_shifts: Vec<Vector3<f64>>,
    /// Per muscle (model order): the maximum isometric force factor.
    pub force_factors: Vec<f64>,
    /// Per plate (ExternalForce order): the calibration gain.
    pub plate_gains: Vec<f64>,
    /// Low-pass cutoff (Hz).
    pub cutoff: f64,
    /// EHF&M approach.
    pub approach: u8,
    /// BWPCN exponent.
    pub bwpcn_b: f64,
    /// SCSO in place of SO: its q and stability level (`None`: SO).
    pub scso: Option<(f64, f64)>,
}

/// The stages timed by [`Chain::stage_seconds`].
pub const STAGES: [&str; 7] = [
    "IK",
    "plates",
    "cycle and hand loads",
    "welded IK (approaches 3, 4)",
    "SO or SCSO",
    "JRA",
    "curves",
];

/// The joints SCSO stabilizes, about their x and z axes, as
/// `tools/pipeline` runs `SO=msk-scso` (`SCSO_JOINTS`).
pub const SCSO_JOINTS: [&str; 5] = ["L5_S1", "L4_L5", "L3_L4", "L2_L3", "L1_L2"];

/// The box of the fixtures as `msk-ehfm` describes it by default (size,
/// handle height and inset), with its mass.
pub fn box_spec(mass: f64) -> BoxSpec {
    BoxSpec::new(mass, Vector3::new(0.30, 0.25, 0.40), 0.08, 0.17)
}

/// Approach 3's or 4's model and the coordinates from IK on it.
struct Welded {
    /// SO's and JRA's model (approach 3: with the WeldConstraint).
    model: Model,
    /// IK with the box markers on the welded model (8 decimals, as msk-ik writes).
    coordinates: Table,
    /// The frames around the handling phase, where the box is held.
    window: [f64; 2],
}

/// SCSO's muscle forces (msk-scso's force file) at `q` and `level` on
/// every row of [`SCSO_JOINTS`]. A frame whose stability (or equilibrium)
/// cannot be met fails the run, as msk-scso exits 1 without
/// `--allow-infeasible` and as an infeasible SO frame fails it: the
/// least-violating solution solves another problem (at q = 1 on
/// stoop_natural, 260 of 697 frames, the L5/S1 peak 11.2 kN).
fn scso_forces(
    model: &Model,
    loads: msk_mechanics::loads::LoadSet,
    frames: &msk_so::Frames,
    q: f64,
    level: f64,
) -> Result<Table, UncertaintyError> {
    use msk_scso::{Axis, ScsoStatus, StabilitySpec};
    let joints: Vec<String> = SCSO_JOINTS.iter().map(|s| s.to_string()).collect();
    let options = msk_so::SoOptions::default();
    let system = msk_scso::ScsoSystem::new(
        model,
        loads,
        options,
        |paths, n| {
            StabilitySpec::new(
                model,
                paths,
                Some(&joints),
                &[Axis::X, Axis::Z],
                level,
                q,
                n,
            )
        },
        msk_scso::system::DEFAULT_PENALTY,
    )?;
    let mut ws = msk_scso::Workspace::new(&system, options.solver, options.penalty)?;
    let r = msk_scso::run::run_trial(&system, &mut ws, frames)?;
    let failed = r
        .infeasible
        .iter()
        .filter(|f| f.1 != ScsoStatus::Solved)
        .count();
    if failed > 0 {
        return Err(UncertaintyError::Computation(format!(
            "SCSO (q = {q:.3}, level {level:.3} N m): {failed} frame(s) whose stability or equilibrium cannot be met"
        )));
    }
    Ok(r.scso.force)
}

/// Approach 5 as `tools/ehfm` runs it (`A5_FLAGS`): the box coordinates
/// GCV-smoothed and grips within 5, 10 and 5 cm of the handles, since with
/// 1 mm of marker noise the interpolated box accelerations ask for moments
/// no grip within 5 cm balances.
pub fn approach5_options() -> msk_ehfm::approach5::Options {
    let mut o = msk_ehfm::approach5::Options::default();
    o.bounds.delta = Vector3::new(0.05, 0.10, 0.05);
    o.smoothing = msk_signal::gcvspl::FitMode::Gcv;
    o
}

fn roundtrip(
    table: &Table,
    precision: Precision,
    source: &Path,
) -> Result<Table, UncertaintyError> {
    let mut bytes = Vec::new();
    write_storage_to(&mut bytes, table, &WriteOptions { precision })
        .map_err(|e| UncertaintyError::Computation(format!("{}: {e}", source.display())))?;
    let text =
        String::from_utf8(bytes).map_err(|e| UncertaintyError::Computation(e.to_string()))?;
    Ok(parse_storage(&text, source)?)
}

impl Chain {
    /// Read the trial and prepare the runs of the `sources` sampled with `spreads`.
    pub fn new(
        files: TrialFiles,
        spreads: Spreads,
        sources: Vec<Source>,
    ) -> Result<Self, UncertaintyError> {
        let model = msk_model::osim::read(&files.model)?.model;
        let so_model =
            msk_so::load_model(&files.model, std::slice::from_ref(&files.actuators), false)?.model;
        let markers = read_trc(&files.markers)?.to_meters();
        let grf = read_external_loads(&files.grf)?;
        let grf_table = read_storage(&grf.datafile)?;
        let mut filtered = Vec::new();
        let mut scaled = Vec::new();
        for f in &grf.forces {
            let c = f.column_indices(&grf_table)?;
            for cols in [c.force, c.point, c.torque].into_iter().flatten() {
                filtered.extend(cols);
            }
            for cols in [c.force, c.torque].into_iter().flatten() {
                scaled.extend(cols);
            }
        }
        filtered.sort_unstable();
        filtered.dedup();
        let body_weight = model.bodies.iter().map(|b| b.mass).sum::<f64>() * model.gravity.norm();
        let mut chain = Self {
            files,
            model,
            so_model,
            markers,
            grf,
            grf_table,
            filtered,
            scaled,
            spreads,
            sources,
            nominal_ik: None,
            welds: None,
            body_weight,
            stage_ns: Default::default(),
        };
        if !chain.sources.contains(&Source::Markers) {
            let markers = chain.markers.clone();
            chain.nominal_ik = Some(chain.ik(&markers)?);
        }
        let welded = |a: &u8| matches!(a, 3 | 4);
        if welded(&chain.files.approach)
            || chain.sources.contains(&Source::Approach)
                && chain.spreads.approaches.iter().any(welded)
        {
            chain.welds = Some(chain.nominal_welds()?);
        }
        Ok(chain)
    }

    /// Approaches 3 and 4's welds on the nominal run, as `msk-ehfm
    /// approach3 --weld-average` finds them: the weld search (five to six
    /// IK runs of the welded model over handling, `msk_ehfm::weld_frame`)
    /// is made once; every run welds at the same grip.
    fn nominal_welds(&self) -> Result<msk_ehfm::trial::Welds, UncertaintyError> {
        let ik = match &self.nominal_ik {
            Some(t) => t.clone(),
            None => self.ik(&self.markers)?,
        };
        let scratch = tempfile::tempdir()
            .map_err(|e| UncertaintyError::Computation(format!("scratch folder: {e}")))?;
        let ik_path = scratch.path().join("ik.mot");
        write_storage(&ik_path, &ik, &WriteOptions::default())?;
        let cycle = detect_cycle(
            &self.model,
            &self.markers,
            &CycleSettings::default(),
            &self.files.markers,
        )?;
        let loaded = msk_ehfm::trial::Loaded {
            model: self.model.clone(),
            markers: self.markers.clone(),
            cycle,
        };
        Ok(msk_ehfm::trial::welds(
            &loaded,
            &ik_path,
            &box_spec(self.files.box_mass),
            &Hands::default(),
            true,
            [&self.files.model, &self.files.markers],
        )?)
    }

    /// The sources sampled, in stream order.
    pub fn sampled(&self) -> &[Source] {
        &self.sources
    }

    /// The trial's body weight (N): the model's mass times gravity.
    pub fn body_weight(&self) -> f64 {
        self.body_weight
    }

    /// Every input at its nominal value.
    pub fn nominal_inputs(&self) -> Inputs {
        let nm = self.markers.marker_names.len();
        let nb = self.so_model.bodies.len();
        Inputs {
            marker_offsets: vec![Vector3::zeros(); nm],
            marker_noise: None,
            mass_factors: vec![1.0; nb],
            com_shifts: vec![Vector3::zeros(); nb],
            force_factors: vec![1.0; self.so_model.muscles().count()],
            plate_gains: vec![1.0; self.grf.forces.len()],
            cutoff: self.files.lowpass,
            approach: self.files.approach,
            bwpcn_b: self.spreads.bwpcn_b.0,
            scso: None,
        }
    }

    /// The inputs of one run: nominal, with each sampled source drawn from
    /// its own stream.
    pub fn inputs(&self, draw: &Draw) -> Inputs {
        let mut x = self.nominal_inputs();
        let sp = &self.spreads;
        for (k, source) in self.sources.iter().enumerate() {
            let mut s = draw.stream(k);
            match source {
                Source::Markers => {
                    for o in &mut x.marker_offsets {
                        *o = Vector3::new(s.normal(), s.normal(), s.normal()) * sp.marker_sta_m;
                    }
                    if sp.marker_noise_m > 0.0 {
                        x.marker_noise = Some((sp.marker_noise_m, s));
                    }
                }
                Source::Segments => {
                    for (f, c) in x.mass_factors.iter_mut().zip(&mut x.com_shifts) {
                        *f = (1.0 + sp.mass_rel * s.normal()).max(0.1);
                        *c = Vector3::new(s.normal(), s.normal(), s.normal()) * sp.com_m;
                    }
                }
                Source::MaxForce => {
                    for f in &mut x.force_factors {
                        *f = (1.0 + sp.max_force_rel * s.normal()).max(0.1);
                    }
                }
                Source::Plates => {
                    for g in &mut x.plate_gains {
                        *g = 1.0 + sp.plate_rel * s.normal();
                    }
                }
                Source::Cutoff => x.cutoff = s.between(sp.cutoff_hz[0], sp.cutoff_hz[1]),
                Source::Approach => x.approach = sp.approaches[s.index(sp.approaches.len())],
                Source::BodyWeight => {
                    x.bwpcn_b = s.between(sp.bwpcn_b.1[0], sp.bwpcn_b.1[1]);
                }
                Source::Scso => {
                    let [lo, hi] = sp.scso_q;
                    let q = if lo > 0.0 && hi > lo {
                        (s.between(lo.ln(), hi.ln())).exp()
                    } else {
                        s.between(lo, hi)
                    };
                    let level = s.between(sp.scso_level[0], sp.scso_level[1]);
                    x.scso = Some((q, level));
                }
            }
        }
        x
    }

    fn ik(&self, markers: &MarkerTable) -> Result<Table, UncertaintyError> {
        self.solve_ik(&self.model, markers, None)
    }

    /// IK of `markers` on `model` as msk-ik runs it (the model's marker
    /// weights, accuracy 1e-5) over `window`, the coordinates as msk-ik
    /// writes them (8 decimals).
    fn solve_ik(
        &self,
        model: &Model,
        markers: &MarkerTable,
        window: Option<[f64; 2]>,
    ) -> Result<Table, UncertaintyError> {
        let source = self.files.markers.display().to_string();
        let tasks = msk_ik::Tasks::resolve(
            model,
            &markers.marker_names,
            &[],
            None,
            &source,
            "(no task set)",
        )?;
        let mut options = msk_ik::RunOptions::default();
        options.settings.accuracy = 1e-5;
        options.time_range = window;
        let run = msk_ik::run(model, markers, tasks, &options, &source)?;
        roundtrip(
            &run.motion_table(model),
            Precision::Fixed(8),
            &self.files.markers,
        )
    }

    /// Approaches 3 and 4 as `tools/ehfm` runs them (`WELD_FLAGS` =
    /// `--weld-average`): the half boxes welded to the hands of `model` at
    /// the trial's welds (found once, on the nominal run, [`Chain::new`]),
    /// the box at the run's pose at load-on, then IK with every marker, the
    /// box's included, on the welded model over the frames around the
    /// handling phase. The welded model's default pose is the run's own IK
    /// at load-on, so that IK starts warm.
    #[allow(clippy::too_many_arguments)]
    fn welded(
        &self,
        model: &Model,
        markers: &MarkerTable,
        cycle: msk_ehfm::cycle::Cycle,
        ik_path: &Path,
        hands: &Hands,
        constraint: bool,
        handling: [f64; 2],
    ) -> Result<Welded, UncertaintyError> {
        let loaded = msk_ehfm::trial::Loaded {
            model: model.clone(),
            markers: markers.clone(),
            cycle,
        };
        let welds = self.welds.as_ref().ok_or_else(|| {
            UncertaintyError::Computation("approach 3 or 4 drawn without the trial's welds".into())
        })?;
        let w = msk_ehfm::trial::welded_models_with_welds(
            &loaded,
            ik_path,
            &box_spec(self.files.box_mass),
            hands,
            constraint,
            welds,
            [&self.files.model, &self.files.markers],
        )?;
        let t = &markers.time;
        let (Some(&first), Some(&last)) = (t.first(), t.last()) else {
            return Err(UncertaintyError::Input(format!(
                "{}: no frames",
                self.files.markers.display()
            )));
        };
        let lo = t.iter().rev().find(|&&v| v <= handling[0]).copied();
        let hi = t.iter().find(|&&v| v >= handling[1]).copied();
        let window = [
            lo.unwrap_or(first).max(self.files.time[0]),
            hi.unwrap_or(last).min(self.files.time[1]),
        ];
        let coordinates = self.solve_ik(&w.ik, markers, Some(window))?;
        let model = match w.so {
            Some(m) => m,
            None => w.ik,
        };
        Ok(Welded {
            model,
            coordinates,
            window,
        })
    }

    /// The SO/JRA model with the sampled masses, mass centres and forces.
    fn perturbed_model(&self, x: &Inputs) -> Model {
        let mut m = self.so_model.clone();
        let total: f64 = m.bodies.iter().map(|b| b.mass).sum();
        let scaled: f64 = m
            .bodies
            .iter()
            .zip(&x.mass_factors)
            .map(|(b, f)| b.mass * f)
            .sum();
        if scaled > 0.0 && x.mass_factors.iter().any(|&f| f != 1.0) {
            let keep = total / scaled;
            for (b, f) in m.bodies.iter_mut().zip(&x.mass_factors) {
                let ratio = f * keep;
                b.mass *= ratio;
                // Radii of gyration kept: inertia scales with the mass.
                b.inertia.iter_mut().for_each(|i| *i *= ratio);
            }
        }
        for (b, c) in m.bodies.iter_mut().zip(&x.com_shifts) {
            if b.mass > 0.0 {
                b.mass_center += c;
            }
        }
        let mut factors = x.force_factors.iter();
        for f in &mut m.forces {
            if let ForceKind::Muscle(muscle) = &mut f.kind {
                if let Some(k) = factors.next() {
                    muscle.max_isometric_force *= k;
                }
            }
        }
        m
    }

    /// One run of the chain: the curves (point-major, [`CURVES`]) and the
    /// scalars ([`SCALARS`]).
    pub fn run_with(
        &self,
        x: Inputs,
        curves: &mut [f64],
        scalars: &mut [f64],
    ) -> Result<(), UncertaintyError> {
        let scratch = tempfile::tempdir()
            .map_err(|e| UncertaintyError::Computation(format!("scratch folder: {e}")))?;
        let dir = scratch.path();
        let mut clock = Instant::now();
        // 1. Markers and IK.
        let sampled_markers = self.sources.contains(&Source::Markers);
        let markers = if sampled_markers {
            let mut m = self.markers.clone();
            let nm = m.marker_names.len();
            let mut noise = x.marker_noise.clone();
            let on_skin: Vec<bool> = m
                .marker_names
                .iter()
                .map(|n| !n.starts_with(BOX_MARKER_PREFIX))
                .collect();
            for (i, p) in m.positions.iter_mut().enumerate() {
                if !on_skin[i % nm] || !p.iter().all(|v| v.is_finite()) {
                    continue;
                }
                let o = x.marker_offsets[i % nm];
                let n = match &mut noise {
                    Some((sd, s)) => Vector3::new(s.normal(), s.normal(), s.normal()) * *sd,
                    None => Vector3::zeros(),
                };
                for a in 0..3 {
                    p[a] += o[a] + n[a];
                }
            }
            m
        } else {
            self.markers.clone()
        };
        let ik = match &self.nominal_ik {
            Some(t) => t.clone(),
            None => self.ik(&markers)?,
        };
        let ik_path = dir.join("ik.mot");
        write_storage(&ik_path, &ik, &WriteOptions::default())?;
        self.lap(0, &mut clock);
        // 2. Plates: gain, low-pass.
        let mut plates = self.grf_table.clone();
        let width = plates.ncols();
        for (f, &g) in self.grf.forces.iter().zip(&x.plate_gains) {
            if g == 1.0 {
                continue;
            }
            let c = f.column_indices(&plates)?;
            for cols in [c.force, c.torque].into_iter().flatten() {
                for j in cols {
                    for i in 0..plates.nrows() {
                        plates.data[i * width + j] *= g;
                    }
                }
            }
        }
        debug_assert!(self.scaled.iter().all(|&j| j < width));
        let filtered = msk_id::filter_loads::lowpass_columns(
            &plates,
            &self.filtered,
            x.cutoff,
            &self.grf.datafile,
        )?;
        let grf_mot = dir.join("grf_lowpass.mot");
        let grf_xml = dir.join("grf_lowpass.xml");
        write_storage(
            &grf_mot,
            &filtered,
            &WriteOptions {
                precision: Precision::RoundTrip,
            },
        )?;
        let mut grf = self.grf.clone();
        grf.datafile = grf_mot.clone();
        write_external_loads(&grf_xml, &grf)?;
        self.lap(1, &mut clock);
        // 3. Cycle and hand loads.
        let settings = CycleSettings::default();
        let cycle = detect_cycle(&self.model, &markers, &settings, &self.files.markers)?;
        let handling = parse_handling(&cycle.phases_text(), &self.files.markers)?;
        let hands = Hands::default();
        let loads_xml = dir.join("external_loads.xml");
        let loads_mot = dir.join("external_loads.mot");
        let mut model = self.perturbed_model(&x);
        // What SO and JRA read: coordinates (and their file), loads, window.
        let mut coords = ik;
        let mut coords_path = ik_path;
        let mut loads_path = loads_xml.clone();
        let mut time = self.files.time;
        match x.approach {
            1 => {
                let h = msk_ehfm::approach1::hand_loads(
                    &self.model,
                    &markers,
                    &cycle,
                    self.files.box_mass,
                    &hands,
                    &self.files.model,
                    &self.files.markers,
                )?;
                msk_ehfm::loads::write_merged(&h, Some(&grf_xml), &loads_xml, &loads_mot)?;
            }
            2 => {
                model = msk_ehfm::approach2::add_box_mass(
                    &model,
                    self.files.box_mass,
                    &hands,
                    &self.files.model,
                )?;
                let empty = msk_ehfm::loads::HandLoads {
                    time: Vec::new(),
                    hands: Vec::new(),
                };
                msk_ehfm::loads::write_merged(&empty, Some(&grf_xml), &loads_xml, &loads_mot)?;
            }
            3 | 4 => {
                self.lap(2, &mut clock);
                let welded = self.welded(
                    &model,
                    &markers,
                    cycle,
                    &coords_path,
                    &hands,
                    x.approach == 3,
                    handling,
                )?;
                model = welded.model;
                coords = welded.coordinates;
                coords_path = dir.join("ik_welded.mot");
                write_storage(&coords_path, &coords, &WriteOptions::default())?;
                loads_path = grf_xml.clone();
                time = welded.window;
                self.lap(3, &mut clock);
            }
            5 => {
                let r = msk_ehfm::approach5::run_approach5(
                    &box_spec(self.files.box_mass),
                    self.model.gravity,
                    &markers,
                    cycle.handling(),
                    &approach5_options(),
                    &self.files.markers,
                )?;
                let h = r.hand_loads([&hands.bodies[0], &hands.bodies[1]]);
                msk_ehfm::loads::write_merged(&h, Some(&grf_xml), &loads_xml, &loads_mot)?;
            }
            a => {
                return Err(UncertaintyError::Input(format!(
                    "EHF&M approach {a}: expected 1 to 5"
                )))
            }
        }
        self.lap(2, &mut clock);
        // 4. SO, or SCSO with the sampled q and stability level.
        let states = CoordinateOptions {
            lowpass: Some(x.cutoff),
            time_range: Some(time),
            step_interval: self.files.step,
            ..CoordinateOptions::default()
        };
        let frames = frames(&model, &coords, &coords_path, &states)?;
        let window = frames
            .time
            .first()
            .zip(frames.time.last())
            .map(|(&a, &b)| [a, b]);
        let loads = msk_so::read_loads(&model, Some(&loads_path), window)?;
        let force = match x.scso {
            None => {
                let so = msk_so::ModelSo::new(&model, loads, msk_so::SoOptions::default())?;
                let result = so.run(&frames)?;
                let infeasible = result.infeasible().count();
                if infeasible > 0 {
                    return Err(UncertaintyError::Computation(format!(
                        "SO: {infeasible} infeasible frame(s)"
                    )));
                }
                so.tables(&result)?.force
            }
            Some((q, level)) => scso_forces(&model, loads, &frames, q, level)?,
        };
        let forces_path = dir.join("so_StaticOptimization_force.sto");
        write_storage(&forces_path, &force, &WriteOptions::default())?;
        self.lap(4, &mut clock);
        // 5. JRA.
        let mut decompose = Vec::new();
        for j in JOINTS {
            decompose.push(Decompose::parse(&model, j)?);
        }
        let jra = msk_jra::tool::run(
            &model,
            &JraInputs {
                kinematics: KinematicInput::Coordinates(coords_path),
                forces: Some(forces_path),
                external_loads: Some(loads_path),
                joints: JOINTS.iter().map(|s| s.to_string()).collect(),
                on: vec!["child".into()],
                frames: vec!["child".into()],
                accelerations: Accelerations::Kinematics,
                time_range: Some(time),
                lowpass: Some(x.cutoff),
                step_interval: self.files.step,
                output: OutputOptions {
                    resultant: true,
                    decompose,
                },
            },
        )?;
        let table = roundtrip(&jra.table, Precision::Fixed(8), &self.files.markers)?;
        self.lap(5, &mut clock);
        // 6. Time normalization, peaks, BWPCN.
        for (c, label) in CURVES.iter().enumerate() {
            let j = table
                .column_index(label)
                .ok_or_else(|| UncertaintyError::Computation(format!("JRA: no column {label}")))?;
            let y: Vec<f64> = table.column(j).collect();
            let v = msk_normalize::timenorm::resample(
                &table.time,
                &y,
                handling[0],
                handling[1],
                POINTS,
            )?;
            for (p, value) in v.into_iter().enumerate() {
                curves[p * CURVES.len() + c] = value;
            }
        }
        let cv: &[f64] = curves;
        let curve = |c: usize| (0..POINTS).map(move |p| cv[p * CURVES.len() + c]);
        let max = |c: usize| curve(c).fold(f64::NEG_INFINITY, f64::max);
        let max_abs = |c: usize| curve(c).map(f64::abs).fold(0.0, f64::max);
        let peaks = [max(0), max(3), max(5), max_abs(1), max_abs(4), max_abs(6)];
        scalars[..6].copy_from_slice(&peaks);
        scalars[6] =
            msk_normalize::bodyweight::bwpcn(&[scalars[0]], &[self.body_weight], x.bwpcn_b)?[0];
        self.lap(6, &mut clock);
        Ok(())
    }

    fn lap(&self, stage: usize, clock: &mut Instant) {
        let now = Instant::now();
        let ns = now.duration_since(*clock).as_nanos() as u64;
        self.stage_ns[stage].fetch_add(ns, Ordering::Relaxed);
        *clock = now;
    }

    /// Seconds spent in each stage so far, summed over runs and threads
    /// ([`STAGES`]).
    pub fn stage_seconds(&self) -> [(&'static str, f64); STAGES.len()] {
        std::array::from_fn(|i| {
            (
                STAGES[i],
                self.stage_ns[i].load(Ordering::Relaxed) as f64 * 1e-9,
            )
        })
    }

    /// The run with every input nominal: the pipeline's curves.
    pub fn nominal(&self) -> Result<(Vec<f64>, Vec<f64>), UncertaintyError> {
        let mut curves = vec![0.0; POINTS * CURVES.len()];
        let mut scalars = vec![0.0; SCALARS.len()];
        self.run_with(self.nominal_inputs(), &mut curves, &mut scalars)?;
        Ok((curves, scalars))
    }
}

impl Sampled for Chain {
    type Error = UncertaintyError;
    fn sources(&self) -> Vec<String> {
        self.sources.iter().map(|s| s.name().to_string()).collect()
    }
    fn curves(&self) -> Vec<String> {
        CURVES.iter().map(|s| s.to_string()).collect()
    }
    fn points(&self) -> usize {
        POINTS
    }
    fn scalars(&self) -> Vec<String> {
        SCALARS.iter().map(|s| s.to_string()).collect()
    }
    fn run(&self, draw: &Draw, curves: &mut [f64], scalars: &mut [f64]) -> Result<(), Self::Error> {
        self.run_with(self.inputs(draw), curves, scalars)
    }
}
