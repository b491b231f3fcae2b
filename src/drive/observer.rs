//! Observers: what the run loop feeds every solved state, rupture and the
//! end of the run to (the outputs), and the typed state each of them keeps
//! in a checkpoint.

use serde::{Deserialize, Serialize};

use crate::drive::history::HistoryRow;
use crate::fracture::growth::Rupture;
use crate::model::state::DamageState;
use crate::model::{Model, Peak};

/// What an observer keeps in a checkpoint, taken before a row is recorded
/// (so that a resumed run records that row again).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverState {
    /// Nothing to keep (the observer writes nothing that a resume must cut).
    Stateless,
    /// An append-only file: its length, bytes.
    File {
        /// Bytes written so far.
        bytes: u64,
    },
    /// A file written at a cadence: its length, the cycle last written and
    /// the row held back for the end of the run.
    Cadenced {
        /// Bytes written so far.
        bytes: u64,
        /// The cycle last written.
        last_written: Option<u64>,
        /// The row the cadence skipped (written at the end if it is the last).
        pending: Option<HistoryRow>,
    },
    /// A series of files: the cycle last written and the files so far
    /// (cycle, path relative to the output folder).
    Series {
        /// The cycle last written.
        last_written: Option<u64>,
        /// Files written so far.
        written: Vec<(u64, String)>,
    },
}

/// Receives every solved state of a run, in order.
pub trait Observer: Send {
    /// Called once per history row.
    fn record(
        &mut self,
        row: &HistoryRow,
        model: &Model,
        state: &DamageState,
        peak: &Peak,
    ) -> std::io::Result<()>;

    /// Called once per contact rupture, before the row of its cycle.
    fn rupture(&mut self, _rupture: &Rupture) -> std::io::Result<()> {
        Ok(())
    }

    /// Called now and then while a long cycle is integrated (explicit mode):
    /// `fraction` of cycle `cycle` is done.
    fn within_cycle(&mut self, _cycle: u64, _fraction: f64) {}

    /// Called once when the run ends (not after an error): write what was
    /// held back.
    fn finish(&mut self, _model: &Model) -> std::io::Result<()> {
        Ok(())
    }

    /// The observer's state for a checkpoint.
    fn save(&mut self) -> std::io::Result<ObserverState> {
        Ok(ObserverState::Stateless)
    }

    /// Back to a state of [`Self::save`].
    fn restore(&mut self, _saved: &ObserverState) -> std::io::Result<()> {
        Ok(())
    }
}

/// Every observer's [`Observer::save`], in order.
pub(crate) fn save_all(observers: &mut [&mut dyn Observer]) -> std::io::Result<Vec<ObserverState>> {
    observers.iter_mut().map(|o| o.save()).collect()
}
