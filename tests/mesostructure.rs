//! Mesostructure tier (SPEC §11): the random fields' statistics over seeds,
//! seeded determinism, and the exact propagation of a uniform factor's
//! scatter to the lives.

use demfat::case::Case;
use demfat::mesostructure::field::{Distribution, Marginal};
use demfat::studies::scatter::field_statistics;

mod common;
use common::resumes_to_the_same_files;

/// One `[[mesostructure.field]]` table.
fn field(parameter: &str, distribution: &str, cov: f64, length: f64) -> String {
    format!(
        "\n[[mesostructure.field]]\nparameter = \"{parameter}\"\ndistribution = \"{distribution}\"\ncov = {cov}\ncorrelation_length = {length}\n"
    )
}

/// The bundled uncracked plate at disc diameter `d` with the
/// `[mesostructure]` text `meso` (the seed first) appended.
fn plate_with(d: f64, meso: &str) -> String {
    let base = std::fs::read_to_string("cases/uncracked_plate.toml").unwrap();
    base.replace("diameter = 0.002", &format!("diameter = {d}"))
        .replace("max_cycles = 350", "max_cycles = 100000")
        + "\n[mesostructure]\n"
        + meso
}

#[test]
fn fields_have_their_mean_cov_and_correlation_length_over_seeds() {
    // 200 seeds of a 16 × 16 grid at ℓ/4 (cov 0.3, ℓ = 10 mm): the mean
    // within 1 %, the cov within 3 %, and ℓ fitted to the factors'
    // correlation at lags ℓ/4 ... 3ℓ/2 within 10 %.
    let ell = 0.010;
    for distribution in [
        Distribution::Lognormal,
        Distribution::Weibull,
        Distribution::Normal,
    ] {
        let (mean, cov, fitted) = field_statistics(Marginal::new(distribution, 0.3), ell, 200);
        assert!((mean - 1.0).abs() < 0.01, "{distribution:?}: mean {mean}");
        assert!(
            (cov / 0.3 - 1.0).abs() < 0.03,
            "{distribution:?}: cov {cov}"
        );
        assert!(
            (fitted / ell - 1.0).abs() < 0.10,
            "{distribution:?}: fitted ℓ = {fitted}"
        );
    }
}

#[test]
fn a_seed_gives_the_same_run_and_another_seed_another() {
    use demfat::studies::fixtures::simulate;
    let meso = |seed: u64| {
        format!(
            "seed = {seed}\n{}{}",
            field("young", "lognormal", 0.3, 0.01),
            field("damage.c", "weibull", 0.4, 0.0)
        )
    };
    let run = |seed| simulate(&Case::from_toml(&plate_with(0.004, &meso(seed))).unwrap()).unwrap();
    let (a, b, c) = (run(5), run(5), run(6));
    assert_eq!(a.history, b.history);
    assert_ne!(a.history, c.history);
}

