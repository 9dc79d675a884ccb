//! `msk-model`: inspect models and export their kinematics.
fn main() {}
