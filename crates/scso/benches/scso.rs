//! Acceptance 6: the cost of SCSO over SO per frame, in one run, on
//! - gait2392 (opensim-models gait2392_so_jra setup: its walk every 10th
//!   frame, 92 muscles and the weak residuals), hips x and z, q = 15;
//! - the 520-muscle cyclist (spine-models fatls_cyclist) with reserves on
//!   the coordinates no muscle crosses, over msk-so's bench frames (16
//!   consecutive frames near the default pose), all lumbar joints (L5/S1
//!   to T12/L1) x and z, q = 5;
//! - the cyclist as earlier sessions benched it (no reserves, 16 static
//!   postures far apart: every frame is the least-violating problem for
//!   SO and SCSO alike), timed pass only.
//!
//! `so` is msk-so's frame (ModelSo::solve_frame: kinematics, inverse
//! dynamics, moment arms, solve, warm-started from the previous frame);
//! `scso` is msk-scso's (the same SO frame, the stability rows, and the
//! SCSO solve unless SO's solution already meets every row);
//! `scso_alone` skips SO's reference solve (`Workspace::so_reference`
//! off: SCSO alone, as the thesis timed it). Besides criterion's figures,
//! the timed passes print per-frame times and ratios (target at most 1.5;
//! never asserted): whole trials as the CLIs run them on one thread
//! (ModelSo::run against run_trial), and frame by frame with SCSO's parts
//! (`Workspace::profile`) for each warm start of the SCSO solve.
//! `SCSO_BENCH_ONLY=gait2392,cyclist,static` restricts the run to those
//! cases; `SCSO_BENCH_PROFILE=1` runs criterion's `so` and `scso_alone`
//! alone (no timed passes), for a profiler.

use std::time::Instant;

use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../../so/benches/support/frames.rs"]
mod frames;
use frames::default_frames;
use msk_mechanics::loads::LoadSet;
use msk_model::coupling::Coupling;
use msk_model::model::Model;
use msk_scso::geometry::Axis;
use msk_scso::system::DEFAULT_PENALTY;
use msk_scso::{PartTimes, ScsoSystem, StabilitySpec, WarmStart, Workspace};
use msk_so::{FrameOutcome, Frames, ModelSo, SoOptions};
use msk_test_support::reference::reference_file;

struct Case {
    label: &'static str,
    model: Model,
    loads: LoadSet,
    frames: Frames,
    options: SoOptions,
    joints: Vec<String>,
    q: f64,
    /// Also measured by criterion (the timed pass always runs).
    criterion: bool,
}

fn gait2392() -> Option<Case> {
    let dir = reference_file("bench_scso_gait2392", "opensim-models/gait2392_so_jra")?;
    let setup = dir.join("setup_static_optimization.xml");
    let out = std::env::temp_dir();
    let c = msk_so::cli::config(&msk_so::cli::Args::for_setup(&setup, &out)).ok()?;
    let model = msk_so::load_model(&c.model, &c.actuators, c.replace_force_set)
        .ok()?
        .model;
    let table = msk_formats::read_storage(&c.coordinates).ok()?;
    let frames = msk_so::frames(&model, &table, &c.coordinates, &c.states).ok()?;
    let loads = msk_so::read_loads(&model, c.external_loads.as_deref(), None).ok()?;
    Some(Case {
        label: "gait2392 hips",
        model,
        loads,
        frames,
        options: c.options,
        joints: vec!["hip_r".into(), "hip_l".into()],
        q: 15.0,
        criterion: true,
    })
}

/// The cyclist's lumbar joints, L5/S1 to T12/L1.
const LUMBAR: [&str; 6] = [
    "L5_S1_IVDjnt",
    "L4_L5_IVDjnt",
    "L3_L4_IVDjnt",
    "L2_L3_IVDjnt",
    "L1_L2_IVDjnt",
    "T12_L1_IVDjnt",
];

