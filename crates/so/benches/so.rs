//! Per-frame static-optimization solve time on synthetic problems shaped
//! like the project's models: clarabel vs the structured interior point.
//!
//! - `cyclist`: 520 muscles spanning 3-30 of 117 coordinates (spine
//!   muscles cross many joints), plus 30 reserves;
//! - `gait2392`: 92 muscles spanning 1-6 of 30 coordinates, plus 30
//!   reserves (the gait2392_so_jra residual set);
//! - `scaling`: 100-800 muscles on 117 coordinates.
//!
//! `real_models` prints a table per model (CPU milliseconds per frame:
//! fill = kinematics, inverse dynamics, paths, moment arms; solve with the
//! default solver (the dual active set for these problems) warm-started
//! frame to frame as `ModelSo::run` does and cold, with the structured
//! interior point, its dense factorization as the baseline, and clarabel;
//! frames that needed the least-violating fallback; frames the dual
//! solver alone, warm, does not converge on, the stalls the frame solver
//! hands to the interior point) and the closed-chain / open-chain ratio
//! of the lifting fixture.
//! `SO_BENCH_ONLY=cyclist,gait2392` restricts the table to those rows.
//!
//! Each iteration solves the next of 16 frames (values perturbed by a few
//! percent, as between consecutive frames of a trial); the pattern and the
//! workspaces are set up once, as the CLI does.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

#[path = "support/frames.rs"]
mod frames;
use frames::default_frames;
use msk_so::{
    FrameData, FrameOutcome, FrameSolver, FrameStatus, SoSystem, SoSystemBuilder, SolverChoice,
};

struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

fn synthetic(
    muscles: usize,
    rows: usize,
    span: (usize, usize),
    reserves: usize,
    seed: u64,
) -> (SoSystem, Vec<FrameData>) {
    let mut rng = Rng(seed);
    let names: Vec<String> = (0..rows).map(|r| format!("q{r}")).collect();
    let mut sb = SoSystemBuilder::new(&names, 2.0);
    for i in 0..muscles {
        let len = span.0 + (rng.uniform() * (span.1 - span.0 + 1) as f64) as usize;
        let start = (rng.uniform() * (rows - len.min(rows) + 1) as f64) as usize;
        let r: Vec<usize> = (start..(start + len).min(rows)).collect();
        sb.add_actuator(&format!("m{i}"), [0.0, 1.0], 1.0, &r)
            .unwrap();
    }
    for k in 0..reserves {
        sb.add_actuator(
            &format!("reserve{k}"),
            [f64::NEG_INFINITY, f64::INFINITY],
            1.0,
            &[(k * 7) % rows],
        )
        .unwrap();
    }
    let sys = sb.build().unwrap();
    let n = sys.n_actuators();
    let arms: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            sys.actuator_rows(i)
                .iter()
                .map(|_| rng.range(0.01, 0.06) * if rng.uniform() < 0.5 { -1.0 } else { 1.0 })
                .collect()
        })
        .collect();
    let f0: Vec<f64> = (0..n)
        .map(|i| {
            if i < muscles {
                rng.range(100.0, 2000.0)
            } else {
                1.0
            }
        })
        .collect();
    let x0: Vec<f64> = (0..n)
        .map(|i| {
            if i < muscles {
                rng.range(0.0, 0.3)
            } else {
                rng.range(-2.0, 2.0)
            }
        })
        .collect();
    let frames = (0..16)
        .map(|_| {
            let mut f = sys.problem().frame();
            for i in 0..n {
                let a: Vec<f64> = arms[i].iter().map(|r| r * rng.range(0.97, 1.03)).collect();
                let arms_f = a.iter().map(|r| r * f0[i] * x0[i]);
                for (&row, t) in sys.actuator_rows(i).iter().zip(arms_f) {
                    f.b[row] += t;
                }
                sys.set_actuator(&mut f, i, &a, f0[i]);
            }
            f
        })
        .collect();
    (sys, frames)
}

fn run(c: &mut Criterion, group: &str, label: &str, sys: &SoSystem, frames: &[FrameData]) {
    let mut g = c.benchmark_group(group);
    g.sample_size(20)
        .measurement_time(std::time::Duration::from_secs(4));
    for (name, choice) in [
        ("clarabel", SolverChoice::Clarabel),
        ("dual", SolverChoice::Dual),
        ("structured", SolverChoice::Structured),
        ("structured_dense", SolverChoice::StructuredDense),
    ] {
        let mut fs = FrameSolver::new(sys.problem(), choice, 1e6).unwrap();
        let mut out = FrameOutcome::new(sys.problem());
        for f in frames {
            fs.solve(f, &mut out).unwrap();
            assert_eq!(out.status, FrameStatus::Solved);
        }
        let mut k = 0;
        g.bench_function(BenchmarkId::new(name, label), |b| {
            b.iter(|| {
                k = (k + 1) % frames.len();
                fs.solve(&frames[k], &mut out).unwrap();
            })
        });
        eprintln!(
            "{group}/{name}/{label}: {} iterations, residual {:.1e}",
            out.iterations, out.residual
        );
    }
    g.finish();
}

