//! Intentionally empty: this crate only exists for the features its manifest asks for (see
//! Cargo.toml).
