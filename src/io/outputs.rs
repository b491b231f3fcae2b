//! Outputs of a run, as observers fed by the driver: `history.csv` and
//! `summary.json` (SPEC §8). The physics never touches files.
//!
//! `history.csv` columns and units: `cycle` (cycles), `stiffness_ratio` (-),
//! `damage_mean` (-), `damage_max` (-), `crack_length` (m), `broken` (contacts), `failed` (intact contacts at D = 1), `resets` (contacts reset from D = 1 to 0 so far),
//! `solves` (count), `jump` (cycles of the step that led to the row),
//! `substeps` (count: solves within cycles so far), `block` (with a load
//! history: the block of the row's last cycle, from 1), then
//! the response: `reaction_n` (N, imposed strain), `platen_displacement_m`
//! (m, imposed stress), `head_displacement_m` (m, imposed force) or
//! `head_force_n` (N, imposed displacement); then one column per probe,
//! named after it (m or Pa).
//! Each row is flushed as it is written, so an interrupted run loses nothing.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use crate::case::specimen::ProbeKind;
use crate::case::Case;
use crate::drive::history::HistoryRow;
use crate::drive::observer::{Observer, ObserverState};
use crate::model::state::DamageState;
use crate::model::{Model, Peak};

/// Column names of `history.csv` with their units: the fixed ones, the
/// response of `case`'s control, then one per probe (its name; m for a
/// displacement or an opening, Pa for a stress).
pub fn history_columns(case: &Case) -> Vec<(String, &'static str)> {
    let mut cols: Vec<(String, &'static str)> = [
        ("cycle", "cycles"),
        ("stiffness_ratio", "-"),
        ("damage_mean", "-"),
        ("damage_max", "-"),
        ("crack_length", "m"),
        ("broken", "contacts"),
        ("failed", "contacts"),
        ("resets", "contacts"),
        ("solves", "count"),
        ("jump", "cycles"),
        ("substeps", "count"),
    ]
    .into_iter()
    .map(|(n, u)| (n.to_string(), u))
    .collect();
    if case.loading.schedule.is_some() {
        cols.push(("block".into(), "index"));
    }
    let (name, unit) = case.loading.control.response_column();
    cols.push((name.into(), unit));
    for p in &case.specimen.probes {
        let unit = match p.kind {
            ProbeKind::Stress { .. } => "Pa",
            ProbeKind::Displacement { .. } | ProbeKind::Opening { .. } => "m",
        };
        cols.push((p.name.clone(), unit));
    }
    cols
}

/// When a per-row output is due: at the first row, then at most every
/// `every` cycles (the last row is written by the output's `finish`). Shared
/// by `history.csv` and the VTK series, so both write the same cycles.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Cadence {
    every: u64,
    /// The cycle last written.
    pub last_written: Option<u64>,
}

impl Cadence {
    /// At most every `every` cycles.
    pub fn new(every: u64) -> Self {
        Self {
            every,
            last_written: None,
        }
    }

    /// Whether the row of `cycle` is due.
    pub fn due(&self, cycle: u64) -> bool {
        self.last_written
            .is_none_or(|last| cycle >= last + self.every)
    }
}

/// Writes `history.csv`, a row at most every `every` cycles and always the
/// undamaged one; [`HistoryCsv::finish`] adds the last row if it was skipped.
pub struct HistoryCsv {
    writer: csv::Writer<BufWriter<File>>,
    cadence: Cadence,
    pending: Option<HistoryRow>,
}

/// Opens `path` to continue it after a checkpoint (its length is set by
/// the observer's `restore`), or creates it.
fn open_output(path: &Path, resume: bool) -> std::io::Result<File> {
    if resume {
        std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
    } else {
        File::create(path)
    }
}

/// The current length of a flushed csv writer's file, bytes.
fn written_bytes(w: &mut csv::Writer<BufWriter<File>>) -> std::io::Result<u64> {
    // Flushes through the BufWriter into the file.
    w.flush()?;
    w.get_ref().get_ref().metadata().map(|m| m.len())
}

/// Cuts the file of `w` to `bytes` and continues writing at its end.
fn truncate_to(w: &mut csv::Writer<BufWriter<File>>, bytes: u64) -> std::io::Result<()> {
    use std::io::{Seek, SeekFrom};
    w.flush()?;
    let mut file: &File = w.get_ref().get_ref();
    if file.metadata()?.len() < bytes {
        return Err(std::io::Error::other(
            "the output file is shorter than at the checkpoint: it was changed after the run",
        ));
    }
    file.set_len(bytes)?;
    file.seek(SeekFrom::End(0))?;
    Ok(())
}

