//! File formats exchanged between stages.
