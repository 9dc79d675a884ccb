//! Hand loads as ExternalLoads, merged with the force-plate loads.
//!
//! Each hand gets an `ExternalForce` on its body with force and point in
//! ground (columns `<body>_force_v{x,y,z}`, `<body>_force_p{x,y,z}`), as
//! thesis 4.3.4.1 configures them. The merged data file has the force-
//! plate file's rows; the hand values, given at the marker frames, are
//! interpolated linearly onto those times and are zero outside them.

use std::path::{Path, PathBuf};

use msk_formats::{
    read_external_loads, read_storage, write_external_loads, write_storage, ExternalForce,
    ExternalLoads, Precision, Table, WriteOptions,
};
use nalgebra::Vector3;

use crate::EhfmError;

/// One hand's load over the marker frames.
#[derive(Debug, Clone, PartialEq)]
pub struct HandLoad {
    /// Body the force is applied to.
    pub body: String,
    /// Force on the hand in ground per frame (N).
    pub force: Vec<Vector3<f64>>,
    /// Point of application in ground per frame (m).
    pub point: Vec<Vector3<f64>>,
}

/// Hand loads sampled at `time`.
#[derive(Debug, Clone, PartialEq)]
pub struct HandLoads {
    /// Frame times (s).
    pub time: Vec<f64>,
    /// The hands.
    pub hands: Vec<HandLoad>,
}

impl HandLoads {
    /// Force and point of hand `h` at `t` (linear interpolation; zero force
    /// outside the frames).
    pub fn at(&self, h: usize, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let time = &self.time;
        let hand = &self.hands[h];
        let (Some(&first), Some(&last)) = (time.first(), time.last()) else {
            return (Vector3::zeros(), Vector3::zeros());
        };
        if t < first || t > last {
            let p = if t < first {
                hand.point[0]
            } else {
                hand.point[time.len() - 1]
            };
            return (Vector3::zeros(), p);
        }
        let i = time
            .partition_point(|&x| x <= t)
            .clamp(1, time.len().max(2) - 1);
        if time.len() == 1 {
            return (hand.force[0], hand.point[0]);
        }
        let (t0, t1) = (time[i - 1], time[i]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 0.0 };
        (
            hand.force[i - 1] * (1.0 - w) + hand.force[i] * w,
            hand.point[i - 1] * (1.0 - w) + hand.point[i] * w,
        )
    }
}

/// Write `hands` merged with the force plates of `grf_xml` as `out_xml`
/// and its data file `out_mot`. Returns the written paths.
pub fn write_merged(
    hands: &HandLoads,
    grf_xml: Option<&Path>,
    out_xml: &Path,
    out_mot: &Path,
) -> Result<(PathBuf, PathBuf), EhfmError> {
    let (mut loads, base) = match grf_xml {
        Some(p) => {
            let l = read_external_loads(p)?;
            let t = read_storage(&l.datafile)?;
            (l, Some(t))
        }
        None => (
            ExternalLoads {
                name: "hand_loads".into(),
                datafile: PathBuf::new(),
                forces: Vec::new(),
                legacy_kinematics_file: None,
                legacy_kinematics_cutoff: None,
                warnings: Vec::new(),
            },
            None,
        ),
    };
    let mut labels = base.as_ref().map(|t| t.labels.clone()).unwrap_or_default();
    for h in &hands.hands {
        for k in ["vx", "vy", "vz", "px", "py", "pz"] {
            labels.push(format!("{}_force_{k}", h.body));
        }
        if labels[..labels.len() - 6]
            .iter()
            .any(|l| l.starts_with(&format!("{}_force_", h.body)))
        {
            return Err(EhfmError::input(
                grf_xml.unwrap_or(out_xml),
                format!(
                    "the force-plate file already has columns for body `{}`",
                    h.body
                ),
            ));
        }
    }
    let times: Vec<f64> = base
        .as_ref()
        .map(|t| t.time.clone())
        .unwrap_or_else(|| hands.time.clone());
    let mut table = Table::new(
        out_mot
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        labels,
    );
    let nb = base.as_ref().map(|t| t.ncols()).unwrap_or(0);
    let mut row = vec![0.0; table.labels.len()];
    for (i, &t) in times.iter().enumerate() {
        if let Some(b) = &base {
            row[..nb].copy_from_slice(b.row(i));
        }
        for h in 0..hands.hands.len() {
            let (f, p) = hands.at(h, t);
            let o = nb + 6 * h;
            row[o..o + 3].copy_from_slice(f.as_slice());
            row[o + 3..o + 6].copy_from_slice(p.as_slice());
        }
        table.push_row(t, &row)?;
    }
    for h in &hands.hands {
        let mut f = ExternalForce::new(format!("{}_load", h.body), h.body.clone());
        f.force_expressed_in_body = "ground".into();
        f.point_expressed_in_body = "ground".into();
        f.force_identifier = format!("{}_force_v", h.body);
        f.point_identifier = format!("{}_force_p", h.body);
        f.torque_identifier = String::new();
        loads.forces.push(f);
    }
    loads.datafile = out_mot.to_path_buf();
    write_storage(
        out_mot,
        &table,
        &WriteOptions {
            precision: Precision::RoundTrip,
        },
    )?;
    write_external_loads(out_xml, &loads)?;
    Ok((out_xml.to_path_buf(), out_mot.to_path_buf()))
}
