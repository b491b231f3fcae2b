//! Per-contact damage state: the integrated variable Y, the damage D it
//! gives, and whether the contact is broken.

use crate::laws::damage::L2r;

/// Stiffness factor `1 - D` kept by an intact contact at `D = 1`. Without a
/// crack-growth law such a contact stays in place fully damaged; this
/// residual (1e-6 of its undamaged stiffness) keeps discs that lose all their
/// other contacts attached, so the matrix stays positive definite.
pub const RESIDUAL_STIFFNESS: f64 = 1e-6;

/// Damage state of every contact.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DamageState {
    /// L2R variable `Y = D^(1-α)/(1-α)` of each contact.
    pub y: Vec<f64>,
    /// Damage D of each contact, in [0, 1].
    pub damage: Vec<f64>,
    /// Broken contacts carry nothing and have left the lattice.
    pub broken: Vec<bool>,
}

impl DamageState {
    /// Undamaged state of `contacts` contacts.
    pub fn undamaged(contacts: usize) -> Self {
        Self {
            y: vec![0.0; contacts],
            damage: vec![0.0; contacts],
            broken: vec![false; contacts],
        }
    }

    /// Sets `Y` of contact `c` and updates its damage.
    #[inline]
    pub fn set_y(&mut self, law: &L2r, c: usize, y: f64) {
        self.y[c] = y;
        self.damage[c] = law.damage(y);
    }

    /// Stiffness factor `1 - D` of each contact: 0 for broken ones, and
    /// at least [`RESIDUAL_STIFFNESS`] for intact ones (a fully damaged
    /// contact that is not broken keeps the matrix positive definite).
    pub fn stiffness_factors(&self) -> Vec<f64> {
        self.damage
            .iter()
            .zip(&self.broken)
            .map(|(d, b)| {
                if *b {
                    0.0
                } else {
                    (1.0 - d).max(RESIDUAL_STIFFNESS)
                }
            })
            .collect()
    }

    /// Whether an intact contact has reached `D = 1` (an event to resolve).
    pub fn has_failed_intact(&self) -> bool {
        self.damage
            .iter()
            .zip(&self.broken)
            .any(|(d, b)| *d >= 1.0 && !b)
    }

    /// Intact contacts at `D = 1` (fully damaged, not broken).
    pub fn failed_count(&self) -> usize {
        self.damage
            .iter()
            .zip(&self.broken)
            .filter(|(d, b)| **d >= 1.0 && !**b)
            .count()
    }

    /// Number of broken contacts.
    pub fn broken_count(&self) -> usize {
        self.broken.iter().filter(|b| **b).count()
    }

    /// Mean and largest damage of the intact contacts.
    pub fn damage_stats(&self) -> (f64, f64) {
        let (mut sum, mut max, mut n) = (0.0, 0.0f64, 0usize);
        for (d, b) in self.damage.iter().zip(&self.broken) {
            if !b {
                sum += d;
                max = max.max(*d);
                n += 1;
            }
        }
        (if n > 0 { sum / n as f64 } else { 0.0 }, max)
    }
}