#[test]
fn a_run_with_fields_resumes_to_the_same_files() {
    let dir = std::env::temp_dir().join(format!("demfat-meso-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = plate_with(
        0.002,
        &format!("seed = 11\n{}", field("damage.c", "lognormal", 0.5, 0.02)),
    )
    .replace("jump = true", "jump = false");
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    resumes_to_the_same_files(&dir, &path, "history.csv", 20);
    std::fs::remove_dir_all(&dir).ok();
}

/// The d = 4 mm plate with a lognormal damage.c field of cov 0.5 and
/// correlation length `length`, swept over `vary` into a fresh folder
/// named by `tag`: the members, their outcomes and the folder.
fn damage_sweep(
    length: f64,
    vary: &[demfat::studies::sweep::Vary],
    tag: &str,
) -> (
    Vec<demfat::studies::sweep::Member>,
    Vec<demfat::studies::sweep::Outcome>,
    std::path::PathBuf,
) {
    use demfat::studies::sweep::{members, run};
    let text = plate_with(
        0.004,
        &format!("seed = 0\n{}", field("damage.c", "lognormal", 0.5, length)),
    );
    let all = members(&text, vary).unwrap();
    let dir = std::env::temp_dir().join(format!("demfat-meso-{tag}-{}", std::process::id()));
    let outcomes = run(
        &text,
        &all,
        vary,
        &dir,
        None,
        &std::sync::atomic::AtomicBool::new(false),
    )
    .unwrap();
    (all, outcomes, dir)
}

#[test]
fn a_uniform_damage_factor_carries_its_scatter_to_the_lives() {
    // SPEC §11's exact check: with ℓ = 100 × the plate, the C factor is
    // uniform over it, N_f ∝ 1/factor, so over 200 seeds std(ln N_f) is
    // the factor's σ_ln = sqrt(ln(1 + 0.5²)) = 0.4724, within 0.05.
    use demfat::studies::scatter::lives;
    use demfat::studies::sweep::Vary;
    let vary = vec![Vary::parse("mesostructure.seed=1..200").unwrap()];
    assert_eq!(vary[0].values.len(), 200);
    let (all, outcomes, dir) = damage_sweep(8.0, &vary, "scatter");
    let groups = lives(&all, &vary, &outcomes);
    assert_eq!(groups.len(), 1);
    assert_eq!(groups[0].lives.len(), 200);
    let s = groups[0].std_ln();
    let expected = (1.25f64).ln().sqrt();
    assert!(
        (s - expected).abs() < 0.05,
        "std(ln N) = {s} against {expected}"
    );
    assert!(std::fs::read_to_string(dir.join("lives.csv"))
        .unwrap()
        .starts_with("members,lives,mean_life,std_ln_life"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_vtk_output_holds_the_factors() {
    let dir = std::env::temp_dir().join(format!("demfat-meso-vtk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = plate_with(
        0.004,
        &format!("seed = 2\n{}", field("young", "lognormal", 0.2, 0.01)),
    )
    .replace("max_cycles = 100000", "max_cycles = 1")
    .replace("[solver]", "[output]\nvtk = true\n\n[solver]");
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    let run = common::run_cli_args(&path, &dir.join("out"), &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let vtp = std::fs::read_to_string(dir.join("out/vtk/cycle_000000.vtp")).unwrap();
    assert!(vtp.contains("Name=\"young_factor\""));
    assert!(!vtp.contains("Name=\"damage_c_factor\""));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_sweep_over_seeds_and_amplitudes_draws_the_s_n_p_curves() {
    use demfat::studies::sweep::Vary;
    let vary = vec![
        Vary::parse("mesostructure.seed=1..4").unwrap(),
        Vary::parse("loading.amplitude=1.25e-4,1.5e-4").unwrap(),
    ];
    let (all, _, dir) = damage_sweep(0.0, &vary, "snp");
    assert_eq!(all.len(), 8);
    let lives = std::fs::read_to_string(dir.join("lives.csv")).unwrap();
    assert_eq!(lives.lines().count(), 3, "{lives}");
    assert!(lives.starts_with("loading.amplitude,members,lives,"));
    assert!(dir.join("snp.png").exists());
    std::fs::remove_dir_all(&dir).ok();
    // Ranges must be integers in order.
    assert!(Vary::parse("mesostructure.seed=5..1").is_err());
    assert!(Vary::parse("mesostructure.seed=1..x").is_err());
}

#[test]
fn two_phases_have_an_effective_modulus_inside_the_hashin_shtrikman_bounds() {
    // Aggregates 3 × stiffer at 40 % of the plate, d = 2 and 1 mm: the
    // extrapolation d → 0 lies inside the 2D bounds.
    let checks = demfat::studies::validate::mesostructure::two_phase_modulus(&[0.002, 0.001]);
    common::assert_gates_pass(&checks);
    assert_eq!(
        checks
            .iter()
            .filter(|c| c.gate != demfat::studies::validate::Gate::Info)
            .count(),
        2
    );
}

#[test]
fn check_reports_the_aggregates_of_the_bundled_case() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_demfat"))
        .args(["check", "cases/aggregate_plate.toml"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text.lines().last().unwrap();
    assert!(line.contains(": aggregates: "), "{text}");
    // The disc share is near the case's 40 %.
    let share: f64 = line
        .rsplit('(')
        .next()
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((share - 0.4).abs() < 0.02, "{line}");
}

/// The damage field after the first held cycle of the bundled aggregate
/// plate, its `[mesostructure.aggregates.damage]` keys given by `law`
/// (α and β lines, or nothing): (contact, D) rows of the snapshot, and
/// which contacts join two aggregate discs.
fn aggregate_first_cycle(law: &str) -> (Vec<f64>, Vec<bool>) {
    let text = std::fs::read_to_string("cases/aggregate_plate.toml")
        .unwrap()
        .replace("damage.c = 5e14", &format!("damage.c = 5e14\n{law}"))
        .replace("plots = true", "plots = false\nsnapshots = [1]")
        .replace("jump = true", "jump = false")
        .replace("max_cycles = 350", "max_cycles = 1");
    let case = Case::from_toml(&text).unwrap();
    let dir = std::env::temp_dir().join(format!(
        "demfat-phase-law-{}-{}",
        std::process::id(),
        law.len()
    ));
    let interrupt = std::sync::atomic::AtomicBool::new(false);
    let opts = demfat::RunOptions {
        out: Some(&dir),
        progress: false,
        interrupt: &interrupt,
        resume: false,
        threads: Some(1),
        allow_large: false,
    };
    let (model, _) = demfat::run_case(&case, &opts).unwrap();
    let mut rows = csv::Reader::from_path(dir.join("damage_000001.csv")).unwrap();
    let damage: Vec<f64> = rows
        .records()
        .map(|r| r.unwrap()[3].parse().unwrap())
        .collect();
    let inside = model.factors.aggregate_contacts(&model.lattice).unwrap();
    assert_eq!(damage.len(), inside.len());
    (damage, inside)
}

#[test]
fn aggregates_follow_their_own_damage_law() {
    let (matrix, inside) = aggregate_first_cycle("");
    let aggregate_contacts = inside.iter().filter(|i| **i).count();
    assert!(aggregate_contacts > 1000, "{aggregate_contacts}");
    // Giving the matrix's own α and β changes nothing.
    let (same, _) = aggregate_first_cycle("damage.alpha = -2.25\ndamage.beta = 4.0");
    assert_eq!(same, matrix);
    // The first cycle is held at the undamaged solve, so every contact
    // gains the same Y = D^(1-α)/(1-α) in both runs: the matrix's contacts
    // keep their D, and an aggregate's reaches D = ((1-α_a) Y)^(1/(1-α_a)).
    let (alpha_m, alpha_a) = (-2.25f64, -1.0f64);
    let (own, _) = aggregate_first_cycle("damage.alpha = -1.0");
    let mut checked = 0;
    for c in 0..own.len() {
        if !inside[c] {
            assert_eq!(own[c], matrix[c], "contact {c}");
            continue;
        }
        let y = matrix[c].powf(1.0 - alpha_m) / (1.0 - alpha_m);
        let expected = ((1.0 - alpha_a) * y).powf(1.0 / (1.0 - alpha_a)).min(1.0);
        assert!(
            (own[c] - expected).abs() <= 1e-12 + 1e-9 * expected,
            "contact {c}: {} against {expected}",
            own[c]
        );
        if expected > 1e-4 {
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked}");
    // Their own β changes their damage and no other.
    let (beta, _) = aggregate_first_cycle("damage.beta = 3.0");
    assert!((0..beta.len()).all(|c| inside[c] || beta[c] == matrix[c]));
    assert!((0..beta.len()).any(|c| inside[c] && beta[c] != matrix[c]));
}
