"""Gait efficiency from sampled trajectories: specific resistance (Eqs. 28-31) and per-step metrics.

:func:`step_metrics` turns raw state and torque streams (a simulation's trajectory, or a recorded
bag) plus the heel-strike times or indices into the descriptors of ``GaitMetrics.msg``.

Sampling error of :func:`step_metrics`, for samples dt apart and no samples at the impacts:

* The step ends are not sampled. Each end state is reached from the nearest sample by one Taylor
  step of the dynamics under that sample's torque (angles to second, rates to first order, h < dt):
  O(dt^2) errors in step_length and heel_strike_loss. com_advance, restored_energy and the work
  are the samples' own values plus trapezoids over the two end pieces, whose torque is the
  nearest sample's: O(dt^2). Exact pre/post-impact states (``pre_impact_states`` /
  ``post_impact_states``, e.g. from HeelStrike messages) make the end states exact.
* Heel-strike *times* give the exact period; with *indices* the impact time is the first-order
  root of theta1 + theta2 from the last pre-impact sample: O(dt^2).
* The work integral of Eq. 29 is O(dt^2) (trapezoid) or O(dt^4) (Simpson) for a smooth
  integrand. Where |power| has kinks (a sign change) or jumps (zero-order-hold torques change
  at every control tick: samples there should come in pairs at one time, old and new torque)
  the error is O(dt^2) per kink; a held-torque stream sampled once per tick with the new
  torque only is O(dt) (about dt/2 int |dtheta du/dt| dt).
Measured on the Table I UVPDW gait (test_energy_analysis.py): worst relative error over all the
descriptors 7e-4 at dt = 10 ms and 2e-5 at dt = 1 ms, largest just after the impacts.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson, trapezoid

from .energy import input_power
from .impact import heel_strike
from .models import CompassModel

METHODS = ("trapezoid", "simpson")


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
    return np.abs(input_power(x, u)) @ np.asarray(model.real_actuators, dtype=float)


def com_advance(model: CompassModel, x: np.ndarray) -> float:
    """dXg = Xg(T-) - Xg(0+) between the first and last samples of one step (Eq. 30)."""
    X = model.com(np.asarray(x, dtype=float)[[0, -1], :2])[:, 0]
    return float(X[1] - X[0])


def specific_resistance(model: CompassModel, t: np.ndarray, x: np.ndarray, u: np.ndarray,
                        method: str = "trapezoid") -> float:
    """p / (M g v) = int |real power| dt / (M g dXg) over one step's samples (Eqs. 28-30); inf if dXg <= 0."""
    t = np.asarray(t, dtype=float)
    work = _integrate(actuator_power(model, x, u), t, method)
    dX = com_advance(model, x)
    p = model.params
    return work / (p.M * p.g * dX) if dX > 0.0 else math.inf


def efficiency_bound(model: CompassModel, x: np.ndarray) -> float:
    """dE / (M g dXg) over one step's samples (Eq. 31): the least specific resistance; tan(phi) under VPDW."""
    x = np.asarray(x, dtype=float)
    dE = float(model.energy(x[-1]) - model.energy(x[0]))
    dX = com_advance(model, x)
    p = model.params
    return dE / (p.M * p.g * dX) if dX > 0.0 else math.inf


@dataclass(frozen=True)
class StepMetrics:
    """One step's descriptors; names and units as in ``GaitMetrics.msg`` (``t_end`` is its stamp)."""

    step_index: int
    t_end: float  # time of the heel strike ending the step (s)
    period: float  # s
    step_length: float  # m, next step's contact point at 0+ minus this one's (roll + jump)
    com_advance: float  # m
    speed: float  # m/s
    specific_resistance: float  # -
    restored_energy: float  # J
    heel_strike_loss: float  # J, >= 0


def _extrapolate(accel, x: np.ndarray, u: np.ndarray, h: float) -> np.ndarray:
    """State h seconds from sample ``x`` under torque ``u``: angles to second, rates to first order."""
    dd = np.array(accel(*map(float, x), float(u[0]), float(u[1])))
    return np.concatenate([x[:2] + h * x[2:4] + 0.5 * h * h * dd, x[2:4] + h * dd])


def _end_pieces(y: np.ndarray, t: np.ndarray) -> float:
    """Trapezoid integral of ``y`` over the first and the last interval of ``t`` only."""
    return 0.5 * float((y[0] + y[1]) * (t[1] - t[0]) + (y[-2] + y[-1]) * (t[-1] - t[-2]))


