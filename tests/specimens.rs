//! Specimen tier (SPEC §9): outlines, supports, the loading head under
//! force and displacement control in both drivers, probes, cuts, the
//! stiffness reference cycle, and the fast subsets of the specimens'
//! validation (elastic beam and disc, S-N slopes).

use approx::assert_relative_eq;
use demfat::case::Case;
use demfat::model::Model;
use demfat::studies::fixtures::{four_point_beam, simulate};
use demfat::studies::validate::specimens;

mod common;
use common::assert_gates_pass;

#[test]
fn the_beam_deflects_as_timoshenko_says() {
    // 29 and 58 row pitches in the depth, pins on single discs: the
    // extrapolation to d -> 0 within 3 %.
    let checks = specimens::four_point_elastic(&[29, 58]);
    assert_eq!(checks.len(), 3);
    assert_gates_pass(&checks);
}

#[test]
fn the_strip_loaded_disc_has_the_brazilian_centre_stress() {
    let checks = specimens::disc_elastic(&[0.001]);
    assert_gates_pass(&checks);
}

#[test]
fn s_n_slopes_of_the_beam_and_the_disc_are_one_plus_beta() {
    assert_gates_pass(&specimens::specimen_sn(0.004, 0.002));
}

/// A small three-point beam, 100 × 20 mm at d = 2 mm, pins on single discs,
/// the head on the top row at midspan.
fn small_beam(control: &str, amplitude: f64, extra: &str) -> Case {
    let text = format!(
        r#"
[geometry]
shape = "polygon"
outline = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.02], [0.0, 0.02]]
diameter = 0.002
thickness = 0.01

[material]
young = 30e9
poisson = 0.2

[damage]
alpha = -2.25
beta = 4.0
c = 5e16

[loading]
control = "{control}"
amplitude = {amplitude:e}
ratio = 0.0
frequency = 25.0

[[support]]
region = [[0.004, 0.0], [0.006, 0.0015]]
fix = "xy"

[[support]]
region = [[0.094, 0.0], [0.096, 0.0015]]
fix = "y"

[[load]]
region = [[0.049, 0.018], [0.051, 0.02]]
direction = [0.0, -1.0]

[[probe]]
name = "mid_m"
kind = "displacement"
at = [0.05, 0.01]
direction = [0.0, -1.0]

[[probe]]
name = "spread_m"
kind = "opening"
a = [0.0, 0.001]
b = [0.1, 0.001]

{extra}

[stop]
max_cycles = 3
"#
    );
    Case::from_toml(&text).unwrap_or_else(|e| panic!("{e}"))
}

const QS: &str = "[solver]\nkind = \"quasistatic\"\njump = false";

#[test]
fn force_and_displacement_control_see_one_stiffness() {
    // Under a force F the head moves u = F/K; under that u it carries F.
    let by_force = simulate(&small_beam("force", 200.0, QS)).unwrap();
    let u = by_force.history[0].response;
    assert!(u > 0.0, "the head moves along its direction: {u}");
    let by_displacement = simulate(&small_beam("displacement", u, QS)).unwrap();
    assert_relative_eq!(
        by_displacement.history[0].response,
        200.0,
        max_relative = 1e-9
    );
    // The same field: the probes agree.
    for (a, b) in by_force.history[0]
        .probes
        .iter()
        .zip(&by_displacement.history[0].probes)
    {
        assert_relative_eq!(*a, *b, max_relative = 1e-8);
    }
    // The beam sags (midspan down) and its bottom fibre stretches.
    let p = &by_force.history[0].probes;
    assert!(p[0] > 0.0 && p[1] > 0.0, "{p:?}");
    // Damage softens it: the head moves further under force, carries less
    // under displacement; both stiffness ratios fall alike.
    let (f, d) = (&by_force.history[1], &by_displacement.history[1]);
    assert!(f.stiffness_ratio < 1.0 && d.stiffness_ratio < 1.0);
}

