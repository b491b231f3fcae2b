//! Studies built on runs: the validation suite ([`validate`]), parameter
//! sweeps ([`sweep`]) and the static K-calibration ([`kcal`]).

pub mod kcal;
pub mod sweep;
pub mod validate;
