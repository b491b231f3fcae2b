//! The load-history keys of `[loading]` (SPEC §10): `[[loading.block]]`,
//! `loading.repeat` and `loading.history`, validated into a
//! [`crate::model::schedule::Schedule`].

use super::{finite, num, raw, CaseError};
use crate::laws::damage::LoadRatio;

/// The blocks of the turning-point file `loading.history` (ASTM E1049
/// rainflow counting, run in counted order).
pub(super) fn history_schedule(
    l: &raw::Loading,
    name: &str,
    folder: Option<&std::path::Path>,
) -> Result<crate::model::schedule::Schedule, CaseError> {
    if l.block.is_some() || l.repeat.is_some() {
        return Err(CaseError(
            "keys 'loading.history' and 'loading.block' (or 'loading.repeat') together: give the history as blocks or as a file".into(),
        ));
    }
    let path = match folder {
        Some(dir) => dir.join(name),
        None => std::path::PathBuf::from(name),
    };
    let text = std::fs::read_to_string(&path).map_err(|e| {
        CaseError(format!(
            "key 'loading.history' = {name:?}: cannot read the file (a relative path starts in the case file's folder): {e}"
        ))
    })?;
    let values = crate::spectrum::read_history(&text, name)
        .map_err(|e| CaseError(format!("key 'loading.history': {e}")))?;
    let points = crate::spectrum::rainflow::turning_points(&values);
    Ok(crate::model::schedule::Schedule::from_history(
        &points,
        l.amplitude,
    ))
}

/// The load history of `[[loading.block]]` and `loading.repeat` (None
/// without blocks); `ratio` is `loading.ratio`, the blocks' default.
pub(super) fn schedule(
    l: &raw::Loading,
    ratio: LoadRatio,
) -> Result<Option<crate::model::schedule::Schedule>, CaseError> {
    use crate::model::schedule::{Block, Schedule};
    let Some(raw_blocks) = &l.block else {
        if l.repeat.is_some() {
            return Err(CaseError(
                "key 'loading.repeat' without [[loading.block]]: add the blocks or remove it"
                    .into(),
            ));
        }
        return Ok(None);
    };
    if raw_blocks.is_empty() {
        return Err(CaseError(
            "key 'loading.block' is an empty list: give at least one [[loading.block]]".into(),
        ));
    }
    let mut blocks = Vec::new();
    for (k, b) in raw_blocks.iter().enumerate() {
        let key = |f: &str| format!("loading.block[{}].{f}", k + 1);
        if b.cycles < 1 {
            return Err(CaseError(format!(
                "key '{}' = {}: a block runs at least 1 cycle",
                key("cycles"),
                b.cycles
            )));
        }
        finite(&key("amplitude"), b.amplitude)?;
        if b.amplitude < 0.0 {
            return Err(CaseError(format!(
                "key '{}' = {}: must be >= 0 (0 is a rest)",
                key("amplitude"),
                num(b.amplitude)
            )));
        }
        let ratio = match b.ratio {
            Some(r) => {
                finite(&key("ratio"), r)?;
                LoadRatio::new(r).ok_or_else(|| {
                    CaseError(format!("key '{}' = {r}: must be < 1", key("ratio")))
                })?
            }
            None => ratio,
        };
        if let Some(life) = b.life {
            if !(life.is_finite() && life > 0.0) {
                return Err(CaseError(format!(
                    "key '{}' = {}: must be > 0 (cycles: the constant-amplitude life at the block's load)",
                    key("life"),
                    num(life)
                )));
            }
        }
        blocks.push(Block {
            cycles: b.cycles as u64,
            amplitude: b.amplitude,
            ratio,
            weight: 1.0,
            life: b.life,
        });
    }
    let repeat = match &l.repeat {
        None => Some(1),
        Some(raw::Repeat::Times(n)) if *n >= 1 => Some(*n as u64),
        Some(raw::Repeat::Word(w)) if w == "forever" => None,
        Some(other) => {
            let shown = match other {
                raw::Repeat::Times(n) => n.to_string(),
                raw::Repeat::Word(w) => format!("{w:?}"),
            };
            return Err(CaseError(format!(
                "key 'loading.repeat' = {shown}: a count >= 1 or \"forever\""
            )));
        }
    };
    if blocks.iter().all(|b| b.amplitude == 0.0) {
        return Err(CaseError(
            "every [[loading.block]] is a rest (amplitude 0): give one a load".into(),
        ));
    }
    Ok(Some(Schedule {
        blocks,
        repeat,
        reference: l.amplitude,
    }))
}
