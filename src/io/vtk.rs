//! ParaView output (`[output] vtk = true`): one VTK XML PolyData file per
//! output cycle, `vtk/cycle_NNNNNN.vtp`, written with vtkio, and the time
//! series `history.pvd` that ParaView opens as one data set.
//!
//! Points are the particle centres (reference positions, m) with point data
//! `displacement` (m, 3 components, z = 0), `rotation` (rad) and `damage`
//! (mean of the particle's contacts, broken = 1). Cells are the contacts as
//! two-point lines with cell data `damage` (D), `y` (Y of the L2R law),
//! `equivalent_strain` (ε̄ at the peak, -), `broken` and `tip` (0/1; a tip by
//! SPEC §5's rule with the rates of this state).
//!
//! Files are written at the cycles the history writes (`output.every`), and
//! the last state always.

use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataSet, IOBuffer, PolyDataPiece, Version, VertexNumbers, Vtk,
};

use crate::drive::history::HistoryRow;
use crate::drive::observer::{Observer, ObserverState};
use crate::fracture::growth::Growth;
use crate::io::outputs::Cadence;
use crate::io::plot::map::particle_damage;
use crate::lattice::ids::ContactId;
use crate::model::state::DamageState;
use crate::model::{Model, Peak};

/// The contact data of one state, enough to write its file later.
struct Frame {
    cycle: u64,
    state: DamageState,
    u: Vec<f64>,
    strain: Vec<f64>,
    tip: Vec<bool>,
}

/// Writes the `.vtp` files and the `.pvd` series.
pub struct VtkSeries {
    dir: PathBuf,
    cadence: Cadence,
    pending: Option<Frame>,
    written: Vec<(u64, String)>,
}

impl VtkSeries {
    /// Into `dir` (files under `dir/vtk`), at most every `every` cycles.
    pub fn new(dir: &Path, every: u64) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir.join("vtk"))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            cadence: Cadence::new(every),
            pending: None,
            written: Vec::new(),
        })
    }

    fn write(&mut self, model: &Model, frame: &Frame) -> std::io::Result<()> {
        let name = format!("vtk/cycle_{:06}.vtp", frame.cycle);
        polydata(model, frame)
            .export(self.dir.join(&name))
            .map_err(|e| std::io::Error::other(format!("writing {name}: {e}")))?;
        self.cadence.last_written = Some(frame.cycle);
        self.written.push((frame.cycle, name));
        Ok(())
    }
}

fn polydata(model: &Model, frame: &Frame) -> Vtk {
    let l = &model.lattice;
    let np = l.particles.len();
    let points: Vec<f64> = (0..np)
        .flat_map(|p| [l.particles.x[p], l.particles.y[p], 0.0])
        .collect();
    let displacement: Vec<f64> = (0..np)
        .flat_map(|p| [frame.u[3 * p], frame.u[3 * p + 1], 0.0])
        .collect();
    let rotation: Vec<f64> = (0..np).map(|p| frame.u[3 * p + 2]).collect();
    let cs = &l.contacts;
    let nc = cs.len();
    let connectivity: Vec<u64> = (0..nc)
        .flat_map(|c| [cs.i[c].idx() as u64, cs.j[c].idx() as u64])
        .collect();
    let offsets: Vec<u64> = (1..=nc as u64).map(|k| 2 * k).collect();
    let flag =
        |v: &[bool]| -> IOBuffer { IOBuffer::I32(v.iter().map(|b| i32::from(*b)).collect()) };
    let s = &frame.state;
    Vtk {
        version: Version::new((1, 0)),
        byte_order: ByteOrder::LittleEndian,
        title: format!("demfat, cycle {}", frame.cycle),
        file_path: None,
        data: DataSet::inline(PolyDataPiece {
            points: points.into(),
            verts: None,
            lines: Some(VertexNumbers::XML {
                connectivity,
                offsets,
            }),
            polys: None,
            strips: None,
            data: Attributes {
                point: {
                    let mut point = vec![
                        Attribute::generic("displacement", 3).with_data(displacement),
                        Attribute::generic("rotation", 1).with_data(rotation),
                        Attribute::generic("damage", 1).with_data(particle_damage(l, s)),
                    ];
                    // The phase of each disc (1: in an aggregate).
                    if let Some(phase) = &model.factors.aggregate {
                        point.push(Attribute::generic("aggregate", 1).with_data(flag(phase)));
                    }
                    point
                },
                cell: {
                    let mut cell = vec![
                        Attribute::generic("damage", 1).with_data(s.damage.clone()),
                        Attribute::generic("y", 1).with_data(s.y.clone()),
                        Attribute::generic("equivalent_strain", 1).with_data(frame.strain.clone()),
                        Attribute::generic("broken", 1).with_data(flag(&s.broken)),
                        Attribute::generic("tip", 1).with_data(flag(&frame.tip)),
                    ];
                    // The mesostructure's factors, where a field sets them.
                    let f = &model.factors;
                    for (name, values) in [
                        ("young_factor", &f.young),
                        ("damage_c_factor", &f.damage_c),
                        ("paris_c_factor", &f.paris_c),
                    ] {
                        if let Some(v) = values {
                            cell.push(Attribute::generic(name, 1).with_data(v.clone()));
                        }
                    }
                    cell
                },
            },
        }),
    }
}

