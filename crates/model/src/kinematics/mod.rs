//! Kinematics: poses, velocities, accelerations, Jacobians, mass centres.