#[test]
fn the_explicit_driver_loads_the_head_like_the_quasi_static_one() {
    // Explicit at 25 Hz, far below the beam's first bending mode (~4 kHz),
    // with dashpots, against the quasi-static mode with the damage resolved
    // within the cycle: after the first cycle (largest D about 0.1) the
    // stiffness within 0.5 % and the largest damage within 3 %, under force
    // and under displacement.
    let explicit = "[solver]\nkind = \"explicit\"\ndamping = 2.0";
    let resolved = "[solver]\nkind = \"quasistatic\"\njump = false\nwithin_cycle = \"resolved\"\nsubstep_tolerance = 0.002";
    for (control, amplitude) in [("force", 100.0), ("displacement", 1.0735e-5)] {
        let mut qs = small_beam(control, amplitude, resolved);
        qs.stop.max_cycles = 1;
        let mut ex = small_beam(control, amplitude, explicit);
        ex.stop.max_cycles = 1;
        let (q, e) = (simulate(&qs).unwrap(), simulate(&ex).unwrap());
        let (q1, e1) = (&q.history[1], &e.history[1]);
        assert_relative_eq!(
            e.history[0].response,
            q.history[0].response,
            max_relative = 1e-12
        );
        assert_relative_eq!(e1.stiffness_ratio, q1.stiffness_ratio, max_relative = 0.005);
        assert_relative_eq!(e1.damage_max, q1.damage_max, max_relative = 0.03);
        assert!(q1.damage_max > 0.05, "{control}: damage grows");
    }
}

#[test]
fn the_stiffness_stop_is_relative_to_the_reference_cycle() {
    // The same run read against cycle 0 and against cycle 2: the relative
    // stop comes later, at S/S_2 = 0.5.
    let mut absolute = small_beam("displacement", 1e-5, QS);
    absolute.stop.max_cycles = 100_000;
    absolute.stop.stiffness_ratio = Some(0.8);
    let mut relative = absolute.clone();
    relative.stop.reference_cycle = 2;
    let (a, r) = (simulate(&absolute).unwrap(), simulate(&relative).unwrap());
    let s2 = r.history[2].stiffness_ratio;
    assert!(s2 < 1.0);
    let last = r.history.last().unwrap();
    assert!(last.stiffness_ratio / s2 <= 0.8);
    let before = &r.history[r.history.len() - 2];
    assert!(before.stiffness_ratio / s2 > 0.8);
    assert!(r.cycles() > a.cycles());
    let life = r.cycles_to_stiffness(0.8, 2).unwrap();
    assert!(life > before.cycle as f64 && life <= last.cycle as f64);
}

#[test]
fn a_cut_breaks_the_contacts_it_crosses() {
    // A vertical notch from the bottom edge at midspan, 6 mm deep, between
    // disc centres: every contact crossing x = 50.5 mm below y = 6 mm.
    let mut case = small_beam("force", 200.0, QS);
    case.specimen.cuts = vec![demfat::case::specimen::Cut {
        from: [0.0505, 0.0],
        to: [0.0505, 0.006],
    }];
    let model = Model::from_case(&case).unwrap();
    let l = &model.lattice;
    let broken = model.initial_state().broken;
    let mut expected = 0;
    for c in 0..l.contacts.len() {
        let (i, j) = (l.contacts.i[c].idx(), l.contacts.j[c].idx());
        let (xi, xj) = (l.particles.x[i], l.particles.x[j]);
        let (yi, yj) = (l.particles.y[i], l.particles.y[j]);
        let crosses = (xi - 0.0505).signum() != (xj - 0.0505).signum();
        // The crossing point's height.
        let y = yi + (0.0505 - xi) / (xj - xi) * (yj - yi);
        let cut = crosses && y <= 0.006;
        assert_eq!(broken[c], cut, "contact {c}");
        expected += usize::from(cut);
    }
    // Rows at y = 1, 2.73, 4.46 mm below 6 mm: one horizontal contact in
    // each and two inclined between rows, the one to the row above 6 mm
    // whose crossing lies below the tip included.
    assert!(expected >= 5, "{expected}");
    // The notched beam is softer.
    let plain = simulate(&small_beam("force", 200.0, QS)).unwrap();
    let notched = simulate(&case).unwrap();
    assert!(notched.history[0].response > plain.history[0].response);
}

