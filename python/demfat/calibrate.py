"""Fits of the contact laws to what a laboratory measures.

- :func:`l2r`: α, β and C of the L2R damage law from stiffness-reduction
  curves of uncracked specimens at several amplitudes.
- :func:`paris`: c and m of the Paris law from (ΔK, da/dN).

Both return a :class:`Fit`: the estimates, their standard errors and
confidence intervals (from the Jacobian at the optimum and Student's t).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
import pandas as pd
from scipy import optimize, stats

from . import theory


@dataclass
class Fit:
    """A least-squares fit: ``values[name]``, ``stderr[name]`` and
    ``ci[name] = (low, high)`` at ``confidence``; ``n`` points,
    ``residual_std`` the residuals' standard deviation (in ln N for
    :func:`l2r`, in ln da/dN for :func:`paris`)."""

    values: dict
    stderr: dict
    ci: dict
    n: int
    residual_std: float
    confidence: float

    def __getitem__(self, name: str) -> float:
        return self.values[name]

    def __repr__(self) -> str:
        parts = [
            f"{k} = {v:.6g} [{self.ci[k][0]:.6g}, {self.ci[k][1]:.6g}]" for k, v in self.values.items()
        ]
        return f"Fit({', '.join(parts)}; n = {self.n}, {self.confidence:.0%} intervals)"


def _column(frame: pd.DataFrame, *names: str) -> np.ndarray:
    for name in names:
        if name in frame.columns:
            return frame[name].to_numpy(dtype=float)
    raise ValueError(f"curves: no column {' or '.join(repr(n) for n in names)} (columns: {list(frame.columns)})")


def _interval(estimate, stderr, dof, confidence):
    t = stats.t.ppf(0.5 + confidence / 2.0, dof)
    return estimate - t * stderr, estimate + t * stderr


def l2r(
    curves,
    control: str = "strain",
    *,
    young: Optional[float] = None,
    ratio: float = -1.0,
    max_damage: float = 0.9,
    confidence: float = 0.95,
) -> Fit:
    """Fits α, β and C of the L2R law to stiffness-reduction curves.

    ``curves`` holds one row per measurement: ``amplitude`` (the imposed
    strain, or the stress in Pa under ``control="stress"`` with ``young``
    in Pa), ``cycles`` (or ``cycle``), ``stiffness_ratio`` (E/E0) and
    optionally ``ratio`` (R, else ``ratio``). The specimens are taken as
    uncracked and homogeneous, ``D = 1 - E/E0`` (SPEC §3):

    - α from the curves' shape: under imposed strain ``ln N`` grows as
      ``(1-α) ln D`` at each amplitude;
    - β from the S-N slope: ``ln N`` falls as ``(β+1) ln ε``;
    - C from the level.

    The residuals are ``ln N_model(D) - ln N`` with the homogeneous state's
    cycles to each measured damage (``demfat.theory.cycles_to_damage``: the
    closed form under strain, the integral under stress). Points with
    ``D <= 0`` or ``D > max_damage`` (the failure cascade) are left out.
    """
    frame = pd.DataFrame(curves)
    amplitude = _column(frame, "amplitude")
    cycles = _column(frame, "cycles", "cycle")
    stiffness = _column(frame, "stiffness_ratio")
    r = _column(frame, "ratio") if "ratio" in frame.columns else np.full(len(frame), float(ratio))
    if control not in ("strain", "stress"):
        raise ValueError(f"control = {control!r}: expected 'strain' or 'stress'")
    if control == "stress" and not (young and young > 0):
        raise ValueError("control = 'stress' needs young (E0 in Pa, > 0)")
    damage = 1.0 - stiffness
    keep = (cycles > 0) & (damage > 0) & (damage <= max_damage) & (amplitude > 0)
    if np.unique(amplitude[keep]).size < 2 or keep.sum() < 4:
        raise ValueError(
            "curves: need at least two amplitudes and four points with 0 < 1 - stiffness_ratio <= max_damage"
        )
    a, n, d, r = amplitude[keep], cycles[keep], damage[keep], r[keep]
    strain = a / young if control == "stress" else a

    # Start from the small-damage form, linear in (1-α, β+1, level):
    # ln N = (1-α) ln D - (β+1) ln ε + K.
    design = np.column_stack([np.log(d), -np.log(strain), np.ones_like(d)])
    (q0, p0, k0), *_ = np.linalg.lstsq(design, np.log(n), rcond=None)
    q0, p0 = max(q0, 1e-3), max(p0, 1e-3)
    x0 = np.array([1.0 - q0, p0 - 1.0, -k0 + np.log(p0) - np.log(q0)])

    def residuals(x):
        alpha, beta, log_c = x
        model = theory.cycles_to_damage(alpha, beta, np.exp(log_c), a, d, r, control, young)
        return np.log(model) - np.log(n)

    lower = [-np.inf, -1.0 + 1e-9, -np.inf]
    upper = [1.0 - 1e-9, np.inf, np.inf]
    x0 = np.clip(x0, np.array(lower) + 1e-6, np.array(upper) - 1e-6)
    result = optimize.least_squares(residuals, x0, bounds=(lower, upper), x_scale="jac")
    if not result.success:
        raise RuntimeError(f"calibrate.l2r: the fit did not converge: {result.message}")
    alpha, beta, log_c = result.x
    dof = max(len(n) - 3, 1)
    s2 = float(result.fun @ result.fun) / dof
    cov = np.linalg.pinv(result.jac.T @ result.jac) * s2
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    lo_c, hi_c = _interval(log_c, se[2], dof, confidence)
    c = float(np.exp(log_c))
    return Fit(
        values={"alpha": float(alpha), "beta": float(beta), "c": c},
        stderr={"alpha": float(se[0]), "beta": float(se[1]), "c": float(c * se[2])},
        ci={
            "alpha": tuple(map(float, _interval(alpha, se[0], dof, confidence))),
            "beta": tuple(map(float, _interval(beta, se[1], dof, confidence))),
            "c": (float(np.exp(lo_c)), float(np.exp(hi_c))),
        },
        n=int(len(n)),
        residual_std=float(np.sqrt(s2)),
        confidence=confidence,
    )


def growth_rates(events) -> pd.DataFrame:
    """Secant growth rates from a crack's length against cycles (the
    secant method of ASTM E647): the crack length at each cycle where it
    grew (the largest ``crack_length`` of that cycle's ruptures), then
    ``da/dN = Δa/ΔN`` between successive ones, with ΔK the mean of the two
    ends' mean ``delta_k``. Returns ``cycle, crack_length, delta_k, dadn``
    (the cycle and length at each interval's end)."""
    frame = pd.DataFrame(events)
    for name in ("cycle", "crack_length", "delta_k"):
        if name not in frame.columns:
            raise ValueError(f"events: no column {name!r} (columns: {list(frame.columns)})")
    per_cycle = frame.groupby("cycle").agg(crack_length=("crack_length", "max"), delta_k=("delta_k", "mean"))
    per_cycle = per_cycle.sort_index()
    grew = per_cycle["crack_length"] > per_cycle["crack_length"].cummax().shift(1, fill_value=-np.inf)
    points = per_cycle[grew].reset_index()
    n = points["cycle"].to_numpy(dtype=float)
    a = points["crack_length"].to_numpy()
    k = points["delta_k"].to_numpy()
    return pd.DataFrame(
        {
            "cycle": n[1:],
            "crack_length": a[1:],
            "delta_k": 0.5 * (k[1:] + k[:-1]),
            "dadn": np.diff(a) / np.diff(n),
        }
    )


def paris(events, rate: str = "column", *, confidence: float = 0.95) -> Fit:
    """Fits ``da/dN = c ΔK^m`` (m/cycle, Pa·√m) by least squares in
    ``ln da/dN = ln c + m ln ΔK``.

    ``rate="column"`` takes the ``delta_k`` and ``dadn`` columns as they are
    (measured pairs; in demfat's events.csv, ``dadn`` is the law's rate at
    each rupture, so this returns the case's own c and m).
    ``rate="secant"`` measures da/dN from the crack length against cycles
    instead (:func:`growth_rates`), as a laboratory does.
    """
    frame = pd.DataFrame(events)
    if rate == "secant":
        frame = growth_rates(frame)
    elif rate != "column":
        raise ValueError(f"rate = {rate!r}: expected 'column' or 'secant'")
    for name in ("delta_k", "dadn"):
        if name not in frame.columns:
            raise ValueError(f"events: no column {name!r} (columns: {list(frame.columns)})")
    k = frame["delta_k"].to_numpy(dtype=float)
    v = frame["dadn"].to_numpy(dtype=float)
    keep = (k > 0) & (v > 0) & np.isfinite(k) & np.isfinite(v)
    if keep.sum() < 3 or np.ptp(np.log(k[keep])) == 0.0:
        raise ValueError("events: need at least three points with distinct delta_k > 0 and dadn > 0")
    x, y = np.log(k[keep]), np.log(v[keep])
    fit = stats.linregress(x, y)
    dof = max(len(x) - 2, 1)
    lo_c, hi_c = _interval(fit.intercept, fit.intercept_stderr, dof, confidence)
    c = float(np.exp(fit.intercept))
    residual = y - (fit.intercept + fit.slope * x)
    return Fit(
        values={"c": c, "m": float(fit.slope)},
        stderr={"c": float(c * fit.intercept_stderr), "m": float(fit.stderr)},
        ci={
            "c": (float(np.exp(lo_c)), float(np.exp(hi_c))),
            "m": tuple(map(float, _interval(fit.slope, fit.stderr, dof, confidence))),
        },
        n=int(len(x)),
        residual_std=float(np.sqrt(residual @ residual / dof)),
        confidence=confidence,
    )
