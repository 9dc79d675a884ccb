//! Muscle models: curves, rigid-tendon fibre kinematics.
