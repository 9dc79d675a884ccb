//! Rigid-body dynamics primitives: inverse dynamics (RNEA), mass matrix, applied forces.
