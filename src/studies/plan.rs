//! A sweep's plan on disk, so that its members can run anywhere and in any
//! order: `DIR/manifest.json` (the demfat version, the base case's hash,
//! the varied keys, and per member its index, folder, values and case
//! hash) and `DIR/<folder>/case.toml` per member. A member runs alone into
//! its folder ([`run_member`]: a finished member is skipped, an interrupted
//! one resumed from its checkpoint); [`collect`] reads the members'
//! `summary.json` back into the rows of `sweep.csv`. The local
//! `demfat sweep` writes the same plan and runs its members through the
//! same function.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};

use crate::case::Case;
use crate::io::write_atomic;
use crate::runner::{run_case, Failure, RunOptions, DEFAULT_LIFE_RATIO};
use crate::studies::sweep::{Member, Outcome, Vary};

/// The manifest's file name in the sweep's folder.
pub const MANIFEST: &str = "manifest.json";

/// `manifest.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The demfat version that wrote it.
    pub demfat_version: String,
    /// [`case_hash`] of the base case file's text.
    pub case_hash: String,
    /// The varied keys and their values, as written.
    pub vary: Vec<VaryEntry>,
    /// The members in sweep order.
    pub members: Vec<PlannedMember>,
}

/// One varied key of the manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VaryEntry {
    /// Dotted key.
    pub key: String,
    /// Its values (TOML literals).
    pub values: Vec<String>,
}

/// One member of the manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannedMember {
    /// Index, from 0 (a job array's task id).
    pub index: usize,
    /// Sub-folder of the sweep's folder.
    pub folder: String,
    /// The value of each varied key.
    pub values: Vec<String>,
    /// [`case_hash`] of its `case.toml`.
    pub case_hash: String,
}

/// What a member left in its folder besides the run's own files:
/// `member.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MemberRecord {
    /// Index in the manifest.
    pub index: usize,
    /// The host it ran on.
    pub host: String,
    /// Why it stopped (the run's stop reason, or the failure).
    pub stop_reason: String,
    /// Wall time of its last run, s.
    pub wall_time_s: f64,
}

