//! Unit tier: the assembled stiffness is the derivative of the internal
//! forces, and the sparse Cholesky solves the reduced system.

use approx::assert_relative_eq;
use demfat::lattice::{Lattice, PlateSpec};
use demfat::laws::contact::{gather, ContactFrame, ContactLaw};
use demfat::laws::material::{Elastic, Springs};
use demfat::model::boundary::{Control, DofMap, Slot};
use demfat::solver::quasi_static::{QuasiStatic, Split};

fn setup(control: Control) -> (Lattice, ContactLaw, QuasiStatic, Vec<f64>) {
    setup_plate(control, [0.024, 0.03], Split::Auto)
}

/// [`setup`] for a plate of `size` (width, height; m) and a factorisation
/// split as asked.
fn setup_plate(
    control: Control,
    size: [f64; 2],
    split: Split,
) -> (Lattice, ContactLaw, QuasiStatic, Vec<f64>) {
    let l = Lattice::rectangle(&PlateSpec {
        width: size[0],
        height: size[1],
        diameter: 0.002,
    })
    .unwrap();
    let law = ContactLaw {
        springs: Springs::from_elastic(
            Elastic {
                young: 30e9,
                poisson: 0.2,
            },
            0.002,
        ),
    };
    let dofs = DofMap::plate(
        &l,
        control,
        if control == Control::Strain {
            1e-4
        } else {
            1e6
        },
        0.002,
    );
    let solver = QuasiStatic::with_split(&l, dofs, split).unwrap();
    // A damage field that varies from contact to contact.
    let factors: Vec<f64> = (0..l.contacts.len())
        .map(|c| 1.0 - 0.6 * ((c * 37 % 101) as f64 / 101.0))
        .collect();
    (l, law, solver, factors)
}

/// Gradient of the total potential with respect to the full DOF vector.
fn gradient(l: &Lattice, law: &ContactLaw, factors: &[f64], u: &[f64]) -> Vec<f64> {
    let mut g = vec![0.0; u.len()];
    for c in 0..l.contacts.len() {
        let frame = ContactFrame {
            n: l.contacts.normal(demfat::lattice::ids::ContactId(c as u32)),
            radius: l.radius(),
        };
        let (i, j) = (l.contacts.i[c].idx(), l.contacts.j[c].idx());
        let gc = law.gradient(&frame, 1.0 - factors[c], &gather(u.as_chunks().0, i, j));
        for k in 0..3 {
            g[3 * i + k] += gc[k];
            g[3 * j + k] += gc[3 + k];
        }
    }
    g
}

/// Expands a reduced vector to the full one with zero prescribed values.
fn expand(slot: &[Slot], x: &[f64]) -> Vec<f64> {
    slot.iter()
        .map(|s| {
            if let Slot::Free(r) = s {
                x[*r as usize]
            } else {
                0.0
            }
        })
        .collect()
}

/// Restricts a full gradient to the reduced rows (tied DOF are summed).
fn restrict(slot: &[Slot], g: &[f64], n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    for (s, v) in slot.iter().zip(g) {
        if let Slot::Free(r) = s {
            out[*r as usize] += v;
        }
    }
    out
}

#[test]
fn assembled_k_is_the_derivative_of_the_internal_forces() {
    for control in [Control::Strain, Control::Stress] {
        let (l, law, mut solver, factors) = setup(control);
        solver.assemble(&l, &law, &factors);
        let n = solver.size();
        let slot = solver.dofs().slot.clone();
        let x: Vec<f64> = (0..n)
            .map(|k| 1e-6 * (((k * 7919) % 211) as f64 / 105.0 - 1.0))
            .collect();
        let dir: Vec<f64> = (0..n)
            .map(|k| 1e-7 * (((k * 104729) % 97) as f64 / 48.0 - 1.0))
            .collect();
        let h = 1.0;
        let plus: Vec<f64> = x.iter().zip(&dir).map(|(a, b)| a + h * b).collect();
        let minus: Vec<f64> = x.iter().zip(&dir).map(|(a, b)| a - h * b).collect();
        let gp = restrict(
            &slot,
            &gradient(&l, &law, &factors, &expand(&slot, &plus)),
            n,
        );
        let gm = restrict(
            &slot,
            &gradient(&l, &law, &factors, &expand(&slot, &minus)),
            n,
        );
        let kd = solver.multiply(&dir);
        let scale = kd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for r in 0..n {
            let fd = (gp[r] - gm[r]) / (2.0 * h);
            assert!(
                (fd - kd[r]).abs() <= 1e-9 * scale,
                "{control:?} row {r}: {fd} vs {}",
                kd[r]
            );
        }
    }
}