fn models(c: &mut Criterion) {
    let (s, f) = synthetic(520, 117, (3, 30), 30, 1);
    run(c, "so_frame", "cyclist_520x117", &s, &f);
    let (s, f) = synthetic(92, 30, (1, 6), 30, 2);
    run(c, "so_frame", "gait2392_92x30", &s, &f);
}

fn scaling(c: &mut Criterion) {
    for m in [100, 200, 400, 800] {
        let (s, f) = synthetic(m, 117, (3, 30), 30, 3 + m as u64);
        run(c, "so_scaling", &format!("{m}x117"), &s, &f);
    }
}

/// Per-frame SO of real models: kinematics, inverse dynamics, muscle
/// paths and moment arms, optimal forces, and the solve, single-threaded.
fn real_models(c: &mut Criterion) {
    use msk_test_support::reference::reference_file;
    use std::path::PathBuf;
    let mut cases: Vec<(&str, msk_model::Model, msk_so::Frames, Option<PathBuf>)> = Vec::new();
    let trial = |model: &msk_model::Model, mot: &std::path::Path, range: [f64; 2]| {
        let table = msk_formats::read_storage(mot).expect("motion");
        let opts = msk_so::StateOptions {
            time_range: Some(range),
            ..Default::default()
        };
        msk_so::frames(model, &table, mot, &opts).expect("frames")
    };
    if let Some(d) = reference_file("bench_arm26", "opensim-core/staticopt_arm26") {
        let m = msk_model::osim::read(&d.join("arm26.osim"))
            .expect("arm26")
            .model;
        let f = trial(&m, &d.join("arm26_InverseKinematics.mot"), [0.25, 0.75]);
        cases.push(("arm26", m, f, None));
    }
    if let Some(d) = reference_file("bench_gait10dof", "opensim-core/staticopt_gait10dof_spring") {
        let m = msk_so::load_model(
            &d.join("subject01_adjusted_spring.osim"),
            &[d.join("gait10dof_Actuators_weak.xml")],
            false,
        )
        .expect("gait10dof")
        .model;
        let f = trial(&m, &d.join("walk_subject01_Kinematics_q.sto"), [0.5, 0.6]);
        cases.push(("gait10dof18musc", m, f, Some(d.join("externalForces.xml"))));
    }
    if let Some(d) = reference_file("bench_gait2392", "opensim-models/gait2392_so_jra") {
        let m = msk_so::load_model(
            &d.join("subject01_simbody_adjusted.osim"),
            &[d.join("gait2392_SO_weak_Residual_Actuators.xml")],
            false,
        )
        .expect("gait2392")
        .model;
        let f = trial(&m, &d.join("subject01_walk1_Kinematics.sto"), [0.6, 0.7]);
        cases.push(("gait2392", m, f, None));
    }
    for (name, rel) in [
        ("cyclist", "spine-models/fatls_cyclist"),
        ("lfb_pose2sim", "spine-models/lfb_pose2sim"),
    ] {
        if let Some(d) = reference_file(&format!("bench_{name}"), rel) {
            let file = if name == "cyclist" {
                "cyclistFullBodyMuscle.osim"
            } else {
                "Model_Pose2Sim_muscles_flex.osim"
            };
            let mut m = msk_model::osim::read(&d.join(file)).expect(name).model;
            msk_so::add_uncrossed_reserves(&mut m, 100.0).expect("reserves");
            frames::add_weak_reserves(&mut m, 1.0);
            let f = default_frames(&m);
            if name == "cyclist" {
                // Both hands on one handlebar: a WeldConstraint between the
                // hands (its six reaction components free), for the
                // closed/open cost ratio at 520 muscles. Timing only: the
                // default pose does not bring the hand frames together.
                let mut closed = m.clone();
                let frame = |body: &str| {
                    let b = closed
                        .bodies
                        .iter()
                        .position(|x| x.name == body)
                        .expect("hand body");
                    msk_model::model::BodyFrame {
                        name: body.into(),
                        body: b,
                        translation: nalgebra::Vector3::zeros(),
                        orientation: nalgebra::Vector3::zeros(),
                    }
                };
                let (frame1, frame2) = (frame("hand_r"), frame("hand_l"));
                closed.constraints.push(msk_model::model::Constraint::Weld {
                    name: "handlebar".into(),
                    enforced: true,
                    frame1,
                    frame2,
                });
                cases.push(("cyclist", m, f.clone(), None));
                cases.push(("cyclist_closed", closed, f, None));
            } else {
                cases.push((name, m, f, None));
            }
        }
    }
    // Closed chain (acceptance 5): the lifting fixture with and without
    // its weld, coordinate actuators on every coordinate.
    let lift_frames = |m: &msk_model::Model| {
        let n = m.coordinates.len();
        let mut f = msk_so::Frames {
            time: Vec::new(),
            n,
            q: Vec::new(),
            qdot: Vec::new(),
            qddot: Vec::new(),
        };
        let h = 1e-4;
        for i in 0..16 {
            let t = 0.05 + 1.9 * i as f64 / 15.0;
            let (a, b, c) = (
                msk_fixtures::closed_loop::lift_pose(m, t - h),
                msk_fixtures::closed_loop::lift_pose(m, t),
                msk_fixtures::closed_loop::lift_pose(m, t + h),
            );
            f.time.push(t);
            for k in 0..n {
                f.q.push(b[k]);
                f.qdot.push((c[k] - a[k]) / (2.0 * h));
                f.qddot.push((a[k] - 2.0 * b[k] + c[k]) / (h * h));
            }
        }
        f
    };
    for (name, closed) in [("lift_open", false), ("lift_closed", true)] {
        let mut m = msk_fixtures::closed_loop::lift_model(closed);
        for (k, co) in m.coordinates.clone().iter().enumerate() {
            m.forces.push(msk_model::model::Force {
                name: format!("{}_act", co.name),
                class: "CoordinateActuator".into(),
                applies_force: true,
                kind: msk_model::model::ForceKind::CoordinateActuator {
                    coordinate: k,
                    optimal_force: if co.name.starts_with("pelvis") {
                        10.0
                    } else {
                        100.0
                    },
                    control: [-1e4, 1e4],
                },
                extra: Vec::new(),
            });
        }
        let f = lift_frames(&m);
        cases.push((name, m, f, None));
    }
    eprintln!(
        "| model | muscles | actuators | rows | fill ms | dual warm solve ms | dual cold solve ms | total ms (fill + warm) | IPM solve ms | dense-IPM solve ms | clarabel solve ms | fallbacks | infeasible | dual stalls |"
    );
    eprintln!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut per_frame = std::collections::HashMap::new();
    let mut group = c.benchmark_group("model_frame");
    group.sample_size(10);
    // `SO_BENCH_ONLY=cyclist,arm26` keeps the named rows only (quicker
    // while iterating on one model).
    let only = std::env::var("SO_BENCH_ONLY").ok();
    let keep = |name: &str| {
        only.as_ref()
            .is_none_or(|o| o.split(',').any(|k| k == name))
    };
    for (name, model, frames, loads) in cases.iter().filter(|c| keep(c.0)) {
        let loads = match loads {
            Some(p) => msk_so::read_loads(model, Some(p), None).expect("loads"),
            None => Default::default(),
        };
        let so = msk_so::ModelSo::new(model, loads, msk_so::SoOptions::default()).expect("prepare");
        let muscles = so
            .actuators
            .iter()
            .filter(|a| matches!(a.kind, msk_so::ActuatorKind::Muscle(_)))
            .count();
        let label = format!(
            "{name} ({muscles} muscles, {} actuators, {} rows)",
            so.actuators.len(),
            so.structure.rows.len()
        );
        let problem = so.system().problem();
        let mut ws = so.workspace().expect("workspace");
        let mut out = FrameOutcome::new(problem);
        let (mut fallbacks, mut infeasible) = (0, 0);
        // Every frame's values, filled once, for the solver-only figures.
        let mut filled = Vec::new();
        for k in 0..frames.len() {
            let (q, qd, qdd) = frames.state(k);
            so.solve_frame(&mut ws, frames.time[k], q, qd, qdd, &mut out)
                .expect("frame");
            fallbacks += usize::from(out.fell_back());
            infeasible += usize::from(out.status != FrameStatus::Solved);
            filled.push(ws.frame.clone());
        }
        let fill = cpu_per_call(frames.len(), |k| {
            let (q, qd, qdd) = frames.state(k);
            so.fill(&mut ws, frames.time[k], q, qd, qdd).expect("frame");
        });
        // Warm: the frames in order, the start forgotten at the first
        // one (a chunk of `ModelSo::run`); cold: forgotten before every
        // frame. Returns CPU s per frame and main-solver iterations.
        let mut solve_with = |choice: SolverChoice, cold: bool| {
            let mut fs = FrameSolver::new(problem, choice, 1e6).expect("solver");
            let (mut it, mut calls) = (0u64, 0u64);
            let t = cpu_per_call(filled.len(), |k| {
                if cold || k == 0 {
                    fs.reset();
                }
                fs.solve(&filled[k], &mut out).expect("solve");
                it += u64::from(out.main_iterations);
                calls += 1;
            });
            (t, it as f64 / calls as f64)
        };
        let stalls = dual_stalls(problem, &filled);
        let (solve, it_warm) = solve_with(SolverChoice::Auto, false);
        let (cold, it_cold) = solve_with(SolverChoice::Auto, true);
        let (ipm, it_ipm) = solve_with(SolverChoice::Structured, false);
        let (dense, _) = solve_with(SolverChoice::StructuredDense, false);
        let (clarabel, _) = solve_with(SolverChoice::Clarabel, false);
        eprintln!(
            "| {name} | {muscles} | {} | {} | {:.3} | {:.3} ({it_warm:.1} it) | {:.3} ({it_cold:.1} it) | {:.3} | {:.3} ({it_ipm:.1} it) | {:.3} | {:.3} | {fallbacks}/{} | {infeasible} | {stalls} |",
            so.actuators.len(),
            so.structure.rows.len(),
            1e3 * fill,
            1e3 * solve,
            1e3 * cold,
            1e3 * (fill + solve),
            1e3 * ipm,
            1e3 * dense,
            1e3 * clarabel,
            frames.len()
        );
        per_frame.insert(*name, fill + solve);
        let mut i = 0;
        group.bench_function(BenchmarkId::new("fill_and_solve", &label), |b| {
            b.iter(|| {
                let (q, qd, qdd) = frames.state(i % frames.len());
                so.solve_frame(&mut ws, frames.time[i % frames.len()], q, qd, qdd, &mut out)
                    .expect("frame");
                i += 1;
            })
        });
    }
    group.finish();
    for (open, closed) in [("lift_open", "lift_closed"), ("cyclist", "cyclist_closed")] {
        if let (Some(o), Some(c)) = (per_frame.get(open), per_frame.get(closed)) {
            eprintln!(
                "closed chain: {closed} {:.3} ms/frame, {open} {:.3}, ratio {:.2} (target < 2)",
                1e3 * c,
                1e3 * o,
                c / o
            );
        }
    }
}

