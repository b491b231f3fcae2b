//! Validation tier: the fast subset of `demfat validate` (d = 4 and 2 mm);
//! `demfat validate --full` adds d = 1 mm and the d = 2 mm jump check.

use approx::assert_relative_eq;
use demfat::studies::fixtures::ARTICLE_PARIS as ARTICLE;
use demfat::studies::validate;

mod common;
use common::assert_gates_pass;

#[test]
fn theory_reproduces_the_spec_numbers() {
    let r = validate::references();
    let strain = validate::strain_plate();
    let n = demfat::theory::strain_cycles_to_damage(
        &strain.damage,
        strain.loading.amplitude,
        strain.loading.ratio,
        0.5,
    );
    assert_relative_eq!(n, r.strain_plate.cycles_to_half, max_relative = 5e-5);
    let stress = validate::stress_plate();
    let n = demfat::theory::stress_cycles_to_damage(
        &stress.damage,
        stress.loading.amplitude,
        stress.material.young,
        stress.loading.ratio,
        0.5,
    );
    assert!((n - r.stress_plate.cycles_to_half).abs() < 0.5, "{n}");
}

#[test]
fn lattice_counts() {
    assert_gates_pass(&validate::lattice_counts());
}

#[test]
fn imposed_strain_life() {
    assert_gates_pass(&validate::strain_life(&[0.004, 0.002]));
}

#[test]
fn imposed_strain_life_at_r_one_half() {
    assert_gates_pass(&validate::ratio_life(&[0.004, 0.002]));
}

#[test]
fn imposed_stress_life() {
    assert_gates_pass(&validate::stress_life(&[0.004, 0.002]));
}

#[test]
fn jump_against_cycle_by_cycle() {
    assert_gates_pass(&validate::jump_against_cycles(0.004, 1.5e6));
}

#[test]
fn k_calibration_against_tada() {
    assert_gates_pass(&validate::kcal(&[0.002]));
}

#[test]
fn paris_theory_reproduces_the_spec_numbers() {
    let r = validate::references().crack_growth;
    let n =
        |a0: f64, a1: f64| demfat::theory::paris_cycles(ARTICLE.c, ARTICLE.m, 1.25e6, 0.08, a0, a1);
    for (got, want) in [
        (n(0.010, 0.020), r.paris_a0_10mm_to_20mm),
        (n(0.010, 0.030), r.paris_a0_10mm_to_30mm),
        (n(0.005, 0.020), r.paris_a0_5mm_to_20mm),
        (n(0.005, 0.030), r.paris_a0_5mm_to_30mm),
    ] {
        assert!((got - want).abs() < 0.5, "{got} vs {want}");
    }
}

#[test]
fn with_events_the_crack_follows_paris_on_its_row() {
    // SPEC §4a: a0 = 10 mm to 20 mm at d = 2 mm within 10 % of Paris with
    // Tada's K, every rupture within a row spacing of the crack's gap (one
    // sample; `demfat validate --full` averages several at d = 2, 1 and
    // 0.5 mm).
    assert_gates_pass(&validate::convergence_in_d(
        validate::Scheme::EVENTS,
        &[(0.002, 1)],
    ));
}

#[test]
fn resolved_the_crack_follows_its_own_paris_law() {
    // The damage resolved inside the cycles: each tip's cycles from a0 =
    // 10 mm to 20 mm at d = 2 mm within 10 % of the Paris law with the
    // lattice's own ΔK (one sample at substep tolerance 0.01; `demfat
    // validate` averages two, `--full` three at each of three tolerances).
    assert_gates_pass(&validate::resolved_own_paris(0.002, &[(0.01, 1)]));
}

#[test]
fn resolved_with_the_elastic_delta_k_the_crack_follows_paris_on_its_row() {
    // `paris.delta_k = "elastic"` (ΔK and the tips from the elastic release
    // of the crack as it stands) with the damage resolved at substep
    // tolerance 0.02: a0 = 10 mm to 20 mm at d = 2 mm within 10 % of Paris
    // with Tada's K, every rupture within a row spacing of the crack's gap
    // (one sample; `demfat validate --full` shows the convergence in d).
    assert_gates_pass(&validate::convergence_in_d(
        validate::Scheme::resolved_elastic(0.02),
        &[(0.002, 1)],
    ));
}

#[test]
fn crack_grows_on_its_line_with_both_tips_in_step() {
    assert_gates_pass(&validate::crack_growth(0.010, 0.002, 0.0205));
}

#[test]
fn fig18_uncracked_plate_follows_the_damage_law() {
    assert_gates_pass(&validate::fig18_stiffness(&[0.0]));
}
