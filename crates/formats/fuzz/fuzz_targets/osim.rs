//! `.osim` reader on arbitrary text: XML parsing, version upgrade and model
//! building from the parsed tree; a model that builds must also survive its
//! kinematics workspace and a position update at its default pose.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(loaded) = msk_model::osim::parse(text, Path::new("dir/fuzz.osim")) else {
        return;
    };
    let model = &loaded.model;
    let q: Vec<f64> = model.coordinates.iter().map(|c| c.default_value).collect();
    let mut kin = msk_mechanics::kinematics::Data::new(model);
    msk_mechanics::kinematics::update_positions(model, &mut kin, &q);
    let _ = msk_model::osim::to_string(model);
});
