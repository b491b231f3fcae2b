"""demfat.calibrate against the closed forms and against demfat runs."""

import numpy as np
import pandas as pd
import pytest

import demfat
from demfat import calibrate, theory
from conftest import ROOT, load_case

ALPHA, BETA, C = -2.25, 4.0, 5e16
AMPLITUDES = [1.0e-4, 1.125e-4, 1.25e-4, 1.375e-4, 1.5e-4]


def synthetic_curves(control="strain", noise=0.002, seed=1, young=None, amplitudes=AMPLITUDES):
    """Stiffness-reduction curves of the homogeneous state (SPEC §3) to
    E/E0 = 0.5, 25 log-spaced cycles each, with Gaussian noise on E/E0."""
    rng = np.random.default_rng(seed)
    frames = []
    for a in amplitudes:
        life = theory.cycles_to_damage(ALPHA, BETA, C, a, 0.5, control=control, young=young)
        n = np.unique(np.round(np.geomspace(1, life, 25)))
        d = theory.damage_after(ALPHA, BETA, C, a, n, control=control, young=young)
        frames.append(pd.DataFrame({"amplitude": a, "cycles": n, "stiffness_ratio": 1 - d + rng.normal(0, noise, n.size)}))
    return pd.concat(frames, ignore_index=True)


def test_theory_matches_the_reference_life():
    # SPEC §3: E/E0 = 0.5 at N = 105.98 for the article's plate.
    assert theory.cycles_to_damage(ALPHA, BETA, C, 1.25e-4, 0.5) == pytest.approx(105.98, abs=0.01)
    assert theory.damage_after(ALPHA, BETA, C, 1.25e-4, 105.98) == pytest.approx(0.5, abs=1e-4)


def test_l2r_recovers_the_parameters_of_synthetic_strain_curves():
    fit = calibrate.l2r(synthetic_curves())
    assert fit["alpha"] == pytest.approx(ALPHA, rel=0.01)
    assert fit["beta"] == pytest.approx(BETA, rel=0.01)
    assert fit["c"] == pytest.approx(C, rel=0.05)
    for name, value in [("alpha", ALPHA), ("beta", BETA), ("c", C)]:
        lo, hi = fit.ci[name]
        assert lo < value < hi, (name, fit)
    # Without noise the fit is exact.
    exact = calibrate.l2r(synthetic_curves(noise=0.0))
    assert exact["alpha"] == pytest.approx(ALPHA, rel=1e-6)
    assert exact["c"] == pytest.approx(C, rel=1e-5)


def test_l2r_under_imposed_stress():
    young = 30e9
    curves = synthetic_curves("stress", noise=0.0, young=young, amplitudes=[2.5e6, 3e6, 3.5e6])
    fit = calibrate.l2r(curves, control="stress", young=young)
    assert fit["alpha"] == pytest.approx(ALPHA, rel=1e-3)
    assert fit["beta"] == pytest.approx(BETA, rel=1e-3)
    assert fit["c"] == pytest.approx(C, rel=1e-2)


def test_l2r_recovers_the_parameters_of_demfat_runs():
    case = load_case(ROOT / "cases" / "uncracked_plate.toml")
    case["geometry"]["diameter"] = 0.004
    frames = []
    for a in AMPLITUDES:
        case["loading"]["amplitude"] = a
        h = demfat.run(case).history
        frames.append(pd.DataFrame({"amplitude": a, "cycles": h["cycle"], "stiffness_ratio": h["stiffness_ratio"]}))
    fit = calibrate.l2r(pd.concat(frames))
    assert fit["alpha"] == pytest.approx(ALPHA, rel=0.03)
    assert fit["beta"] == pytest.approx(BETA, rel=0.03)
    assert fit["c"] == pytest.approx(C, rel=0.15)


def test_l2r_bad_input_names_the_problem():
    curves = synthetic_curves()
    with pytest.raises(ValueError, match="stiffness_ratio"):
        calibrate.l2r(curves.drop(columns="stiffness_ratio"))
    with pytest.raises(ValueError, match="two amplitudes"):
        calibrate.l2r(curves[curves.amplitude == AMPLITUDES[0]])
    with pytest.raises(ValueError, match="young"):
        calibrate.l2r(curves, control="stress")


def test_paris_on_the_centre_cracked_plate():
    run = demfat.run(ROOT / "cases" / "centre_crack_a0_10mm.toml")
    assert len(run.events) > 20
    # events.csv's dadn is the law's rate at each rupture: the fit returns the case's law.
    law = calibrate.paris(run.events)
    assert law["m"] == pytest.approx(1.03, rel=1e-9)
    assert law["c"] == pytest.approx(3e-10, rel=1e-6)
    # Measured from the crack length against cycles, as a laboratory does.
    measured = calibrate.paris(run.events, rate="secant")
    assert measured["m"] == pytest.approx(1.03, rel=0.10)
    rates = calibrate.growth_rates(run.events)
    assert (rates["dadn"] > 0).all() and rates["crack_length"].is_monotonic_increasing
    with pytest.raises(ValueError, match="rate"):
        calibrate.paris(run.events, rate="fitted")
