//! Building models in code (tests, fixture generators).