/// A checkpoint whose observer states are not those of this run's outputs.
pub(crate) fn mismatch(file: &str) -> std::io::Error {
    std::io::Error::other(format!(
        "the checkpoint does not hold the state of {file}: run without --resume to start again"
    ))
}

impl HistoryCsv {
    /// Creates `path` and writes the header (with `resume`: opens it as it
    /// is, for [`Observer::restore`]).
    pub fn create(path: &Path, case: &Case, every: u64, resume: bool) -> std::io::Result<Self> {
        let mut writer = csv::Writer::from_writer(BufWriter::new(open_output(path, resume)?));
        if !resume {
            writer.write_record(history_columns(case).iter().map(|(n, _)| n.as_str()))?;
            writer.flush()?;
        }
        Ok(Self {
            writer,
            cadence: Cadence::new(every),
            pending: None,
        })
    }

    fn write(&mut self, r: &HistoryRow) -> std::io::Result<()> {
        let mut fixed = vec![
            r.cycle.to_string(),
            r.stiffness_ratio.to_string(),
            r.damage_mean.to_string(),
            r.damage_max.to_string(),
            r.crack_length.to_string(),
            r.broken.to_string(),
            r.failed.to_string(),
            r.resets.to_string(),
            r.solves.to_string(),
            r.jump.to_string(),
            r.substeps.to_string(),
        ];
        if let Some(b) = r.block {
            fixed.push(b.to_string());
        }
        fixed.push(r.response.to_string());
        let probes = r.probes.iter().map(|v| v.to_string());
        self.writer.write_record(fixed.into_iter().chain(probes))?;
        self.writer.flush()?;
        self.cadence.last_written = Some(r.cycle);
        Ok(())
    }
}

impl Observer for HistoryCsv {
    fn save(&mut self) -> std::io::Result<ObserverState> {
        Ok(ObserverState::Cadenced {
            bytes: written_bytes(&mut self.writer)?,
            last_written: self.cadence.last_written,
            pending: self.pending.clone(),
        })
    }

    fn restore(&mut self, saved: &ObserverState) -> std::io::Result<()> {
        let ObserverState::Cadenced {
            bytes,
            last_written,
            pending,
        } = saved
        else {
            return Err(mismatch("history.csv"));
        };
        truncate_to(&mut self.writer, *bytes)?;
        self.cadence.last_written = *last_written;
        self.pending = pending.clone();
        Ok(())
    }

    fn finish(&mut self, _: &Model) -> std::io::Result<()> {
        if let Some(r) = self.pending.take() {
            self.write(&r)?;
        }
        Ok(())
    }

    fn record(
        &mut self,
        row: &HistoryRow,
        _: &Model,
        _: &DamageState,
        _: &Peak,
    ) -> std::io::Result<()> {
        if self.cadence.due(row.cycle) {
            self.pending = None;
            self.write(row)
        } else {
            self.pending = Some(row.clone());
            Ok(())
        }
    }
}

/// Progress on stderr: cycle, cycles/s, ETA against `stop.max_cycles`,
/// stiffness ratio, crack length. A bar on a terminal; elsewhere (a
/// notebook, a log file) a plain line every [`Progress::LINE_SECONDS`]
/// and one at the end.
pub struct Progress {
    bar: Option<indicatif::ProgressBar>,
    /// The message of the last row.
    last: String,
    /// The last row's cycle, and `stop.max_cycles`.
    cycle: u64,
    max_cycles: u64,
    /// When the run started, and when the last plain line was written.
    started: std::time::Instant,
    line_written: std::time::Instant,
}

impl Progress {
    /// Seconds between two plain progress lines.
    pub const LINE_SECONDS: f64 = 2.0;

    /// Progress towards `max_cycles`.
    pub fn new(max_cycles: u64) -> Self {
        let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
            let bar = indicatif::ProgressBar::new(max_cycles);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:30} cycle {pos}/{len}  {per_sec}  ETA {eta}  {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        });
        let now = std::time::Instant::now();
        Self {
            bar,
            last: String::new(),
            cycle: 0,
            max_cycles,
            started: now,
            line_written: now,
        }
    }

    fn line(&mut self) {
        let rate = self.cycle as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        eprintln!(
            "cycle {}/{}  {rate:.1} cycles/s  {}",
            self.cycle, self.max_cycles, self.last
        );
        self.line_written = std::time::Instant::now();
    }
}

impl Observer for Progress {
    fn record(
        &mut self,
        row: &HistoryRow,
        _: &Model,
        _: &DamageState,
        _: &Peak,
    ) -> std::io::Result<()> {
        self.last = format!(
            "stiffness {:.4}  crack {:.1} mm  solves {}",
            row.stiffness_ratio,
            row.crack_length * 1e3,
            row.solves
        );
        self.cycle = row.cycle;
        match &self.bar {
            Some(bar) => {
                bar.set_position(row.cycle);
                bar.set_message(self.last.clone());
            }
            None if self.line_written.elapsed().as_secs_f64() >= Self::LINE_SECONDS => self.line(),
            None => {}
        }
        Ok(())
    }

