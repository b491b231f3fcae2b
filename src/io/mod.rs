//! What a run writes: the CSV outputs and the summary ([`outputs`]), the
//! ParaView series ([`vtk`]) and the figures ([`plot`]).

pub mod outputs;
pub mod plot;
pub mod vtk;

/// Writes `text` to `path` through `path.tmp` renamed onto it, so that a
/// reader never sees half a file (atomic on one file system).
pub fn write_atomic(path: &std::path::Path, text: &str) -> std::io::Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    std::fs::write(&tmp, text)?;
    std::fs::rename(tmp, path)
}