#[test]
fn cholesky_solves_the_reduced_system() {
    for control in [Control::Strain, Control::Stress] {
        let (l, law, mut solver, factors) = setup(control);
        let u = solver.solve(&l, &law, &factors).unwrap();
        // Residual of K x = f - K_fp u_p on the free DOF.
        let slot = solver.dofs().slot.clone();
        let n = solver.size();
        let mut x = vec![0.0; n];
        for (k, s) in slot.iter().enumerate() {
            if let Slot::Free(r) = s {
                x[*r as usize] = u[k];
            }
        }
        let kx = solver.multiply(&x);
        let f = solver.rhs();
        let norm = f.iter().map(|v| v * v).sum::<f64>().sqrt();
        let res = kx
            .iter()
            .zip(f)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            res / norm < 1e-10,
            "{control:?}: relative residual {}",
            res / norm
        );
        // The full gradient vanishes at every free DOF but the loaded ones.
        let g = restrict(&slot, &gradient(&l, &law, &factors, &u), n);
        let load = &solver.dofs().load;
        for r in 0..n {
            assert!(
                (g[r] - load[r]).abs() < 1e-8 * norm.max(1.0),
                "{control:?}: unbalanced row {r}"
            );
        }
        assert_eq!(solver.solves, 1);
    }
}

#[test]
fn platen_carries_the_total_force() {
    // Imposed stress σ on W_c t: the platen row of the load is σ W_c t and the
    // top-row reaction of the solution equals it.
    let (l, law, mut solver, factors) = setup(Control::Stress);
    let u = solver.solve(&l, &law, &factors).unwrap();
    let field = demfat::laws::contact::ContactField::evaluate(&l, &law, &factors, &u);
    let reaction = demfat::model::boundary::head_reaction(&l, &field, &solver.dofs().head);
    assert_relative_eq!(
        reaction,
        1e6 * l.carrying_width() * 0.002,
        max_relative = 1e-9
    );
    let p = solver.dofs().platen.unwrap() as usize;
    assert_relative_eq!(
        solver.dofs().load[p],
        1e6 * 0.022 * 0.002,
        max_relative = 1e-12
    );
}

#[test]
fn reused_factorisation_gives_the_direct_solution() {
    // Factorise at one damage field, then solve three others by conjugate
    // gradients preconditioned with that factor: a little damage everywhere,
    // one contact broken, one contact back to full stiffness. Each matches a
    // fresh direct solve to the reuse tolerance (1e-10 relative residual),
    // without a new factorisation.
    use demfat::solver::quasi_static::Reuse;
    for control in [Control::Strain, Control::Stress] {
        let (l, law, mut direct, factors) = setup(control);
        let (_, _, mut reusing, _) = setup(control);
        reusing.set_reuse(Some(Reuse::default()));
        reusing.solve(&l, &law, &factors).unwrap();
        let mut everywhere = factors.clone();
        everywhere.iter_mut().for_each(|f| *f *= 0.99);
        let mut broken = everywhere.clone();
        broken[l.contacts.len() / 2] = 0.0;
        let mut restored = broken.clone();
        restored[l.contacts.len() / 3] = 1.0;
        for f in [&everywhere, &broken, &restored] {
            let a = direct.solve(&l, &law, f).unwrap();
            let b = reusing.solve(&l, &law, f).unwrap();
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-8 * scale, "{control:?}: {x} vs {y}");
            }
        }
        assert_eq!(reusing.solves, 4);
        assert_eq!(reusing.factorisations, 1, "{control:?}");
        assert!(reusing.iterations > 0);
        assert_eq!(direct.factorisations, 3);
    }
}

#[test]
fn updated_factorisation_gives_the_direct_solution() {
    // Factorisation updates: after a factorisation, a K that differs in a
    // few contacts (one broken, one back to full stiffness, one damaged) is
    // solved with the exact low-rank correction of the old factor, without a
    // new factorisation and without an iteration; a K that differs a little
    // everywhere is refactorised. Each matches a fresh direct solve.
    // Each kind of factor: a small plate's simplicial one, a larger
    // plate's supernodal one, the split one.
    use demfat::solver::quasi_static::Reuse;
    let mut kinds = Vec::new();
    for (control, size, split) in [
        (Control::Strain, [0.024, 0.03], Split::Whole),
        (Control::Stress, [0.024, 0.03], Split::Whole),
        (Control::Strain, [0.024, 0.03], Split::Halves),
        (Control::Stress, [0.024, 0.03], Split::Halves),
        (Control::Stress, [0.06, 0.08], Split::Whole),
    ] {
        let (l, law, mut direct, factors) = setup_plate(control, size, split);
        let (_, _, mut updating, _) = setup_plate(control, size, split);
        kinds.push((updating.is_split(), updating.is_supernodal()));
        updating.set_reuse(Some(Reuse::updates()));
        updating.solve(&l, &law, &factors).unwrap();
        let n = l.contacts.len();
        let mut broken = factors.clone();
        broken[n / 2] = 0.0;
        let mut restored = broken.clone();
        restored[n / 3] = 1.0;
        let mut damaged = restored.clone();
        damaged[n / 5] *= 0.3;
        let mut everywhere = damaged.clone();
        everywhere.iter_mut().for_each(|f| *f *= 0.99);
        for (f, factorisations) in [
            (&broken, 1),
            (&restored, 1),
            (&damaged, 1),
            (&everywhere, 2),
        ] {
            let a = direct.solve(&l, &law, f).unwrap();
            let b = updating.solve(&l, &law, f).unwrap();
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() <= 1e-10 * scale, "{control:?}: {x} vs {y}");
            }
            assert_eq!(updating.factorisations, factorisations, "{control:?}");
        }
        assert_eq!(updating.iterations, 0, "{control:?}");
        assert_eq!(updating.solves, 5);
    }
    for kind in [(false, false), (false, true), (true, true)] {
        assert!(kinds.contains(&kind), "{kind:?} not tested: {kinds:?}");
    }
}

