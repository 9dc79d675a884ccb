//! Reading and writing `.osim` models.
