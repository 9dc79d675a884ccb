//! Wrap surfaces: the geometry of a path segment over a cylinder, sphere, ellipsoid or torus.