def _boundaries(t: np.ndarray, x: np.ndarray, times, indices) -> tuple[np.ndarray, np.ndarray]:
    """(time, index of the first post-impact sample) of each heel strike."""
    if (times is None) == (indices is None):
        raise ValueError("give exactly one of heel_strike_times and heel_strike_indices")
    if times is not None:
        times = np.asarray(times, dtype=float)
        first = np.searchsorted(t, times, side="left")
        for k, tk in enumerate(times):  # a sample at the impact time is post-impact only if theta1 < 0
            while first[k] < len(t) and t[first[k]] == tk and x[first[k], 0] > 0.0:
                first[k] += 1
        return times, first
    first = np.asarray(indices, dtype=int)
    if first.size and (first.min() < 0 or first.max() > len(t)):
        raise ValueError(f"heel_strike_indices must be in [0, {len(t)}] (got {first.min()}..{first.max()})")
    times = np.full(len(first), t[0] if len(t) else math.nan)
    for k, i in enumerate(first):
        if i > 0:  # first-order root of theta1 + theta2 after the last pre-impact sample, before the next
            e, de = x[i - 1, 0] + x[i - 1, 1], x[i - 1, 2] + x[i - 1, 3]
            root = t[i - 1] - e / de if de > 0.0 else t[i - 1]
            times[k] = min(max(root, t[i - 1]), t[i] if i < len(t) else math.inf)
    return times, first


def step_metrics(model: CompassModel, t: Sequence[float], x: np.ndarray, u: np.ndarray, *,
                 heel_strike_times: Sequence[float] | None = None,
                 heel_strike_indices: Sequence[int] | None = None,
                 pre_impact_states: np.ndarray | None = None, post_impact_states: np.ndarray | None = None,
                 first_step_index: int = 0, method: str = "trapezoid") -> list[StepMetrics]:
    """Per-step descriptors from sampled streams: times ``t`` (N,), states ``x`` (N, 4), torques ``u`` (N, 2).

    Steps are the stretches between consecutive heel strikes, given either as their times or as
    the index of each step's first (post-impact) sample; a stream that starts at a step start
    (a reset) may list ``t[0]`` (or index 0) as its first boundary. ``pre_impact_states`` and
    ``post_impact_states`` (K, 4), aligned with the boundaries (NaN rows = unknown), make the
    step ends exact; otherwise they are extrapolated from the nearest sample. Step j runs from
    boundary j to j + 1 and gets index ``first_step_index + j``. See the module docstring for the
    sampling error. A step with fewer than one sample is skipped.
    """
    t = np.asarray(t, dtype=float)
    x = np.atleast_2d(np.asarray(x, dtype=float))
    u = np.atleast_2d(np.asarray(u, dtype=float))
    if not (len(t) == len(x) == len(u)):
        raise ValueError(f"t, x and u must have the same length (got {len(t)}, {len(x)}, {len(u)})")
    times, first = _boundaries(t, x, heel_strike_times, heel_strike_indices)
    K = len(times)
    pre = np.full((K, 4), np.nan) if pre_impact_states is None else np.asarray(pre_impact_states, dtype=float)
    post = np.full((K, 4), np.nan) if post_impact_states is None else np.asarray(post_impact_states, dtype=float)
    if pre.shape != (K, 4) or post.shape != (K, 4):
        raise ValueError(f"pre/post_impact_states must have shape ({K}, 4), one row per heel strike")
    accel = model.accel_fn()
    p = model.params
    out: list[StepMetrics] = []
    for j in range(K - 1):
        i0, i1 = int(first[j]), int(first[j + 1])
        if i1 <= i0:
            continue
        ta, tb = float(times[j]), float(times[j + 1])
        xa = post[j] if np.all(np.isfinite(post[j])) else _extrapolate(accel, x[i0], u[i0], ta - t[i0])
        xb = pre[j + 1] if np.all(np.isfinite(pre[j + 1])) else \
            _extrapolate(accel, x[i1 - 1], u[i1 - 1], tb - t[i1 - 1])
        # the samples' own values between the first and last sample, trapezoids on the two short end pieces
        ts = np.concatenate([[ta], t[i0:i1], [tb]])
        xs = np.concatenate([xa[None], x[i0:i1], xb[None]])
        us = np.concatenate([u[i0:i0 + 1], u[i0:i1], u[i1 - 1:i1]])
        power, real = input_power(xs, us).sum(1), actuator_power(model, xs, us)
        Xg, dXg = model.com(xs[[1, -2], :2])[:, 0], model.com_velocity(xs)[:, 0]
        E = model.energy(xs[[1, -2]])
        dX = float(Xg[1] - Xg[0]) + _end_pieces(dXg, ts)
        work = _integrate(real[1:-1], ts[1:-1], method) + _end_pieces(real, ts)
        period = tb - ta
        out.append(StepMetrics(
            step_index=first_step_index + j, t_end=tb, period=period,
            step_length=float(model.contact_x(xb[:2]) - model.contact_x(xa[:2]))
            + model.contact_jump(float(xb[0]), float(xb[1])), com_advance=dX,
            speed=dX / period if period > 0.0 else math.nan,
            specific_resistance=work / (p.M * p.g * dX) if dX > 0.0 else math.inf,
            restored_energy=float(E[1] - E[0]) + _end_pieces(power, ts),
            heel_strike_loss=heel_strike(model, xb).energy_lost))
    return out