    fn finish(&mut self, _: &Model) -> std::io::Result<()> {
        match &self.bar {
            Some(bar) => bar.abandon(),
            None => self.line(),
        }
        Ok(())
    }

    fn within_cycle(&mut self, cycle: u64, fraction: f64) {
        if let Some(bar) = &self.bar {
            bar.set_message(format!(
                "{}  (cycle {cycle}: {:.0} %)",
                self.last,
                100.0 * fraction
            ));
        }
    }
}

/// Writes `events.csv`, one row per contact rupture, flushed as it comes:
/// `cycle` (cycles), `contact` (index), `x`, `y` (m, midpoint),
/// `crack_length` (m, after the rupture), `delta_g` (J/m²), `delta_k`
/// (Pa·√m), `dadn` (m/cycle, `c ΔK^m`).
pub struct EventsCsv {
    writer: csv::Writer<BufWriter<File>>,
}

impl EventsCsv {
    /// Creates `path` and writes the header (with `resume`: opens it as it
    /// is, for [`Observer::restore`]).
    pub fn create(path: &Path, resume: bool) -> std::io::Result<Self> {
        let mut writer = csv::Writer::from_writer(BufWriter::new(open_output(path, resume)?));
        if resume {
            return Ok(Self { writer });
        }
        writer.write_record([
            "cycle",
            "contact",
            "x",
            "y",
            "crack_length",
            "delta_g",
            "delta_k",
            "dadn",
        ])?;
        writer.flush()?;
        Ok(Self { writer })
    }
}

impl Observer for EventsCsv {
    fn save(&mut self) -> std::io::Result<ObserverState> {
        Ok(ObserverState::File {
            bytes: written_bytes(&mut self.writer)?,
        })
    }

    fn restore(&mut self, saved: &ObserverState) -> std::io::Result<()> {
        let ObserverState::File { bytes } = saved else {
            return Err(mismatch("events.csv"));
        };
        truncate_to(&mut self.writer, *bytes)
    }

    fn record(
        &mut self,
        _: &HistoryRow,
        _: &Model,
        _: &DamageState,
        _: &Peak,
    ) -> std::io::Result<()> {
        Ok(())
    }

    fn rupture(&mut self, r: &crate::fracture::growth::Rupture) -> std::io::Result<()> {
        self.writer.write_record([
            r.cycle.to_string(),
            r.contact.0.to_string(),
            r.x.to_string(),
            r.y.to_string(),
            r.crack_length.to_string(),
            r.delta_g.to_string(),
            r.delta_k.to_string(),
            r.dadn.to_string(),
        ])?;
        self.writer.flush()
    }
}

/// Writes the damage field at the listed cycles, `damage_NNNNNN.csv`:
/// `contact` (index), `x`, `y` (m, midpoint), `damage` (-), `broken` (0/1).
/// With damage maps on, also `damage_map_NNNNNN.png` at the `maps` cycles.
pub struct Snapshots {
    dir: std::path::PathBuf,
    cycles: Vec<u64>,
    maps: Vec<u64>,
}

impl Snapshots {
    /// Snapshots of `cycles` and damage maps of `maps` into `dir`.
    pub fn new(dir: &Path, cycles: Vec<u64>, maps: Vec<u64>) -> Self {
        Self {
            dir: dir.to_path_buf(),
            cycles,
            maps,
        }
    }
}

impl Observer for Snapshots {
    fn record(
        &mut self,
        row: &HistoryRow,
        model: &Model,
        state: &DamageState,
        _: &Peak,
    ) -> std::io::Result<()> {
        if self.maps.contains(&row.cycle) {
            crate::io::plot::map::write_damage_map(
                &self.dir.join(format!("damage_map_{:06}.png", row.cycle)),
                model,
                state,
                row.cycle,
            )?;
        }
        if !self.cycles.contains(&row.cycle) {
            return Ok(());
        }
        let path = self.dir.join(format!("damage_{:06}.csv", row.cycle));
        let mut w = csv::Writer::from_writer(BufWriter::new(File::create(path)?));
        w.write_record(["contact", "x", "y", "damage", "broken"])?;
        for c in 0..state.damage.len() {
            let m = model
                .lattice
                .midpoint(crate::lattice::ids::ContactId::from_usize(c));
            w.write_record([
                c.to_string(),
                m[0].to_string(),
                m[1].to_string(),
                state.damage[c].to_string(),
                u8::from(state.broken[c]).to_string(),
            ])?;
        }
        w.flush()
    }
}