/// Frames on which the dual active-set solver, warm-started frame to
/// frame, ends without converging (`MaxIterations`: the frame solver
/// hands them to the interior point, whose multipliers restart it, as
/// here); "-" when the dual solver does not take the problem.
fn dual_stalls(problem: &msk_so::Problem, frames: &[FrameData]) -> String {
    use msk_so::{DualActiveSet, DualSettings, Solution, Solver, SolverStatus, StructuredIpm};
    let Ok(mut dual) = DualActiveSet::new(problem, DualSettings::default()) else {
        return "-".into();
    };
    let mut ipm = StructuredIpm::new(problem, Default::default()).expect("ipm");
    let (mut out, mut restart) = (Solution::new(problem), Solution::new(problem));
    let mut stalls = 0;
    for f in frames {
        dual.solve(f, &mut out).expect("dual");
        if out.status == SolverStatus::MaxIterations {
            stalls += 1;
            ipm.solve(f, &mut restart).expect("ipm");
            if restart.status == SolverStatus::Solved {
                dual.warm_start(&restart.y, &restart.v);
            }
        }
    }
    format!("{stalls}/{}", frames.len())
}

/// This thread's CPU time in seconds (`/proc/thread-self/schedstat`): the
/// machine is shared, and wall time would count other processes' work.
/// Its resolution can be a scheduler tick, hence the long windows below.
fn thread_cpu() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or_else(
            || {
                use std::sync::OnceLock;
                static START: OnceLock<std::time::Instant> = OnceLock::new();
                START
                    .get_or_init(std::time::Instant::now)
                    .elapsed()
                    .as_secs_f64()
            },
            |ns| ns * 1e-9,
        )
}

/// CPU seconds per call of `f(k)`, cycling k over `frames`, over at least
/// two passes and 0.5 s.
fn cpu_per_call(frames: usize, mut f: impl FnMut(usize)) -> f64 {
    let start = thread_cpu();
    let mut calls = 0usize;
    loop {
        for k in 0..frames {
            f(k);
        }
        calls += frames;
        let spent = thread_cpu() - start;
        if calls >= 2 * frames && spent >= 0.5 {
            return spent / calls as f64;
        }
    }
}

criterion_group!(benches, models, scaling, real_models);
criterion_main!(benches);
