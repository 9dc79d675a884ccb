//! Acceptance 1 of issue 25: a model whose answer is known in closed form,
//! run through the same driver and summaries as the lifting chain.
//!
//! A segment pinned at a joint, its angle to the horizontal going from 0
//! to 90 degrees over the cycle (theta = pi/2 * p/100), carries its own
//! weight at its mass centre c and a hand load L at d. The joint moment
//! `M(p) = g cos(theta) (m c + L d)`:
//! - with c fixed it is linear in the sampled masses m and L, so every
//!   point is normal with a known mean and SD and the additive first-order
//!   indices are `c^2 sd_m^2 / V` and `d^2 sd_L^2 / V` (total = first);
//! - the scalar `g m c` with m and c sampled is a product of independent
//!   normals: `V = mu_m^2 sd_c^2 + mu_c^2 sd_m^2 + sd_m^2 sd_c^2`,
//!   `S_m = mu_c^2 sd_m^2 / V`, `ST_m = (mu_c^2 sd_m^2 + sd_m^2 sd_c^2) / V`,
//!   so the interaction separates first-order from total indices.

use msk_uncertainty::mc::{run_design, summarize, Design, Draw, Sampled};
use msk_uncertainty::stats::LEVELS;

const G: f64 = 9.80665;
const M: (f64, f64) = (30.0, 3.0); // segment mass (kg): mean, SD
const C: (f64, f64) = (0.25, 0.03); // mass centre (m)
const L: (f64, f64) = (10.0, 2.0); // hand load (kg)
const D: f64 = 0.5; // hand distance (m)
const POINTS: usize = 101;

struct Segment;

impl Sampled for Segment {
    type Error = String;
    fn sources(&self) -> Vec<String> {
        vec!["mass".into(), "mass_centre".into(), "load".into()]
    }
    fn curves(&self) -> Vec<String> {
        vec!["moment".into()]
    }
    fn points(&self) -> usize {
        POINTS
    }
    fn scalars(&self) -> Vec<String> {
        vec!["peak".into(), "product".into()]
    }
    fn run(&self, d: &Draw, curves: &mut [f64], scalars: &mut [f64]) -> Result<(), String> {
        let m = M.0 + M.1 * d.stream(0).normal();
        let c = C.0 + C.1 * d.stream(1).normal();
        let l = L.0 + L.1 * d.stream(2).normal();
        for (p, v) in curves.iter_mut().enumerate() {
            let theta = std::f64::consts::FRAC_PI_2 * p as f64 / (POINTS - 1) as f64;
            *v = G * theta.cos() * (m * C.0 + l * D);
        }
        scalars[0] = curves.iter().cloned().fold(f64::MIN, f64::max);
        scalars[1] = G * m * c;
        Ok(())
    }
}

/// The standard normal CDF (Abramowitz and Stegun 7.1.26, |error| < 1.5e-7).
fn phi(x: f64) -> f64 {
    let z = x.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * z);
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erf = 1.0 - poly * (-z * z).exp();
    if x >= 0.0 {
        0.5 * (1.0 + erf)
    } else {
        0.5 * (1.0 - erf)
    }
}

/// z of the standard normal at the band levels.
const Z: [f64; 5] = [-1.959_964, -0.674_490, 0.0, 0.674_490, 1.959_964];

fn peak_mean_sd() -> (f64, f64) {
    let mean = G * (M.0 * C.0 + L.0 * D);
    let sd = G * ((C.0 * M.1).powi(2) + (D * L.1).powi(2)).sqrt();
    (mean, sd)
}