fn cyclist_model() -> Option<Model> {
    let path = reference_file(
        "bench_scso_cyclist",
        "spine-models/fatls_cyclist/cyclistFullBodyMuscle.osim",
    )?;
    Some(msk_model::osim::read(&path).ok()?.model)
}

/// The cyclist with reserves over 16 consecutive frames (SO feasible).
fn cyclist() -> Option<Case> {
    let mut model = cyclist_model()?;
    msk_so::add_uncrossed_reserves(&mut model, 100.0).ok()?;
    frames::add_weak_reserves(&mut model, 1.0);
    let frames = default_frames(&model);
    Some(Case {
        label: "cyclist lumbar",
        model,
        loads: LoadSet::default(),
        frames,
        options: SoOptions::default(),
        joints: LUMBAR.iter().map(|s| s.to_string()).collect(),
        q: 5.0,
        criterion: true,
    })
}

/// The cyclist as earlier sessions benched it: no reserves, 16 static
/// postures far apart. No activations balance the floating pelvis, so SO
/// and SCSO both solve the least-violating problem every frame (timed
/// pass only).
fn cyclist_static() -> Option<Case> {
    let model = cyclist_model()?;
    let coupling = Coupling::new(&model).ok()?;
    let n = model.coordinates.len();
    let mut frames = Frames {
        time: Vec::new(),
        n,
        q: Vec::new(),
        qdot: Vec::new(),
        qddot: Vec::new(),
    };
    for i in 0..16 {
        let mut q: Vec<f64> = model
            .coordinates
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let [lo, hi] = c.range;
                let s = 0.05 * (hi - lo) * (0.9 * i as f64 + 0.5 * k as f64).sin();
                (c.default_value + s).clamp(lo, hi)
            })
            .collect();
        coupling.apply_positions(&mut q);
        frames.time.push(i as f64);
        frames.q.extend(q);
    }
    frames.qdot = vec![0.0; frames.q.len()];
    frames.qddot = vec![0.0; frames.q.len()];
    Some(Case {
        label: "cyclist lumbar, static postures without reserves",
        model,
        loads: LoadSet::default(),
        frames,
        // Static postures: no fibre velocity to invert; F_opt = F0.
        options: SoOptions {
            physiology: false,
            ..Default::default()
        },
        joints: LUMBAR.iter().map(|s| s.to_string()).collect(),
        q: 5.0,
        criterion: false,
    })
}

/// msk-so's frame `f` of `case` (warm from the previous one).
fn so_frame(
    so: &ModelSo<'_>,
    case: &Case,
    ws: &mut msk_so::SoWorkspace,
    out: &mut FrameOutcome,
    f: usize,
) {
    let (q, qd, qdd) = case.frames.state(f);
    so.solve_frame(ws, case.frames.time[f], q, qd, qdd, out)
        .expect("SO frame");
}

/// msk-scso's frame `f` of `case`.
fn scso_frame(system: &ScsoSystem<'_>, case: &Case, ws: &mut Workspace, f: usize) {
    let (q, qd, qdd) = case.frames.state(f);
    ws.fill(system, case.frames.time[f], q, qd, qdd)
        .expect("SCSO fill");
    ws.solve(system).expect("SCSO solve");
}

/// Mean time per frame of `f` over `nf` frames: three passes after a
/// warm-up pass.
fn time(nf: usize, f: &mut dyn FnMut(usize)) -> f64 {
    (0..nf).for_each(&mut *f);
    let t0 = Instant::now();
    for _ in 0..3 {
        (0..nf).for_each(&mut *f);
    }
    t0.elapsed().as_secs_f64() / (3 * nf) as f64
}