#[test]
fn a_resumed_update_repeats_the_solve_bit_for_bit() {
    // Two updates on one factor (contacts a, b, then c more): a solver
    // resumed from the factorisation as it was before the second (the
    // factor's stiffness and the group [a, b] of its correction) repeats that
    // solve bit for bit, with the one factorisation of the resume and no new
    // one.
    use demfat::solver::quasi_static::Reuse;
    let (l, law, mut first, factors) = setup(Control::Stress);
    first.set_reuse(Some(Reuse::updates()));
    first.solve(&l, &law, &factors).unwrap();
    let n = l.contacts.len();
    let mut one = factors.clone();
    one[n / 2] = 0.0;
    one[n / 3] = 0.4;
    first.solve(&l, &law, &one).unwrap();
    let mut two = one.clone();
    two[n / 5] = 0.0;
    let expected = first.solve(&l, &law, &two).unwrap();
    assert_eq!(first.factorisations, 1);
    let saved = first.preconditioner_before_last_solve().cloned().unwrap();
    assert_eq!(saved.tracked, vec![vec![(n / 3) as u32, (n / 2) as u32]]);
    let (_, _, mut resumed, _) = setup(Control::Stress);
    resumed.set_reuse(Some(Reuse::updates()));
    resumed
        .resume_preconditioner(&l, &law, Some(&saved))
        .unwrap();
    let again = resumed.solve(&l, &law, &two).unwrap();
    assert_eq!(resumed.factorisations, 1);
    let same = expected
        .iter()
        .zip(&again)
        .all(|(a, b)| a.to_bits() == b.to_bits());
    assert!(same, "the resumed update differs");
}

/// Factorisation work of the 80 × 120 mm plate's solver at diameter `d`.
fn factor_flops(d: f64) -> (usize, f64) {
    let l = Lattice::rectangle(&PlateSpec {
        width: 0.08,
        height: 0.12,
        diameter: d,
    })
    .unwrap();
    let dofs = DofMap::plate(&l, Control::Strain, 1e-4, 0.002);
    let solver = QuasiStatic::with_split(&l, dofs, Split::Whole).unwrap();
    (solver.size(), solver.factor_flops())
}

#[test]
fn the_ordering_gives_the_work_of_nested_dissection() {
    // A 2D lattice ordered by nested dissection costs O(n^1.5) to factorise
    // (George 1973): halving d (n × 4) multiplies the work by 8. A greedy
    // ordering grows faster (AMD here: × 11.5 from d = 2 to 1 mm).
    let (n2, w2) = factor_flops(0.002);
    let (n1, w1) = factor_flops(0.001);
    let exponent = (w1 / w2).ln() / (n1 as f64 / n2 as f64).ln();
    assert!(
        (1.3..1.65).contains(&exponent),
        "work ∝ n^{exponent:.3} ({w2:.3e} -> {w1:.3e} flops for {n2} -> {n1} DOF)"
    );
}

#[test]
fn the_factorisation_in_two_halves_gives_the_whole_solution() {
    for control in [Control::Strain, Control::Stress] {
        let (l, law, _, factors) = setup(control);
        let dofs = || {
            let load = if control == Control::Strain {
                1e-4
            } else {
                1e6
            };
            DofMap::plate(&l, control, load, 0.002)
        };
        let mut whole = QuasiStatic::with_split(&l, dofs(), Split::Whole).unwrap();
        let mut halves = QuasiStatic::with_split(&l, dofs(), Split::Halves).unwrap();
        assert!(!whole.is_split() && halves.is_split());
        // Two damage fields, solved with the same split factorisation
        // object (its buffers reused).
        for shift in [0.0, 0.3] {
            let f: Vec<f64> = factors.iter().map(|x| (x - shift).max(0.05)).collect();
            let a = whole.solve(&l, &law, &f).unwrap();
            let b = halves.solve(&l, &law, &f).unwrap();
            let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-10 * scale,
                    "{control:?}, shift {shift}: DOF {k}: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn a_singular_matrix_is_reported_by_both_factorisations() {
    // No stiffness at all: the first pivot is not positive, in either
    // factorisation.
    let (l, law, _, factors) = setup(Control::Strain);
    let zero = vec![0.0; factors.len()];
    for split in [Split::Whole, Split::Halves] {
        let dofs = DofMap::plate(&l, Control::Strain, 1e-4, 0.002);
        let mut solver = QuasiStatic::with_split(&l, dofs, split).unwrap();
        let err = solver.solve(&l, &law, &zero).unwrap_err();
        assert!(
            matches!(
                err,
                demfat::solver::quasi_static::SolveError::Singular { .. }
            ),
            "{split:?}: {err:?}"
        );
    }
}