/// The 64-bit FNV-1a hash of `text`, as 16 hex digits: stable across
/// platforms and versions, to tell whether a case changed.
pub fn case_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The host name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`).
pub fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// Writes the plan of `members` (varied by `vary`, from the base case text
/// `text`) into `dir`: each member's `case.toml`, then `manifest.json`.
pub fn write(
    dir: &Path,
    text: &str,
    vary: &[Vary],
    members: &[Member],
) -> std::io::Result<Manifest> {
    std::fs::create_dir_all(dir)?;
    let mut planned = Vec::with_capacity(members.len());
    for (index, m) in members.iter().enumerate() {
        let folder = dir.join(&m.folder);
        std::fs::create_dir_all(&folder)?;
        write_atomic(&folder.join("case.toml"), &m.text)?;
        planned.push(PlannedMember {
            index,
            folder: m.folder.clone(),
            values: m.values.clone(),
            case_hash: case_hash(&m.text),
        });
    }
    let manifest = Manifest {
        demfat_version: env!("CARGO_PKG_VERSION").to_string(),
        case_hash: case_hash(text),
        vary: vary
            .iter()
            .map(|v| VaryEntry {
                key: v.key.clone(),
                values: v.values.clone(),
            })
            .collect(),
        members: planned,
    };
    let json = serde_json::to_string_pretty(&manifest).map_err(std::io::Error::other)?;
    write_atomic(&dir.join(MANIFEST), &(json + "\n"))?;
    Ok(manifest)
}

/// Reads `dir/manifest.json` (the error says how to make one; the caller
/// names the folder).
pub fn read(dir: &Path) -> Result<Manifest, String> {
    let path = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "no readable {MANIFEST} ({e}): plan the sweep first with `demfat sweep CASE --vary ... --out {} --plan`",
            dir.display()
        )
    })?;
    serde_json::from_str(&text).map_err(|e| format!("{MANIFEST} is not a sweep manifest: {e}"))
}

impl Manifest {
    /// The varied keys.
    pub fn vary(&self) -> Vec<Vary> {
        self.vary
            .iter()
            .map(|v| Vary {
                key: v.key.clone(),
                values: v.values.clone(),
            })
            .collect()
    }

    /// Member `k`, or an error naming it and the manifest's range.
    pub fn member(&self, k: usize) -> Result<&PlannedMember, String> {
        self.members.get(k).ok_or_else(|| {
            format!(
                "member {k}: the manifest has {} members (0 to {})",
                self.members.len(),
                self.members.len().saturating_sub(1)
            )
        })
    }
}

/// What [`run_member`] did.
#[derive(Clone, Debug)]
pub enum MemberRun {
    /// The member had finished before: nothing was run.
    Skipped(Outcome),
    /// It ran (from its checkpoint when `resumed`).
    Ran {
        /// Its outcome.
        outcome: Outcome,
        /// Whether it continued from a checkpoint.
        resumed: bool,
    },
}

impl MemberRun {
    /// The member's outcome.
    pub fn outcome(&self) -> &Outcome {
        match self {
            Self::Skipped(o) | Self::Ran { outcome: o, .. } => o,
        }
    }
}

/// The outcome recorded in a finished member's folder (its `summary.json`),
/// or None when it has not finished (no summary, or an interrupted one).
pub fn finished(folder: &Path) -> Option<Outcome> {
    let text = std::fs::read_to_string(folder.join("summary.json")).ok()?;
    let s: serde_json::Value = serde_json::from_str(&text).ok()?;
    let stop = s.get("stop_reason")?.as_str()?.to_string();
    if stop == "interrupted" {
        return None;
    }
    Some(Outcome {
        cycles: s.get("cycles")?.as_u64()?,
        stop,
        life: s.get("life")?.get("cycles")?.as_f64(),
        crack_length: s
            .get("final_crack_length")
            .and_then(serde_json::Value::as_f64)
            .unwrap_or(0.0),
        solves: s.get("solves")?.as_u64()?,
    })
}

/// Runs member `k` of the plan in `dir` into its folder: skipped when it
/// has finished and `skip_finished`, resumed when it left a checkpoint,
/// else run from the start. Writes its `member.json`.
pub fn run_member(
    dir: &Path,
    member: &PlannedMember,
    skip_finished: bool,
    interrupt: &AtomicBool,
) -> Result<MemberRun, String> {
    let folder: PathBuf = dir.join(&member.folder);
    if skip_finished {
        if let Some(o) = finished(&folder) {
            return Ok(MemberRun::Skipped(o));
        }
    }
    let path = folder.join("case.toml");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("{}: cannot read the member's case: {e}", path.display()))?;
    if case_hash(&text) != member.case_hash {
        return Err(format!(
            "{}: the case changed since the plan was written (hash {} against {}): plan the sweep again",
            path.display(),
            case_hash(&text),
            member.case_hash
        ));
    }
    let case = Case::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let resumed = skip_finished && folder.join("checkpoint.json").exists();
    let opts = RunOptions {
        out: Some(&folder),
        progress: false,
        interrupt,
        resume: resumed,
        threads: None,
        allow_large: false,
    };
    let started = std::time::Instant::now();
    let outcome = match run_case(&case, &opts) {
        Ok((_, r)) => Outcome {
            cycles: r.cycles(),
            stop: r.stop.name().to_string(),
            life: r.cycles_to_stiffness(
                case.stop.stiffness_ratio.unwrap_or(DEFAULT_LIFE_RATIO),
                case.stop.reference_cycle,
            ),
            crack_length: r.history.last().map_or(0.0, |h| h.crack_length),
            solves: r.solves,
        },
        Err(Failure::Input(e)) => Outcome::failed(format!("input: {e}")),
        Err(e) => Outcome::failed(format!("failed: {e}")),
    };
    let record = MemberRecord {
        index: member.index,
        host: host(),
        stop_reason: outcome.stop.clone(),
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    let json = serde_json::to_string_pretty(&record).map_err(|e| e.to_string())?;
    write_atomic(&folder.join("member.json"), &(json + "\n"))
        .map_err(|e| format!("{}: {e}", folder.display()))?;
    Ok(MemberRun::Ran { outcome, resumed })
}

/// The members' outcomes read back from their folders (None: not
/// finished).
pub fn collect(dir: &Path, manifest: &Manifest) -> Vec<Option<Outcome>> {
    manifest
        .members
        .iter()
        .map(|m| finished(&dir.join(&m.folder)))
        .collect()
}

/// Writes `dir/sweep.json`: the version, the base case's hash, and per
/// member its folder, stop reason, wall time and host (from its
/// `member.json`; null where it has not run).
pub fn write_provenance(dir: &Path, manifest: &Manifest) -> std::io::Result<()> {
    let members: Vec<serde_json::Value> = manifest
        .members
        .iter()
        .map(|m| {
            let record: Option<MemberRecord> =
                std::fs::read_to_string(dir.join(&m.folder).join("member.json"))
                    .ok()
                    .and_then(|t| serde_json::from_str(&t).ok());
            serde_json::json!({
                "index": m.index,
                "folder": m.folder,
                "values": m.values,
                "case_hash": m.case_hash,
                "stop_reason": record.as_ref().map(|r| r.stop_reason.clone()),
                "wall_time_s": record.as_ref().map(|r| r.wall_time_s),
                "host": record.as_ref().map(|r| r.host.clone()),
            })
        })
        .collect();
    let json = serde_json::json!({
        "demfat_version": env!("CARGO_PKG_VERSION"),
        "manifest_version": manifest.demfat_version,
        "case_hash": manifest.case_hash,
        "members": members,
    });
    let text = serde_json::to_string_pretty(&json).map_err(std::io::Error::other)?;
    write_atomic(&dir.join("sweep.json"), &(text + "\n"))
}

/// The members of the plan in `dir`, their cases read back from their
/// `case.toml` (for the tables and figures of [`collect`]'s outcomes).
pub fn members(dir: &Path, manifest: &Manifest) -> Result<Vec<Member>, String> {
    manifest
        .members
        .iter()
        .map(|m| {
            let path = dir.join(&m.folder).join("case.toml");
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("{}: cannot read the member's case: {e}", path.display()))?;
            let case = Case::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))?;
            Ok(Member {
                values: m.values.clone(),
                case,
                text,
                folder: m.folder.clone(),
            })
        })
        .collect()
}