/// The timed passes: SO, whole trials as the CLIs run them, and SCSO
/// frame by frame with its parts for each solver and warm start.
fn timed_passes(
    case: &Case,
    so: &ModelSo<'_>,
    system: &ScsoSystem<'_>,
    so_ws: &mut msk_so::SoWorkspace,
    out: &mut FrameOutcome,
    ws: &mut Workspace,
) {
    let nf = case.frames.len();
    let mut so_iterations = 0;
    let t_so = time(nf, &mut |f| {
        so_frame(so, case, so_ws, out, f);
        so_iterations += out.iterations;
    });
    let t_so_fill = time(nf, &mut |f| {
        let (q, qd, qdd) = case.frames.state(f);
        so.fill(so_ws, case.frames.time[f], q, qd, qdd)
            .expect("SO fill");
    });
    println!(
        "{} ({} frames, {} actuators, {} stability rows): SO {:.3} ms/frame \
         (fill {:.3}, solve {:.3}; {:.1} solver iterations per frame)",
        case.label,
        nf,
        so.actuators.len(),
        system.spec.rows.len(),
        1e3 * t_so,
        1e3 * t_so_fill,
        1e3 * (t_so - t_so_fill),
        so_iterations as f64 / (4 * nf) as f64
    );
    // Whole trials the way the CLIs run them, on one thread: msk-so's
    // ModelSo::run (chunks of 16 frames, each warm-started from the one
    // before) and msk-scso's run_trial (the same chunks; SO's reference,
    // then SCSO warm-started from it), tables included.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let trials = |f: &mut dyn FnMut()| {
        f();
        let t0 = Instant::now();
        for _ in 0..3 {
            f();
        }
        t0.elapsed().as_secs_f64() / (3 * nf) as f64
    };
    let t_so_run = trials(&mut || {
        pool.install(|| so.run(&case.frames)).expect("SO run");
    });
    let cli = |ws: &mut Workspace, so_reference: bool| {
        ws.so_reference = so_reference;
        trials(&mut || {
            msk_scso::run::run_trial(system, ws, &case.frames).expect("SCSO run");
        })
    };
    let (t_cli, t_cli_alone) = (cli(ws, true), cli(ws, false));
    println!(
        "  as the CLIs run a trial (one thread): SO {:.3} ms/frame, SCSO {:.3} (ratio {:.2}), \
         SCSO alone {:.3} (ratio {:.2})",
        1e3 * t_so_run,
        1e3 * t_cli,
        t_cli / t_so_run,
        1e3 * t_cli_alone,
        t_cli_alone / t_so_run
    );
    for (active, so_reference, warm) in [
        (false, true, WarmStart::So),
        (false, true, WarmStart::Previous),
        (false, false, WarmStart::Previous),
        (true, true, WarmStart::So),
        (true, true, WarmStart::Previous),
        (true, false, WarmStart::Previous),
    ] {
        ws.use_active_set = active;
        ws.profile = true;
        ws.so_reference = so_reference;
        ws.warm_start = warm;
        ws.times = PartTimes::default();
        ws.reset();
        let clarabel = ws.clarabel_solves;
        let (fallbacks, outer, rays) = (ws.active_fallbacks, ws.active_solves, ws.ray_proofs);
        let (mut solved, mut reused, mut iterations) = (0, 0, 0);
        let mut infeasible = (0, 0.0);
        let t = time(nf, &mut |f| {
            let t0 = Instant::now();
            scso_frame(system, case, ws, f);
            if ws.status != msk_scso::ScsoStatus::Solved {
                infeasible.0 += 1;
                infeasible.1 += t0.elapsed().as_secs_f64();
            }
            iterations += ws.scso.iterations;
            if ws.scso.iterations > 0 {
                solved += 1;
            } else {
                reused += 1;
            }
        });
        let p = &ws.times;
        let ms = |x: f64| 1e3 * x / p.frames.max(1) as f64;
        println!(
            "  SCSO {}{}, warm start {warm:?}: {:.3} ms/frame, ratio {:.2}; parts (ms/frame): \
             SO fill {:.3}, geometry {:.3}, EW {:.3}, SO solve {:.3}, SCSO solve {:.3}; \
             over 4 passes: {solved} solved, {reused} SO reused, {} stability-infeasible at \
             {:.3} ms/frame, {:.1} iterations per solved frame, clarabel on {} frames, \
             dual: {:.2} solves per frame, {} infeasible frames proven by an earlier ray, interior point on {} frames",
            if so_reference {
                "with SO's reference solve"
            } else {
                "alone"
            },
            if active {
                " (bounded dual)"
            } else {
                " (relaxed interior point)"
            },
            1e3 * t,
            t / t_so,
            ms(p.so_fill),
            ms(p.geometry),
            ms(p.external_work),
            ms(p.so_solve),
            ms(p.scso_solve),
            infeasible.0,
            1e3 * infeasible.1 / infeasible.0.max(1) as f64,
            iterations as f64 / solved.max(1) as f64,
            ws.clarabel_solves - clarabel,
            (ws.active_solves - outer) as f64 / (4 * nf) as f64,
            ws.ray_proofs - rays,
            ws.active_fallbacks - fallbacks,
        );
    }
    ws.profile = false;
    ws.use_active_set = true;
    ws.so_reference = true;
    ws.warm_start = WarmStart::default();
}

