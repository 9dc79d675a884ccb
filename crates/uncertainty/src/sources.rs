//! The sampled sources, their default spreads and where those come from.
//!
//! | source | what is drawn per run | default | literature |
//! |---|---|---|---|
//! | `markers` | per marker and axis a constant offset (soft-tissue artefact), N(0, 5 mm); per frame, marker and axis white noise N(0, 1 mm); markers on the box (`BOX_*`) are left as recorded | 5 mm, 1 mm | skin-marker artefacts of several mm to 1-2 cm (Leardini et al. 2005, Gait Posture, "Soft tissue artifact assessment and compensation"; Mörl and Blickhan 2006, Eur Spine J, lumbar skin markers against MRI); photogrammetric noise under 1 mm (Chiari et al. 2005, Gait Posture, "Instrumental errors"); the thesis gives no marker error figure |
//! | `segments` | per body a mass factor 1 + N(0, 10 %), the masses then rescaled to the model's total mass, inertia scaled with the mass; per body and axis a mass-centre shift N(0, 10 mm) | 10 %, 10 mm | segment parameters from different regression sets differ by about 10 % and more for the trunk, mass centres by 1-2 cm (de Leva 1996, J Biomech; Rao et al. 2006, J Biomech, effect of the parameter set on inverse dynamics); the thesis scales by mass without a spread |
//! | `max_force` | per muscle a factor 1 + N(0, 20 %) on the maximum isometric force | 20 % | the specific tension used for trunk muscles ranges over a factor of about two across models (30 to 100 N/cm^2; e.g. Bogduk et al. 1992, Spine, lumbar back muscle model); not from the thesis |
//! | `plates` | per plate a calibration gain 1 + N(0, 1 %) on force and moment (not the centre of pressure) | 1 % | in-situ force-plate errors of about 1-2 % (Collins et al. 2009, Gait Posture, calibration with an instrumented pole); not from the thesis |
//! | `cutoff` | the low-pass cutoff of coordinates and plates, uniform on [4, 8] Hz | [4, 8] Hz | 6 Hz in the thesis (6.3.4); 4-8 Hz the usual range for lifting kinematics (Winter 2009, Biomechanics and Motor Control of Human Movement, ch. 3; Kristianslund et al. 2012, J Biomech, on matching the cutoffs of kinematics and forces) |
//! | `approach` | the EHF&M approach, uniform among the five (3 and 4 as `tools/ehfm` runs them: the half boxes welded where the run's own IK puts the hands, averaged over handling, then IK with the box markers on the welded model over the handling phase, warm from the run's IK at load-on; 5 with a GCV-smoothed box and grips within 5/10/5 cm) | {1, 2, 3, 4, 5} | thesis ch. 4 (4.3.4, 4.4): five ways in use in the field, none shown the right one; their L5/S1 peaks differ by 10-19 % on the fixtures, so each is taken as equally likely |
//! | `scso` | SO replaced by SCSO (the five lumbar levels, axes x and z, as `make -C tools/pipeline SO=msk-scso`) with one stiffness coefficient q for every muscle, log-uniform on [3, 15], and one stability level for every row, uniform on [0, 20] N m; the nominal run is SO, the limit of large q, where every stability row is slack and SCSO returns SO's optimum exactly (on stoop_natural already from q = 5 at level 0); a run with a frame whose stability cannot be met fails (listed in `_runs.csv`) | q in [3, 15], level in [0, 20] N m | thesis ch. 3 and appendix A: q of 0.5 to 42 is reported (Hajihosseinali et al. 2014); the thesis uses q = 5 (Granata and Wilson 2001; Granata and Orishimo 2001) and q = 3 for the trunk, 15 for the hips, and finds SCSO equal to SO for q > 13 (ch. 3 discussion). Below 3 SCSO leaves the thesis' trunk values and, on the fixtures, soon the feasible set (q = 1: 260 of 697 frames infeasible); the log scale weighs each factor of q alike. The level is user-defined and >= 0 (thesis eq. 3.4, Brown and Potvin 2005), 0 the necessary condition of stability; the 20 N m upper end is this crate's assumption |
//! | `bodyweight` | the BWPCN exponent b, uniform on [1.0, 1.4] (nominal 1.1927) | [1.0, 1.4] | thesis 5.4: b varies with flexion and level, b_avg = 1.1927 at L2/L3 (fig. 5.3); the range is this crate's assumption around it |
//!
//! These defaults are this crate's reading of the ranges those papers
//! report, not values any of them prescribes (each row says whether it
//! rests on the thesis, on other literature or on this crate alone);
//! `--spread` overrides each.
//!
//! The mass factors keep the total mass (the subject is weighed; only its
//! distribution is uncertain). Every normal factor is held above 0.1.

