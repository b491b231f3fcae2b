//! `[mesostructure]` keys (SPEC §11): the seed and the factor fields.

use super::{raw, CaseError};
use crate::mesostructure::field::Distribution;
use crate::mesostructure::{FieldSpec, Mesostructure, Parameter};

/// The validated `[mesostructure]` (None without the table); `paris` says
/// whether the case has a Paris law (for a `paris.c` field).
pub(super) fn mesostructure(
    raw: Option<&raw::Mesostructure>,
    paris: bool,
) -> Result<Option<Mesostructure>, CaseError> {
    let Some(m) = raw else {
        return Ok(None);
    };
    let seed = match m.seed {
        Some(s) if s >= 0 => s as u64,
        Some(s) => {
            return Err(CaseError(format!(
                "key 'mesostructure.seed' = {s}: must be an integer >= 0"
            )))
        }
        None => return Err(CaseError(
            "key 'mesostructure.seed' is missing: give the random fields' seed (an integer >= 0)"
                .into(),
        )),
    };
    let mut fields = Vec::new();
    for (k, f) in m.field.iter().flatten().enumerate() {
        let key = |name: &str| format!("mesostructure.field[{}].{name}", k + 1);
        let parameter = match f.parameter.as_str() {
            "young" => Parameter::Young,
            "damage.c" => Parameter::DamageC,
            "paris.c" if paris => Parameter::ParisC,
            "paris.c" => {
                return Err(CaseError(format!(
                "key '{}' = \"paris.c\": the case has no [paris] table: add one or drop the field",
                key("parameter")
            )))
            }
            other => {
                return Err(CaseError(format!(
                    "key '{}' = {other:?}: must be \"young\", \"damage.c\" or \"paris.c\"",
                    key("parameter")
                )))
            }
        };
        let distribution = match f.distribution.as_str() {
            "lognormal" => Distribution::Lognormal,
            "weibull" => Distribution::Weibull,
            "normal" => Distribution::Normal,
            other => {
                return Err(CaseError(format!(
                    "key '{}' = {other:?}: must be \"lognormal\", \"weibull\" or \"normal\"",
                    key("distribution")
                )))
            }
        };
        if !(f.cov.is_finite() && f.cov > 0.0) {
            return Err(CaseError(format!(
                "key '{}' = {}: the coefficient of variation must be > 0 (a field of cov 0 is no field: drop it)",
                key("cov"),
                f.cov
            )));
        }
        if distribution == Distribution::Normal && f.cov > 0.5 {
            return Err(CaseError(format!(
                "key '{}' = {}: a normal factor is truncated at 0, which above cov 0.5 moves its mean off 1: use \"lognormal\" or \"weibull\"",
                key("cov"),
                f.cov
            )));
        }
        let correlation_length = f.correlation_length.unwrap_or(0.0);
        if !(correlation_length.is_finite() && correlation_length >= 0.0) {
            return Err(CaseError(format!(
                "key '{}' = {correlation_length}: must be >= 0 (m; 0: independent per contact)",
                key("correlation_length")
            )));
        }
        fields.push(FieldSpec {
            parameter,
            distribution,
            cov: f.cov,
            correlation_length,
        });
    }
    Ok(Some(Mesostructure { seed, fields }))
}