#[test]
fn bands_exceedance_and_indices_match_the_closed_form() {
    let model = Segment;
    let design = Design {
        seed: 2025,
        rows: 4000,
        sensitivity: true,
    };
    let runs = run_design(&model, &design, &|| {});
    assert_eq!(runs.len(), 4000 * 5);
    let (mu, sd) = peak_mean_sd();
    let threshold = mu + sd; // P = 1 - phi(1) = 0.1587
    let s = summarize(&model, &runs, &[threshold, f64::INFINITY]);
    assert!(s.failures.is_empty());
    assert_eq!(s.complete_rows, 4000);
    let n = 8000.0; // A and B pooled
                    // Bands: every point's quantiles against the normal's, within 4
                    // standard errors of a sample quantile (sqrt(p (1 - p) / n) / pdf(z)).
    for (p, band) in s.bands[0].iter().enumerate() {
        let theta = std::f64::consts::FRAC_PI_2 * p as f64 / (POINTS - 1) as f64;
        let (m, sdp) = (mu * theta.cos(), sd * theta.cos());
        for (k, &q) in band.iter().enumerate() {
            let pdf = (-0.5 * Z[k] * Z[k]).exp() / (std::f64::consts::TAU).sqrt();
            let se = sdp * (LEVELS[k] * (1.0 - LEVELS[k]) / n).sqrt() / pdf;
            let expected = m + sdp * Z[k];
            assert!(
                (q - expected).abs() <= 4.0 * se + 1e-9,
                "point {p}, level {}: {q} against {expected} (se {se})",
                LEVELS[k]
            );
        }
    }
    // The peak: interval and exceedance.
    let d = &s.distributions[0];
    let [lo, hi] = d.interval95();
    let se95 = sd * (0.025f64 * 0.975 / n).sqrt() / ((-0.5f64 * 1.96 * 1.96).exp() / 2.5066);
    assert!(
        (lo - (mu - 1.959_964 * sd)).abs() < 4.0 * se95,
        "2.5 %: {lo}"
    );
    assert!(
        (hi - (mu + 1.959_964 * sd)).abs() < 4.0 * se95,
        "97.5 %: {hi}"
    );
    let p_true = 1.0 - phi(1.0);
    let p_se = (p_true * (1.0 - p_true) / n).sqrt();
    assert!(
        (d.exceedance - p_true).abs() < 4.0 * p_se,
        "P(peak > mu + sd) = {} against {p_true}",
        d.exceedance
    );
    // Indices of the linear peak: additive, mass centre inert.
    let v = (C.0 * M.1).powi(2) + (D * L.1).powi(2);
    let expected = [(C.0 * M.1).powi(2) / v, 0.0, (D * L.1).powi(2) / v];
    let idx = s.indices[0].as_ref().expect("indices");
    for (i, (x, e)) in idx.iter().zip(expected).enumerate() {
        assert!(
            (x.first - e).abs() < 4.0 * x.first_se + 1e-12,
            "S_{i} = {} ± {} against {e}",
            x.first,
            x.first_se
        );
        assert!(
            (x.total - e).abs() < 4.0 * x.total_se + 1e-12,
            "ST_{i} = {} ± {} against {e}",
            x.total,
            x.total_se
        );
    }
    // Indices of the product m c: the interaction is in the totals only.
    let (vm, vc, vmc) = (
        (C.0 * M.1).powi(2),
        (M.0 * C.1).powi(2),
        (M.1 * C.1).powi(2),
    );
    let v = vm + vc + vmc;
    let first = [vm / v, vc / v, 0.0];
    let total = [(vm + vmc) / v, (vc + vmc) / v, 0.0];
    let idx = s.indices[1].as_ref().expect("indices");
    for i in 0..3 {
        let x = idx[i];
        assert!(
            (x.first - first[i]).abs() < 4.0 * x.first_se + 1e-12,
            "product S_{i} = {} ± {} against {}",
            x.first,
            x.first_se,
            first[i]
        );
        assert!(
            (x.total - total[i]).abs() < 4.0 * x.total_se + 1e-12,
            "product ST_{i} = {} ± {} against {}",
            x.total,
            x.total_se,
            total[i]
        );
    }
    // The interaction is resolved: total exceeds first order for m and c.
    assert!(idx[0].total - idx[0].first > 0.5 * vmc / v);
}

#[test]
fn the_95_percent_interval_holds_about_95_percent_of_the_time() {
    // 400 independent studies of 200 samples each: the fraction of the
    // true distribution inside each study's interval, and whether a new
    // lift (an independent draw) falls inside it.
    let model = Segment;
    let (mu, sd) = peak_mean_sd();
    let studies = 400;
    let mut mass_inside = 0.0;
    let mut hits = 0;
    for study in 0..studies {
        let design = Design {
            seed: 10_000 + study as u64,
            rows: 200,
            sensitivity: false,
        };
        let runs = run_design(&model, &design, &|| {});
        let s = summarize(&model, &runs, &[f64::INFINITY, f64::INFINITY]);
        let [lo, hi] = s.distributions[0].interval95();
        mass_inside += phi((hi - mu) / sd) - phi((lo - mu) / sd);
        // The new lift: row 0 of matrix B of a seed no study uses.
        let mut c = vec![0.0; POINTS];
        let mut sc = [0.0; 2];
        let draw = Draw::new(99_999 + study as u64, 0, 3, msk_uncertainty::rng::Matrix::B);
        model.run(&draw, &mut c, &mut sc).unwrap();
        if sc[0] >= lo && sc[0] <= hi {
            hits += 1;
        }
    }
    let mean_mass = mass_inside / studies as f64;
    // F at the order statistic of rank k (1-based) of n samples is
    // Beta(k, n + 1 - k), mean k / (n + 1); type 7 puts the 2.5 and 97.5 %
    // quantiles at ranks 1 + (n - 1) p, so the expected coverage is
    // (n - 1) 0.95 / (n + 1) = 0.9405 for n = 200. Per study its SD is
    // about sqrt(0.95 * 0.05 / 200) = 0.015, over 400 studies 0.0008.
    let n = 200.0;
    let expected = (n - 1.0) * 0.95 / (n + 1.0);
    assert!(
        (mean_mass - expected).abs() < 0.003,
        "average coverage {mean_mass} against {expected}"
    );
    let rate = hits as f64 / studies as f64;
    // Binomial SD sqrt(0.95 * 0.05 / 400) = 0.011.
    assert!((rate - 0.95).abs() < 0.035, "new draws inside: {rate}");
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let model = Segment;
    let design = Design {
        seed: 3,
        rows: 300,
        sensitivity: true,
    };
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let runs = run_design(&model, &design, &|| {});
            let s = summarize(&model, &runs, &[3000.0, f64::INFINITY]);
            (
                runs.iter()
                    .flat_map(|r| r.curves.iter().chain(&r.scalars).map(|v| v.to_bits()))
                    .collect::<Vec<u64>>(),
                format!("{:?} {:?} {:?}", s.bands, s.distributions, s.indices),
            )
        })
    };
    let one = on(1);
    assert_eq!(one, on(2));
    assert_eq!(one, on(5));
}