use std::str::FromStr;

/// A sampled source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Source {
    /// Marker soft-tissue artefact and noise.
    Markers,
    /// Segment masses and mass centres.
    Segments,
    /// Muscle maximum isometric forces.
    MaxForce,
    /// Force-plate calibration.
    Plates,
    /// The low-pass cutoff.
    Cutoff,
    /// The EHF&M approach.
    Approach,
    /// The body-weight normalization exponent.
    BodyWeight,
    /// SCSO in place of SO: its stiffness coefficient q and stability level.
    Scso,
}

impl Source {
    /// Every source, in stream order.
    pub const ALL: [Source; 8] = [
        Source::Markers,
        Source::Segments,
        Source::MaxForce,
        Source::Plates,
        Source::Cutoff,
        Source::Approach,
        Source::BodyWeight,
        Source::Scso,
    ];

    /// The name on the command line and in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Source::Markers => "markers",
            Source::Segments => "segments",
            Source::MaxForce => "max_force",
            Source::Plates => "plates",
            Source::Cutoff => "cutoff",
            Source::Approach => "approach",
            Source::BodyWeight => "bodyweight",
            Source::Scso => "scso",
        }
    }
}

impl FromStr for Source {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Source::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown source {s:?}; expected one of {}",
                    Source::ALL.map(Source::name).join(", ")
                )
            })
    }
}

/// The spreads of the sources (module table).
#[derive(Debug, Clone, PartialEq)]
pub struct Spreads {
    /// Soft-tissue artefact SD per marker and axis (m).
    pub marker_sta_m: f64,
    /// Marker noise SD per frame and axis (m).
    pub marker_noise_m: f64,
    /// Relative SD of each segment mass.
    pub mass_rel: f64,
    /// Mass-centre shift SD per axis (m).
    pub com_m: f64,
    /// Relative SD of each maximum isometric force.
    pub max_force_rel: f64,
    /// Relative SD of each plate's gain.
    pub plate_rel: f64,
    /// Cutoff range (Hz).
    pub cutoff_hz: [f64; 2],
    /// The approaches chosen among.
    pub approaches: Vec<u8>,
    /// The BWPCN exponent: nominal and range.
    pub bwpcn_b: (f64, [f64; 2]),
    /// SCSO's stiffness coefficient q: range, drawn log-uniform.
    pub scso_q: [f64; 2],
    /// SCSO's stability level (N m): range, drawn uniform.
    pub scso_level: [f64; 2],
}

impl Default for Spreads {
    fn default() -> Self {
        Self {
            marker_sta_m: 0.005,
            marker_noise_m: 0.001,
            mass_rel: 0.10,
            com_m: 0.010,
            max_force_rel: 0.20,
            plate_rel: 0.01,
            cutoff_hz: [4.0, 8.0],
            approaches: vec![1, 2, 3, 4, 5],
            bwpcn_b: (1.1927, [1.0, 1.4]),
            scso_q: [3.0, 15.0],
            scso_level: [0.0, 20.0],
        }
    }
}
