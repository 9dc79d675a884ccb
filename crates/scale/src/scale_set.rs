//! The ScaleSet: one `<Scale>` (x, y, z factors) per physical frame, as
//! `ModelScaler::processModel` builds it and writes `output_scale_file`.

use std::path::Path;

use nalgebra::Vector3;

use msk_formats::xml::{Document, Element, Reading};
use msk_model::model::{BodyIndex, Model};

use crate::error::ScaleError;

/// One `<Scale>` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentScale {
    /// Frame (body or offset frame) name.
    pub segment: String,
    /// Factors along the frame's x, y, z axes.
    pub scales: Vector3<f64>,
    /// Whether the entry is used.
    pub apply: bool,
}

/// Scale factors of every physical frame of a model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScaleSet {
    /// Entries in OpenSim's order: ground, the bodies, then each joint's
    /// parent and child offset frames.
    pub entries: Vec<SegmentScale>,
}

impl ScaleSet {
    /// Factors 1 for every physical frame of `model`, in the order of
    /// OpenSim's `getComponentList<PhysicalFrame>()`.
    pub fn unit(model: &Model) -> Self {
        let mut entries: Vec<SegmentScale> =
            model.bodies.iter().map(|b| unit_entry(&b.name)).collect();
        for j in &model.joints {
            for f in [&j.parent_frame, &j.child_frame] {
                if f.name != model.bodies[f.body].name {
                    entries.push(unit_entry(&f.name));
                }
            }
        }
        Self { entries }
    }

    /// The factors that scale components fixed on `body`
    /// (`ModelComponent::getScaleFactors`: the first applied entry named
    /// after the body), or `None` when there is none.
    pub fn body_factors(&self, model: &Model, body: BodyIndex) -> Option<Vector3<f64>> {
        let name = &model.bodies.get(body)?.name;
        self.entries
            .iter()
            .find(|e| &e.segment == name && e.apply)
            .map(|e| e.scales)
    }

    /// Set axis `axis` (0, 1, 2) of every entry named `segment`; returns
    /// how many entries matched.
    pub fn set_axis(&mut self, segment: &str, axis: usize, factor: f64) -> usize {
        let mut n = 0;
        for e in self.entries.iter_mut().filter(|e| e.segment == segment) {
            e.scales[axis] = factor;
            n += 1;
        }
        n
    }

    /// Set all three factors of every entry named `segment`; returns how
    /// many entries matched.
    pub fn set(&mut self, segment: &str, factors: Vector3<f64>) -> usize {
        let mut n = 0;
        for e in self.entries.iter_mut().filter(|e| e.segment == segment) {
            e.scales = factors;
            n += 1;
        }
        n
    }

    /// The factors of the first entry named `segment`.
    pub fn get(&self, segment: &str) -> Option<Vector3<f64>> {
        self.entries
            .iter()
            .find(|e| e.segment == segment)
            .map(|e| e.scales)
    }

    /// The `<ScaleSet>` document OpenSim writes.
    pub fn to_xml(&self) -> String {
        let mut objects = Element::new("objects");
        for e in &self.entries {
            objects.children.push(
                Element::new("Scale")
                    .with_child(
                        Element::new("scales")
                            .with_text(format!(" {} {} {}", e.scales.x, e.scales.y, e.scales.z)),
                    )
                    .with_child(Element::new("segment").with_text(e.segment.clone()))
                    .with_child(Element::new("apply").with_text(if e.apply {
                        "true"
                    } else {
                        "false"
                    })),
            );
        }
        let set = Element::new("ScaleSet")
            .with_attr("name", "ScaleSet")
            .with_child(objects)
            .with_child(Element::new("groups"));
        Element::new("OpenSimDocument")
            .with_attr("Version", "40000")
            .with_child(set)
            .to_document_string()
    }

    /// Read a `<ScaleSet>` file (any version).
    pub fn read(path: &Path) -> Result<Self, ScaleError> {
        let doc = Document::read(path).map_err(msk_formats::FormatError::from)?;
        let r = Reading { path };
        let set = doc.root.find("ScaleSet").ok_or_else(|| {
            ScaleError::input(path.display().to_string(), "expected a <ScaleSet> element")
        })?;
        let mut entries = Vec::new();
        if let Some(objects) = set.child("objects") {
            for s in objects.children_named("Scale") {
                let scales = r
                    .f64_n::<3>(r.required(s, "scales").map_err(fmt)?)
                    .map_err(fmt)?;
                entries.push(SegmentScale {
                    segment: s.child_text("segment").unwrap_or("").trim().to_string(),
                    scales: Vector3::from(scales),
                    apply: r.child_bool_or(s, "apply", true).map_err(fmt)?,
                });
            }
        }
        Ok(Self { entries })
    }
}

fn fmt(e: msk_formats::xml::XmlError) -> ScaleError {
    ScaleError::Format(e.into())
}

fn unit_entry(name: &str) -> SegmentScale {
    SegmentScale {
        segment: name.to_string(),
        scales: Vector3::repeat(1.0),
        apply: true,
    }
}
