//! Studies built on runs: the validation suite ([`validate`]), parameter
//! sweeps ([`sweep`]), the static K-calibration ([`kcal`]), Miner sums
//! ([`miner`]), the four-point test's flexural stiffness ([`flexural`]) and
//! the article's specimens as cases ([`fixtures`]).

pub mod fixtures;
pub mod flexural;
pub mod kcal;
pub mod miner;
pub mod plan;
pub mod scatter;
pub mod slurm;
pub mod sweep;
pub mod validate;