#[test]
fn the_bundled_beam_keeps_its_probes_in_history() {
    let case = four_point_beam();
    let dir = std::env::temp_dir().join(format!("demfat-4pb-{}", std::process::id()));
    let mut short = case.clone();
    short.stop.max_cycles = 60;
    short.output.plots = true;
    let stop = std::sync::atomic::AtomicBool::new(false);
    let opts = demfat::RunOptions {
        out: Some(&dir),
        progress: false,
        interrupt: &stop,
        resume: false,
        threads: None,
        allow_large: false,
    };
    demfat::run_case(&short, &opts).unwrap();
    let text = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.ends_with(
        "head_force_n,deflection_mid_m,deflection_left_m,deflection_right_m,stress_bottom_pa"
    ));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["history_columns"]["stress_bottom_pa"], "Pa");
    assert_eq!(summary["history_columns"]["deflection_mid_m"], "m");
    assert_eq!(summary["history_columns"]["head_force_n"], "N");
    for probe in ["deflection_mid_m", "stress_bottom_pa"] {
        assert!(dir.join(format!("probe_{probe}.png")).exists(), "{probe}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn kcal_of_the_notched_beam_follows_e399() {
    // d = W/50, a0 = 0.2 W: K / K_E399 within 15 % for a/W = 0.2-0.5 (the
    // lattice gives 0.96-0.97).
    assert_gates_pass(&specimens::notched_beam_kcal(0.002, 0.15));
}

#[test]
fn the_notched_beam_grows_its_crack_up_the_ligament() {
    // The bundled beam with Paris, to 10 mm of growth: every rupture above
    // the notch tip and within 2 d of the axis, the crack length growing
    // with each rupture.
    let mut case = demfat::studies::fixtures::notched_beam();
    case.stop.crack_length = Some(0.010);
    let result = simulate(&case).unwrap();
    assert!(
        result.ruptures.len() >= 5,
        "{} ruptures",
        result.ruptures.len()
    );
    let d = case.geometry.diameter;
    let mut last = 0.0;
    for r in &result.ruptures {
        assert!(
            (r.x - 0.22).abs() <= 2.0 * d + 1e-9,
            "rupture at x = {}",
            r.x
        );
        assert!(r.y > 0.030, "rupture below the notch tip at y = {}", r.y);
        assert!(r.crack_length >= last - 1e-12);
        last = r.crack_length;
    }
    let end = result.history.last().unwrap();
    assert!(end.crack_length >= 0.010);
    // The mouth opens as the crack grows (CMOD, the first probe).
    assert!(end.probes[0] > result.history[0].probes[0]);
}

#[test]
fn the_four_point_beam_nucleates_at_the_bottom_fibre_between_the_loads() {
    // The bundled beam at d = 4 mm (pins re-drawn), one-way loading
    // (R = 0) and Paris: with no cut, a crack nucleates in intact
    // material, in the bottom row of discs between the load points.
    let mut case = demfat::studies::fixtures::at_diameter(&four_point_beam(), 0.004, |_| 0.002);
    case.paris = Some(demfat::studies::fixtures::ARTICLE_PARIS);
    case.loading.ratio = demfat::laws::damage::LoadRatio::new(0.0).unwrap();
    case.stop.crack_length = Some(0.004);
    let result = simulate(&case).unwrap();
    let first = result.ruptures.first().expect("a crack nucleates");
    assert!(first.y < 0.004, "first rupture at y = {}", first.y);
    assert!(
        first.x > 0.1305 && first.x < 0.2495,
        "first rupture at x = {}",
        first.x
    );
}

#[test]
fn the_t321_stiffness_of_the_elastic_beam_is_e_without_the_shear_deflection() {
    // Cycle 0 of the bundled beam: T 321's S leaves out the shear
    // deflection, so S = E δ_bending / δ_Timoshenko up to the lattice's
    // deflection error (0.9966 of Timoshenko at this depth), within 1 %.
    use demfat::studies::flexural::{failure_point, flexural_stiffness, Beam};
    let case = four_point_beam();
    let (_, result) = specimens::elastic(&case);
    let beam = Beam {
        span: 0.357,
        a: 0.119,
        width: 0.063,
        height: 0.050,
    };
    let names = [
        "deflection_mid_m",
        "deflection_left_m",
        "deflection_right_m",
    ];
    let s = flexural_stiffness(&case, &result.history, beam, names).unwrap();
    let young = case.material.young;
    let nu = case.material.poisson;
    let p = 1.0;
    let bending = demfat::theory::timoshenko_four_point(p, 0.357, 0.119, young, nu, 0.063, 0.05)
        - p * 0.119 / (2.0 * (5.0 / 6.0) * young / (2.0 * (1.0 + nu)) * 0.063 * 0.05);
    let full = demfat::theory::timoshenko_four_point(p, 0.357, 0.119, young, nu, 0.063, 0.05);
    let expected = young * bending / full;
    assert!(
        (s[0].1 / expected - 1.0).abs() < 0.01,
        "S = {} against {expected}",
        s[0].1
    );
    assert!(failure_point(&s).is_some());
    // A probe the case lacks is named.
    let err = flexural_stiffness(&case, &result.history, beam, ["mid", names[1], names[2]]);
    assert_eq!(err.unwrap_err(), "the case has no probe named \"mid\"");
}

/// A 60 × 60 mm square at d = 2 mm pulled along y through a rigid head,
/// with a cut of 16 mm at 60° through its centre (`cuts`: the TOML of its
/// cuts) and the article's Paris law.
fn inclined_cut_square(cuts: &str) -> Case {
    let text = r#"[geometry]
shape = "polygon"
outline = [[0.0, 0.0], [0.060, 0.0], [0.060, 0.060], [0.0, 0.060]]
diameter = 0.002
thickness = 0.002

CUTS
[material]
young = 30e9
poisson = 0.3333333333333333

[damage]
alpha = -2.25
beta = 4.0
c = 5e16

[paris]
c = 3e-10
m = 1.03

[loading]
control = "force"
amplitude = 250.0
ratio = -1.0
frequency = 25.0

[[support]]
region = [[0.0, 0.0], [0.060, 0.0015]]
fix = "y"

[[support]]
region = [[0.029, 0.0], [0.031, 0.0015]]
fix = "x"

[[load]]
region = [[0.0, 0.0585], [0.060, 0.060]]
direction = [0.0, 1.0]

[solver]
kind = "quasistatic"
jump = true

[stop]
max_cycles = 400
crack_length = 0.006
"#
    .replace("CUTS", cuts);
    Case::from_toml(&text).unwrap()
}

const INCLINED_CUT: &str = "[[geometry.cut]]\nfrom = [0.026, 0.023072]\nto = [0.034, 0.036928]\n";

#[test]
fn a_crack_from_an_inclined_cut_grows_from_both_tips_across_the_load() {
    // Mode I under tension along y: each tip's crack turns onto a
    // horizontal row and runs outwards.
    let case = inclined_cut_square(INCLINED_CUT);
    let model = Model::from_case(&case).unwrap();
    // A cut at 60° runs on one row family.
    assert_eq!(model.crack_normals.len(), 1);
    let result = simulate(&case).unwrap();
    let d = 0.002;
    let tips = [[0.026, 0.023072], [0.034, 0.036928]];
    let near = |e: &demfat::fracture::growth::Rupture, t: [f64; 2]| {
        ((e.x - t[0]).powi(2) + (e.y - t[1]).powi(2)).sqrt() < 2.0 * d
    };
    let r = &result.ruptures;
    assert!(r.len() >= 8, "{r:?}");
    for tip in tips {
        let first = r
            .iter()
            .find(|e| near(e, tip))
            .unwrap_or_else(|| panic!("no rupture at {tip:?}: {r:?}"));
        let branch: Vec<_> = r
            .iter()
            .filter(|e| (e.y - first.y).abs() < 0.25 * d)
            .collect();
        assert!(branch.len() >= 3, "{branch:?}");
        let outwards = if tip[0] < 0.03 { -1.0 } else { 1.0 };
        for w in branch.windows(2) {
            assert!(outwards * (w[1].x - w[0].x) > 0.0, "{branch:?}");
        }
    }
    // A second cut across the first: a tip may run on the families of both.
    let two = inclined_cut_square(&format!(
        "{INCLINED_CUT}[[geometry.cut]]\nfrom = [0.010, 0.045]\nto = [0.016, 0.045]\n"
    ));
    assert_eq!(Model::from_case(&two).unwrap().crack_normals.len(), 2);
}