/// Tips of `state` by SPEC §5's rule, with dD/dN over the next cycle from
/// the damage rates of `peak`.
fn tips(model: &Model, state: &DamageState, peak: &Peak) -> Vec<bool> {
    let after: Vec<f64> = state
        .y
        .iter()
        .zip(&peak.rates)
        .map(|(y, r)| y + r)
        .collect();
    let rate_d = Growth::damage_rates(|c| model.l2r_of(c), &state.damage, &after, 1);
    (0..state.y.len())
        .map(|c| {
            !state.broken[c] && Growth::is_tip(model, state, &rate_d, ContactId::from_usize(c))
        })
        .collect()
}

impl Observer for VtkSeries {
    /// Writes the last state if it was not written, then the `.pvd`.
    fn finish(&mut self, model: &Model) -> std::io::Result<()> {
        if let Some(frame) = self.pending.take() {
            self.write(model, &frame)?;
        }
        let mut text = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (cycle, file) in &self.written {
            text.push_str(&format!(
                "    <DataSet timestep=\"{cycle}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"
            ));
        }
        text.push_str("  </Collection>\n</VTKFile>\n");
        let path = self.dir.join("history.pvd");
        super::write_atomic(&path, &text)
    }

    fn save(&mut self) -> std::io::Result<ObserverState> {
        Ok(ObserverState::Series {
            last_written: self.cadence.last_written,
            written: self.written.clone(),
        })
    }

    fn restore(&mut self, saved: &ObserverState) -> std::io::Result<()> {
        let ObserverState::Series {
            last_written,
            written,
        } = saved
        else {
            return Err(crate::io::outputs::mismatch("the VTK series"));
        };
        self.cadence.last_written = *last_written;
        self.written.clone_from(written);
        self.pending = None;
        // Files the interrupted run wrote after the checkpoint go: the
        // resumed run writes its own.
        let keep: std::collections::HashSet<&str> =
            self.written.iter().map(|(_, f)| f.as_str()).collect();
        for entry in std::fs::read_dir(self.dir.join("vtk"))? {
            let name = format!("vtk/{}", entry?.file_name().to_string_lossy());
            if name.ends_with(".vtp") && !keep.contains(name.as_str()) {
                std::fs::remove_file(self.dir.join(&name))?;
            }
        }
        Ok(())
    }

    fn record(
        &mut self,
        row: &HistoryRow,
        model: &Model,
        state: &DamageState,
        peak: &Peak,
    ) -> std::io::Result<()> {
        let frame = Frame {
            cycle: row.cycle,
            state: state.clone(),
            u: peak.u.clone(),
            strain: peak.strains.plus.clone(),
            tip: tips(model, state, peak),
        };
        if self.cadence.due(row.cycle) {
            self.pending = None;
            self.write(model, &frame)
        } else {
            self.pending = Some(frame);
            Ok(())
        }
    }
}
