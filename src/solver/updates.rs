//! Factorisation reuse and updates: a solve may use an older factorisation,
//! corrected exactly for the contacts that changed ([`crate::solver::low_rank`])
//! and iterated with conjugate gradients for the rest ([`crate::solver::pcg`]);
//! the updates ([`Reuse::updates`]) correct for every changed contact and
//! refactorise when that would cost more than half a factorisation.

use std::time::Instant;

use super::error::SolveError;
use super::low_rank::Column;
use super::pattern::{contact_dofs, symmetric_multiply};
use super::pcg;
use super::quasi_static::QuasiStatic;
use super::reuse::{Preconditioner, Reuse};
use crate::lattice::Lattice;
use crate::laws::contact::{ContactFrame, ContactLaw};

impl QuasiStatic {
    /// Multiply-adds that the update of a solve may cost (half a
    /// factorisation's): the forward substitutions of the new columns
    /// (`super::projection`), their products with the older ones, and the
    /// LU of `I + C G`. A solve whose update would cost more refactorises.
    /// Deterministic (it depends on the factor's structure and on where
    /// the changed contacts are only), so the choice between an update and
    /// a refactorisation does not depend on the machine.
    pub fn update_budget(&self) -> f64 {
        self.update_budget
    }

    /// Turns factorisation reuse on (`Some`) or off.
    pub fn set_reuse(&mut self, reuse: Option<Reuse>) {
        self.reuse = reuse;
        self.current = None;
        self.before_last = None;
    }

    /// With reuse: the factorisation as it was before the last solve, so
    /// that a resumed run repeats that solve bit for bit.
    pub fn preconditioner_before_last_solve(&self) -> Option<&Preconditioner> {
        self.before_last.as_ref()
    }

    /// Back to a [`Self::preconditioner_before_last_solve`] of a checkpoint
    /// (after the anchors and ground springs are restored): its matrix is
    /// factorised again (not a solve); None forgets the factorisation in
    /// use, as before a run's first solve.
    ///
    /// # Errors
    /// When that matrix is singular (it was not when it was saved).
    pub fn resume_preconditioner(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        saved: Option<&Preconditioner>,
    ) -> Result<(), SolveError> {
        let Some(saved) = saved else {
            self.current = None;
            return Ok(());
        };
        if self.reuse.is_none() {
            return Ok(());
        }
        self.assemble(lattice, law, &saved.factors);
        self.factorize()?;
        self.forget_tracked();
        for group in &saved.tracked {
            self.track(lattice, group, true);
        }
        self.current = Some(Preconditioner {
            stale: saved.stale || saved.ground != self.ground,
            ..saved.clone()
        });
        Ok(())
    }

    /// Empties the low-rank correction (a new factorisation).
    pub(super) fn forget_tracked(&mut self) {
        self.low_rank.clear();
        self.tracked.iter_mut().for_each(|t| *t = false);
    }

    /// Adds `contacts` to the low-rank correction: the forward
    /// substitution of their `b_n`, `b_t` on the reduced DOF. Unless
    /// `forced` (a checkpoint's replay), false and nothing added when that
    /// would cost more than [`Self::update_budget`] or store more than the
    /// factor.
    pub(super) fn track(&mut self, lattice: &Lattice, contacts: &[u32], forced: bool) -> bool {
        let mut columns = Vec::with_capacity(2 * contacts.len());
        for &c in contacts {
            let c = c as usize;
            let frame = ContactFrame::of(lattice, c);
            let g = contact_dofs(lattice, &self.dofs, c);
            for b in [frame.b_normal(), frame.b_tangent()] {
                let column: Column = g
                    .iter()
                    .zip(b)
                    .filter_map(|(row, v)| row.map(|row| (row, v)))
                    .filter(|&(_, v)| v != 0.0)
                    .collect();
                columns.push(column);
            }
        }
        let start = Instant::now();
        let k = columns.len();
        let reaches = self.factor.reach(columns);
        let rank = (self.low_rank.rank() + k) as f64;
        let cost =
            reaches.work() + (k * reaches.rows()) as f64 * rank + 2.0 / 3.0 * rank * rank * rank;
        let stored = self.low_rank.stored() + k * reaches.rows();
        if !forced && (cost > self.update_budget || stored > self.factor_nnz()) {
            self.timings.solve += start.elapsed();
            return false;
        }
        let parts = self.factor.project(&reaches);
        self.low_rank.extend(k, parts);
        for &c in contacts {
            self.tracked[c as usize] = true;
        }
        self.timings.solve += start.elapsed();
        true
    }

    /// Conjugate gradients on the assembled system preconditioned by the
    /// current factorisation, corrected exactly for the contacts whose
    /// stiffness moved most since ([`Reuse::track`]); None when reuse is
    /// off, the factor is stale, the correction would grow past its size,
    /// or the iteration failed (the factor is then stale).
    pub(super) fn iterate(
        &mut self,
        lattice: &Lattice,
        law: &ContactLaw,
        stiffness_factor: &[f64],
    ) -> Option<Vec<f64>> {
        let reuse = self.reuse?;
        let current = self.current.as_mut().filter(|p| !p.stale)?;
        let new: Vec<u32> = (0..stiffness_factor.len())
            .filter(|&c| {
                let (s, s0) = (stiffness_factor[c], current.factors[c]);
                !self.tracked[c] && (s - s0).abs() > reuse.track * s
            })
            .map(|c| c as u32)
            .collect();
        if self.low_rank.rank() + 2 * new.len() > reuse.max_columns {
            current.stale = true;
            return None;
        }
        if !new.is_empty() {
            if !self.track(lattice, &new, false) {
                self.mark_stale();
                return None;
            }
            self.current.as_mut()?.tracked.push(new);
        }
        let current = self.current.as_mut()?;
        let (kn, kt) = (law.springs.kn, law.springs.kt);
        let weights: Vec<f64> = current
            .tracked
            .iter()
            .flatten()
            .flat_map(|&c| {
                let ds = stiffness_factor[c as usize] - current.factors[c as usize];
                [ds * kn, ds * kt]
            })
            .collect();
        if self.low_rank.set_weights(&weights).is_err() {
            current.stale = true;
            return None;
        }
        let start = Instant::now();
        let (factor, low_rank) = (&mut self.factor, &self.low_rank);
        let (col_ptr, row_idx, values) = (&self.col_ptr, &self.row_idx, &self.values);
        let result = pcg::solve(
            &self.rhs,
            |x, y| symmetric_multiply(col_ptr, row_idx, values, x, y),
            |r| factor.solve_corrected(r, low_rank),
            reuse.tolerance,
            reuse.max_iterations,
        );
        self.timings.iterations += start.elapsed();
        match result {
            Ok(solution) => {
                self.iterations += solution.iterations as u64;
                current.stale = solution.iterations > reuse.refactor_after;
                Some(solution.x)
            }
            Err(_) => {
                self.iterations += reuse.max_iterations as u64;
                current.stale = true;
                None
            }
        }
    }
}