fn bench_case(c: &mut Criterion, case: &Case) {
    let so = ModelSo::new(&case.model, case.loads.clone(), case.options).expect("ModelSo");
    let system = ScsoSystem::new(
        &case.model,
        case.loads.clone(),
        case.options,
        |paths, n| {
            StabilitySpec::new(
                &case.model,
                paths,
                Some(&case.joints),
                &[Axis::X, Axis::Z],
                0.0,
                case.q,
                n,
            )
        },
        DEFAULT_PENALTY,
    )
    .expect("ScsoSystem");
    let mut so_ws = so.workspace().expect("workspace");
    let mut out = FrameOutcome::new(so.system().problem());
    let mut ws =
        Workspace::new(&system, case.options.solver, case.options.penalty).expect("workspace");
    let nf = case.frames.len();
    // `SCSO_BENCH_PROFILE=1`: criterion's `so` and `scso_alone` alone,
    // for a profiler.
    let profile = std::env::var_os("SCSO_BENCH_PROFILE").is_some();
    if !profile {
        timed_passes(case, &so, &system, &mut so_ws, &mut out, &mut ws);
    }
    if !case.criterion {
        return;
    }
    let mut g = c.benchmark_group(case.label);
    g.sample_size(10)
        .measurement_time(std::time::Duration::from_secs(3));
    let mut k = 0;
    g.bench_function("so", |b| {
        b.iter(|| {
            so_frame(&so, case, &mut so_ws, &mut out, k % nf);
            k += 1;
        })
    });
    if !profile {
        let mut k = 0;
        g.bench_function("scso", |b| {
            b.iter(|| {
                scso_frame(&system, case, &mut ws, k % nf);
                k += 1;
            })
        });
    }
    ws.so_reference = false;
    ws.warm_start = WarmStart::Previous;
    let mut k = 0;
    g.bench_function("scso_alone", |b| {
        b.iter(|| {
            scso_frame(&system, case, &mut ws, k % nf);
            k += 1;
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    // `SCSO_BENCH_ONLY=gait2392,cyclist,static` keeps the named cases only
    // (quicker while iterating on one of them).
    let only = std::env::var("SCSO_BENCH_ONLY").ok();
    let keep = |name: &str| {
        only.as_ref()
            .is_none_or(|o| o.split(',').any(|k| k == name))
    };
    type MakeCase = fn() -> Option<Case>;
    let cases: [(&str, MakeCase); 3] = [
        ("gait2392", gait2392),
        ("cyclist", cyclist),
        ("static", cyclist_static),
    ];
    for case in cases
        .iter()
        .filter(|(name, _)| keep(name))
        .filter_map(|(_, make)| make())
    {
        bench_case(c, &case);
    }
}

criterion_group!(scso, benches);
criterion_main!(scso);
