"""OpenSim 4.6 as msk's test oracle (`make conformance`).

Runs every case of `cases.toml` through OpenSim's Python API and through
msk's release binaries on the same inputs, compares the results as
OpenSim's own regression tests do, and writes `docs/conformance.md` and
`target/conformance/results.json`. See `tools/conformance/README.md`.
"""
