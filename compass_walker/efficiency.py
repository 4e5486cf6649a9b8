"""Gait efficiency: the descriptors of one step (Eqs. 28-31, 39) and the specific resistance.

:func:`step_record` is the one place a step's descriptors are computed, from what the step
produced (its end states, the impact and the actuator work); the simulation
(``HybridStepper``), the analyzer component (and so the ROS analyzer and bag analysis) call it.
The sampled-trajectory helpers below (:func:`specific_resistance`, :func:`efficiency_bound`)
recompute the same quantities from samples, for checks and plots.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.integrate import simpson, trapezoid

from .gait import StepRecord
from .impact import ImpactResult
from .models import CompassModel

METHODS = ("trapezoid", "simpson")


def abs_powers(d1, d2, u1, u2):
    """(|dtheta1 u1|, |dthetaH u2|) with dthetaH = dtheta1 - dtheta2: the integrands of the absolute
    ankle and hip work in Eq. 29 (floats or arrays)."""
    return abs(d1 * u1), abs((d1 - d2) * u2)


def per_weight_and_distance(model: CompassModel, energy: float, com_advance: float) -> float:
    """energy / (M g dXg); inf if dXg <= 0. With the absolute actuator work over a step it is the
    specific resistance p / (M g v) (Eqs. 28-30: p = W / T, v = dXg / T); with the restored
    energy, its lower bound (Eq. 31)."""
    p = model.params
    return energy / (p.M * p.g * com_advance) if com_advance > 0.0 else math.inf


def real_work(model: CompassModel, abs_work: Sequence[float]) -> float:
    """The absolute work of the model's real actuators (the virtual ankle of R > 0 models excluded)."""
    return float(sum(w for w, is_real in zip(abs_work, model.real_actuators) if is_real))


def step_record(model: CompassModel, *, step_index: int, stance_leg: int, t_start: float,
                x_start: Sequence[float], contact_x: float, t_end: float, x_minus: Sequence[float],
                impact: ImpactResult, abs_work: Sequence[float]) -> StepRecord:
    """The descriptors of one step from what it produced.

    ``x_start`` (0+) and ``x_minus`` (T-) are in the step frame; ``contact_x`` is the world X of
    the stance contact point at 0+, ``impact`` the heel strike at ``x_minus`` and ``abs_work``
    (ankle, hip) the integrals of :func:`abs_powers` over the step (J). Period T = t_end - t_start;
    step length = the contact point's roll plus its jump at the impact; CoM advance dXg and restored
    energy E(T-) - E(0+) (Eq. 31) from the end states; specific resistance (Eqs. 28-30) from the
    real actuators' work; heel-strike loss -dE_hs (Eq. 39) from the impact.
    """
    x0 = tuple(float(v) for v in x_start[:4])
    xm = tuple(float(v) for v in x_minus[:4])
    X0, *_, E0 = model.point(x0)
    Xm, *_, Em = model.point(xm)
    dX = Xm - X0
    roll = float(model.contact_x(np.array(xm[:2])) - model.contact_x(np.array(x0[:2])))
    ankle, hip = (float(w) for w in abs_work)
    return StepRecord(
        step_index=int(step_index), t_start=float(t_start), period=float(t_end) - float(t_start), x_start=x0,
        x_minus=xm, x_plus=impact.x_plus, stance_leg=int(stance_leg), contact_x=float(contact_x),
        step_length=roll + impact.contact_jump, com_advance=dX, restored_energy=Em - E0,
        heel_strike_loss=impact.energy_lost, ankle_abs_work=ankle, hip_abs_work=hip,
        specific_resistance=per_weight_and_distance(model, real_work(model, (ankle, hip)), dX), N=impact.N)


# ---- sampled trajectories ------------------------------------------------------------------------
def _integrate(y: np.ndarray, t: np.ndarray, method: str) -> float:
    """Integral of samples ``y`` over times ``t``; Simpson per stretch between repeated times (jumps)."""
    if method == "trapezoid":
        return float(trapezoid(y, t))
    if method != "simpson":
        raise ValueError(f"method must be one of {', '.join(METHODS)} (got {method!r})")
    cuts = np.flatnonzero(np.diff(t) <= 0.0) + 1
    total = 0.0
    for a, b in zip([0, *cuts], [*cuts, len(t)]):
        if b - a >= 3:
            total += float(simpson(y[a:b], x=t[a:b]))
        elif b - a == 2:
            total += float(trapezoid(y[a:b], t[a:b]))
    return total


def actuator_power(model: CompassModel, x: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Sum of |power| over the model's real actuators (the integrand of Eq. 29), shape (N,)."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    u = np.atleast_2d(np.asarray(u, dtype=float))
    return np.stack(abs_powers(x[:, 2], x[:, 3], u[:, 0], u[:, 1]), -1) @ np.asarray(model.real_actuators, float)


def com_advance(model: CompassModel, x: np.ndarray) -> float:
    """dXg = Xg(T-) - Xg(0+) between the first and last samples of one step (Eq. 30)."""
    X = model.com(np.asarray(x, dtype=float)[[0, -1], :2])[:, 0]
    return float(X[1] - X[0])


def specific_resistance(model: CompassModel, t: np.ndarray, x: np.ndarray, u: np.ndarray,
                        method: str = "trapezoid") -> float:
    """int |real power| dt / (M g dXg) over one step's samples (Eqs. 28-30); inf if dXg <= 0."""
    work = _integrate(actuator_power(model, x, u), np.asarray(t, dtype=float), method)
    return per_weight_and_distance(model, work, com_advance(model, x))


def efficiency_bound(model: CompassModel, x: np.ndarray) -> float:
    """dE / (M g dXg) over one step's samples (Eq. 31): the least specific resistance; tan(phi) under VPDW."""
    x = np.asarray(x, dtype=float)
    dE = float(model.energy(x[-1]) - model.energy(x[0]))
    return per_weight_and_distance(model, dE, com_advance(model, x))
