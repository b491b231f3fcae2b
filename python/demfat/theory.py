"""The homogeneous L2R state of SPEC §3, from the Rust core's
``demfat::theory`` (the references ``demfat validate`` compares with).

Imposed strain: ``D(N) = ((1-α) N C ε^(β+1) g(R)/(β+1))^(1/(1-α))`` and the
stiffness ratio is ``1 - D``; imposed stress: ``dN/dD`` integrated
numerically. ``g(R) = 1 - R^(β+1)`` for 0 ≤ R < 1 and 1 for R < 0.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

from . import _core


def _points(*arrays):
    shaped = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in arrays])
    return shaped[0].shape, [a.ravel().tolist() for a in shaped]


def cycles_to_damage(alpha, beta, c, amplitude, damage, ratio=-1.0, control="strain",
                     young: Optional[float] = None) -> np.ndarray:
    """Cycles for the homogeneous state to reach ``damage`` (arrays
    broadcast): ``amplitude`` a strain, or a stress in Pa with ``young``."""
    shape, (a, r, d) = _points(amplitude, ratio, damage)
    n = _core.cycles_to_damage(control, float(alpha), float(beta), float(c), a, r, d, young)
    return np.asarray(n).reshape(shape)


def damage_after(alpha, beta, c, amplitude, cycles, ratio=-1.0, control="strain",
                 young: Optional[float] = None) -> np.ndarray:
    """The homogeneous state's damage after ``cycles`` (arrays broadcast)."""
    shape, (a, r, n) = _points(amplitude, ratio, cycles)
    d = _core.damage_after(control, float(alpha), float(beta), float(c), a, r, n, young)
    return np.asarray(d).reshape(shape)
