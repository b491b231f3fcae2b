//! `[mesostructure]` keys (SPEC §11): the seed and the factor fields.

use super::{positive, raw, CaseError};
use crate::mesostructure::aggregates::{AggregateSpec, PhaseFactors};
use crate::mesostructure::field::Distribution;
use crate::mesostructure::{FieldSpec, Mesostructure, Parameter};

/// What the aggregates' keys are checked against: the matrix's parameters
/// and the specimen's size.
pub(super) struct Matrix {
    /// Young's modulus, Pa.
    pub young: f64,
    /// Damage C.
    pub damage_c: f64,
    /// Paris c (None: no `[paris]`).
    pub paris_c: Option<f64>,
    /// Disc diameter, m.
    pub diameter: f64,
    /// The smaller side of the specimen's bounding box, m.
    pub side: f64,
}

/// The validated `[mesostructure]` (None without the table).
pub(super) fn mesostructure(
    raw: Option<&raw::Mesostructure>,
    matrix: &Matrix,
) -> Result<Option<Mesostructure>, CaseError> {
    let paris = matrix.paris_c.is_some();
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
    let aggregates = m
        .aggregates
        .as_ref()
        .map(|a| aggregates(a, m.itz.as_ref(), matrix))
        .transpose()?;
    if m.itz.is_some() && aggregates.is_none() {
        return Err(CaseError(
            "key 'mesostructure.itz' without [mesostructure.aggregates]: the interface joins aggregates to the matrix: add them or drop it".into(),
        ));
    }
    Ok(Some(Mesostructure {
        seed,
        fields,
        aggregates,
    }))
}

/// Largest aggregate area fraction: random placement packs discs no denser.
pub const MAX_FRACTION: f64 = 0.65;

fn aggregates(
    a: &raw::Aggregates,
    itz: Option<&raw::Itz>,
    matrix: &Matrix,
) -> Result<AggregateSpec, CaseError> {
    let key = |k: &str| format!("mesostructure.aggregates.{k}");
    if !(a.fraction.is_finite() && a.fraction > 0.0 && a.fraction < MAX_FRACTION) {
        return Err(CaseError(format!(
            "key '{}' = {}: must lie in (0, {MAX_FRACTION}): random placement does not pack discs denser",
            key("fraction"),
            a.fraction
        )));
    }
    let min = positive(&key("min_size"), a.min_size)?;
    if min < 2.0 * matrix.diameter {
        return Err(CaseError(format!(
            "key '{}' = {min} m: below 2 d = {} m an aggregate holds too few discs: raise it or refine the lattice",
            key("min_size"),
            2.0 * matrix.diameter
        )));
    }
    let max = positive(&key("max_size"), a.max_size)?;
    if max < min {
        return Err(CaseError(format!(
            "key '{}' = {max} m: below min_size = {min} m",
            key("max_size")
        )));
    }
    if max > matrix.side {
        return Err(CaseError(format!(
            "key '{}' = {max} m: above the specimen's smaller side {} m",
            key("max_size"),
            matrix.side
        )));
    }
    if let Some(g) = &a.grading {
        if g != "fuller" {
            return Err(CaseError(format!(
                "key '{}' = {g:?}: must be \"fuller\"",
                key("grading")
            )));
        }
    }
    let young = match &a.material {
        Some(m) => positive(&key("material.young"), m.young)? / matrix.young,
        None => 1.0,
    };
    let damage_c = match a.damage.as_ref().and_then(|d| d.c) {
        Some(c) => positive(&key("damage.c"), c)? / matrix.damage_c,
        None => 1.0,
    };
    let alpha = a.damage.as_ref().and_then(|d| d.alpha);
    if let Some(alpha) = alpha {
        if !(alpha.is_finite() && alpha < 1.0) {
            return Err(CaseError(format!(
                "key '{}' = {alpha}: must be < 1 (the L2R law is integrated in Y = D^(1-alpha)/(1-alpha))",
                key("damage.alpha")
            )));
        }
    }
    let beta = a.damage.as_ref().and_then(|d| d.beta);
    if let Some(beta) = beta {
        if !(beta.is_finite() && beta > -1.0) {
            return Err(CaseError(format!(
                "key '{}' = {beta}: must be > -1",
                key("damage.beta")
            )));
        }
    }
    let paris_c = match (&a.paris, matrix.paris_c) {
        (Some(p), Some(c)) => positive(&key("paris.c"), p.c)? / c,
        (Some(_), None) => {
            return Err(CaseError(format!(
                "key '{}': the case has no [paris] table: add one or drop it",
                key("paris")
            )))
        }
        (None, _) => 1.0,
    };
    let factor = |name: &str, v: Option<f64>| match v {
        Some(v) => positive(&format!("mesostructure.itz.{name}"), v),
        None => Ok(1.0),
    };
    let itz = PhaseFactors {
        young: factor("young", itz.and_then(|i| i.young))?,
        damage_c: factor("damage_c", itz.and_then(|i| i.damage_c))?,
        paris_c: factor("paris_c", itz.and_then(|i| i.paris_c))?,
    };
    Ok(AggregateSpec {
        fraction: a.fraction,
        min_size: min,
        max_size: max,
        phase: PhaseFactors {
            young,
            damage_c,
            paris_c,
        },
        alpha,
        beta,
        itz,
    })
}
