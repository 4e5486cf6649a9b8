"""Independent reference for the passive point-feet compass gait from Drake's ``CompassGait``.

Drake (PyPI ``drake``, ``import pydrake``) is an optional dependency: everything Drake-specific
imports it lazily, so the scipy sanity-check simulator and the convention mapping work without it.

Conventions (docs/conventions.md, docs/drake.md):

* Drake's continuous state is ``[stance, swing, stancedot, swingdot]``; both angles are measured
  from the *world vertical* to the leg's foot->hip vector, positive towards world +x, and the ramp
  descends towards +x with slope ``gamma``.
* Ours is ``[theta1, theta2, dtheta1, dtheta2]`` measured from the *slope normal*, positive in the
  walking (downhill, +X) direction. The slope normal is the world vertical rotated by ``gamma``
  towards +x, hence ``theta1 = stance - gamma``, ``theta2 = swing - gamma`` and the rates are equal.

Run ``python benchmarks/drake_compass.py`` (with pydrake importable) for the full report.
"""
from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

SLOPE = 0.0525
"""Drake's default ``CompassGaitParams.slope`` (rad), the slope of the cross-check."""

TABLE_I = {"mass_hip": 10.0, "mass_leg": 5.0, "length_leg": 1.0, "center_of_mass_leg": 0.5, "gravity": 9.81}
"""Our Table I in Drake's parameter names (``center_of_mass_leg`` is measured from the hip: our b)."""

DRAKE_DEMO_STATE = (0.0, 0.0, 0.4, -2.0)
"""Initial state of Drake's examples/compass_gait/simulate.cc, in Drake's convention."""

UNSTABLE_GUESS = (-0.26, 0.26, 1.2, 0.7)
"""Rough (2-digit) post-impact guess, our convention, for the short-period (unstable) gait."""

MIN_HIP_ANGLE = 0.05
"""A foot contact with |theta1 - theta2| below this (rad) is a mid-stance scuff, not a step."""

MAX_STANCE_ANGLE = 1.3
"""|theta1| beyond this (rad) is a fall."""

INTEGRATORS = {"rk5": "runge_kutta5", "rk3": "runge_kutta3", "default": None}
"""Our integrator names -> Drake integration schemes (``default``: the Simulator's own RK3)."""


# --------------------------------------------------------------------------------------------
# Convention mapping
# --------------------------------------------------------------------------------------------
def ours_from_drake(x_drake: Sequence[float], slope: float = SLOPE) -> np.ndarray:
    """Drake ``[stance, swing, stancedot, swingdot]`` -> ours ``[theta1, theta2, dtheta1, dtheta2]``."""
    st, sw, dst, dsw = (float(v) for v in x_drake)
    return np.array([st - slope, sw - slope, dst, dsw])


def drake_from_ours(x: Sequence[float], slope: float = SLOPE) -> np.ndarray:
    """Ours ``[theta1, theta2, dtheta1, dtheta2]`` -> Drake ``[stance, swing, stancedot, swingdot]``."""
    t1, t2, w1, w2 = (float(v) for v in x)
    return np.array([t1 + slope, t2 + slope, w1, w2])


def section(x: Sequence[float]) -> np.ndarray:
    """Post-impact state -> section coordinates (theta1, dtheta1, dtheta2); theta2 = -theta1 there."""
    return np.array([x[0], x[2], x[3]], dtype=float)


def from_section(z: Sequence[float]) -> np.ndarray:
    """Section coordinates (theta1, dtheta1, dtheta2) -> post-impact state with theta2 = -theta1."""
    return np.array([z[0], -z[0], z[1], z[2]], dtype=float)


def drake_version() -> str:
    """The installed ``drake`` distribution's version (raises ImportError without it)."""
    from importlib.metadata import PackageNotFoundError, version

    import pydrake  # noqa: F401  (fails early with ImportError when Drake is missing)

    try:
        return version("drake")
    except PackageNotFoundError:  # a source build: no distribution metadata
        return "unknown (pydrake without package metadata)"


class GaitError(RuntimeError):
    """A step that did not end in a heel strike: ``kind`` is 'fall' or 'timeout'."""

    def __init__(self, kind: str, message: str) -> None:
        super().__init__(message)
        self.kind = kind


@dataclass
class Step:
    """One step from a post-impact state: pre/post-impact states (ours), duration, scuffs skipped."""

    x_minus: np.ndarray
    x_plus: np.ndarray
    period: float
    scuffs_ignored: int = 0
    toe_advance: float = math.nan  # Drake's stance-toe displacement along the ramp (m), nan for scipy


# --------------------------------------------------------------------------------------------
# Generic fixed-point machinery (shared by the Drake and the scipy maps)
# --------------------------------------------------------------------------------------------
def fd_jacobian(P: Callable[[np.ndarray], np.ndarray], z: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central finite-difference Jacobian of a section map."""
    J = np.empty((len(z), len(z)))
    for i in range(len(z)):
        dz = np.zeros(len(z))
        dz[i] = h
        J[:, i] = (P(z + dz) - P(z - dz)) / (2.0 * h)
    return J


def newton_fixed_point(P: Callable[[np.ndarray], np.ndarray], z0: Sequence[float], tol: float = 1e-12,
                       max_iter: int = 12, h: float = 1e-6) -> tuple[np.ndarray, float, np.ndarray]:
    """Newton on F(z) = P(z) - z with a finite-difference Jacobian: (z*, |F(z*)|_inf, dP/dz at z*).

    Stops at ``tol`` or when the residual stops decreasing (the map's own numerical noise floor).
    """
    z = np.asarray(z0, dtype=float).copy()
    F = P(z) - z
    res = float(np.max(np.abs(F)))
    J = fd_jacobian(P, z, h)
    for _ in range(max_iter):
        if res < tol:
            break
        dz = np.linalg.solve(J - np.eye(len(z)), -F)
        dz *= min(1.0, 0.05 / max(float(np.max(np.abs(dz))), 1e-300))  # damp big steps
        z_new = z + dz
        F_new = P(z_new) - z_new
        res_new = float(np.max(np.abs(F_new)))
        if res_new >= res and res < 1e3 * tol:
            break  # at the noise floor
        z, F, res = z_new, F_new, res_new
        J = fd_jacobian(P, z, h)
    return z, res, J


# --------------------------------------------------------------------------------------------
# Drake
# --------------------------------------------------------------------------------------------
class DrakeWalker:
    """Drake's ``CompassGait`` in a ``Simulator``, stepped heel strike to heel strike (ours in/out).

    Guards Drake's hybrid model: a contact with a hip angle below ``min_hip_angle`` (the mid-stance
    foot scuff, which Drake would count as a step) is ignored by discarding the pending reset
    event; a stance angle beyond ``max_stance_angle`` is a fall and no impact within ``t_max``
    seconds a timeout (Drake detects neither).
    """

    def __init__(self, slope: float = SLOPE, accuracy: float = 1e-10, integrator: str = "rk5",
                 max_step: float = 0.1, min_hip_angle: float = MIN_HIP_ANGLE,
                 max_stance_angle: float = MAX_STANCE_ANGLE, t_max: float = 5.0,
                 monitor: bool = True) -> None:
        from pydrake.examples import CompassGait, CompassGaitParams
        from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator

        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {sorted(INTEGRATORS)} (got {integrator!r})")
        self.slope, self.accuracy, self.integrator_name = float(slope), float(accuracy), integrator
        self.min_hip_angle, self.max_stance_angle, self.t_max = min_hip_angle, max_stance_angle, t_max
        self.plant = CompassGait()
        self.simulator = Simulator(self.plant)
        self.context = self.simulator.get_mutable_context()
        defaults = CompassGaitParams()
        assert np.allclose(defaults.CopyToVector()[:5], list(TABLE_I.values())), "Drake defaults != Table I"
        self.context.get_mutable_numeric_parameter(0).SetFromVector([*TABLE_I.values(), self.slope])
        self.plant.get_input_port(0).FixValue(self.context, [0.0])
        scheme = INTEGRATORS[integrator]
        if scheme is not None:
            self.integrator = ResetIntegratorFromFlags(self.simulator, scheme, max_step)
        else:
            self.integrator = self.simulator.get_mutable_integrator()
        # Both matter: the integrator uses the context's accuracy once it is set, and the witness
        # (heel strike) isolation window is 0.01 * context accuracy seconds.
        self.integrator.set_target_accuracy(self.accuracy)
        self.context.SetAccuracy(self.accuracy)
        self._armed = True
        self._event = ""
        if monitor:
            self.simulator.set_monitor(self._monitor)

    # -- state access ------------------------------------------------------------------------
    def witness(self, x_drake: Sequence[float]) -> float:
        """Drake's FootCollision witness, max(2 slope - stance - swing, swing - stance)."""
        st, sw = float(x_drake[0]), float(x_drake[1])
        return max(2.0 * self.slope - st - sw, sw - st)

    def drake_state(self) -> np.ndarray:
        """The context's continuous state, Drake convention."""
        return np.asarray(self.context.get_continuous_state_vector().CopyToVector(), dtype=float)

    def state(self) -> np.ndarray:
        """The context's continuous state, our convention."""
        return ours_from_drake(self.drake_state(), self.slope)

    def toe(self) -> float:
        """Drake's discrete state: stance toe position along the ramp (m)."""
        return float(self.context.get_discrete_state_vector().GetAtIndex(0))

    def set_state(self, x: Sequence[float], t: float = 0.0, toe: float = 0.0) -> None:
        """Set time, continuous state (ours) and toe, then Initialize the Simulator."""
        self.context.SetTime(t)
        self.context.SetContinuousState(drake_from_ours(x, self.slope))
        self.context.get_mutable_discrete_state_vector().SetFromVector([toe])
        self._armed = self.witness(drake_from_ours(x, self.slope)) > 0.0
        self.simulator.Initialize()

    def _monitor(self, context: Any) -> Any:
        from pydrake.systems.framework import EventStatus

        xd = context.get_continuous_state_vector().CopyToVector()
        if abs(xd[0] - self.slope) > self.max_stance_angle:
            self._event = "fall"
            return EventStatus.ReachedTermination(self.plant, "fall")
        w = self.witness(xd)
        if w > 0.0:
            self._armed = True
        elif self._armed:  # Drake's witness has triggered: the reset is pending
            self._event = "contact"
            return EventStatus.ReachedTermination(self.plant, "contact")
        return EventStatus.DidNothing()

    # -- stepping ----------------------------------------------------------------------------
    def step(self, x: Sequence[float]) -> Step:
        """One step from state ``x`` (ours) at t = 0 to just after the next (non-scuff) heel strike."""
        self.set_state(x)
        scuffs = 0
        while True:
            self._event = ""
            self.simulator.AdvanceTo(self.t_max)
            x_minus = self.state()
            t = float(self.context.get_time())
            if self._event == "fall":
                raise GaitError("fall", f"fall at t = {t:.4f} s, state {x_minus}")
            if self._event != "contact":
                raise GaitError("timeout", f"no heel strike within {self.t_max} s from {list(x)}")
            if x_minus[0] - x_minus[1] < self.min_hip_angle:
                # Mid-stance scuff: drop Drake's pending reset (Initialize discards pending events)
                # and wait for the witness to go positive again before accepting a contact.
                scuffs += 1
                self._armed = False
                self.simulator.Initialize()
                continue
            toe0 = self.toe()
            self.simulator.AdvancePendingEvents()
            return Step(x_minus, self.state(), t, scuffs, self.toe() - toe0)

    def poincare(self, z: np.ndarray) -> np.ndarray:
        """The map on section coordinates (theta1, dtheta1, dtheta2)."""
        return section(self.step(from_section(z)).x_plus)

    def advance_passive(self, x: Sequence[float], t_end: float) -> tuple[float, int]:
        """Wall time (s) of one ``AdvanceTo(t_end)`` from post-impact ``x`` (setup excluded), heel strikes."""
        self.set_state(x)
        n0 = self.simulator.get_num_unrestricted_updates()
        t0 = time.perf_counter()
        self.simulator.AdvanceTo(t_end)
        elapsed = time.perf_counter() - t0
        return elapsed, self.simulator.get_num_unrestricted_updates() - n0


def drake_fixed_point(slope: float = SLOPE, accuracy: float = 1e-10, integrator: str = "rk5",
                      gait: str = "stable", x0: Sequence[float] | None = None, warmup_steps: int = 60,
                      newton: bool = True) -> dict[str, Any]:
    """Drake's passive period-1 gait on ``slope``.

    ``gait='stable'``: walk ``warmup_steps`` steps from Drake's demo state (or ``x0``, ours), then
    Newton on Drake's Poincare map. ``gait='unstable'``: Newton from ``x0`` (default
    UNSTABLE_GUESS). Returns fixed points in both conventions, period, Floquet multipliers of
    Drake's map (finite differences), residual, step length and the Drake version.
    """
    if gait not in ("stable", "unstable"):
        raise ValueError(f"gait must be 'stable' or 'unstable' (got {gait!r})")
    w = DrakeWalker(slope=slope, accuracy=accuracy, integrator=integrator)
    if gait == "stable":
        x = np.asarray(x0, float) if x0 is not None else ours_from_drake(DRAKE_DEMO_STATE, slope)
        for _ in range(warmup_steps):
            x = w.step(x).x_plus
        z = section(x)
    else:
        z = section(x0 if x0 is not None else UNSTABLE_GUESS)
        warmup_steps = 0
    residual = float(np.max(np.abs(w.poincare(z) - z)))
    J = None
    if newton:
        z, residual, J = newton_fixed_point(w.poincare, z, tol=max(1e-13, 0.01 * accuracy),
                                            h=max(1e-6, 1e4 * accuracy))
    x_star = from_section(z)
    st = w.step(x_star)
    mult = np.linalg.eigvals(J) if J is not None else np.full(3, np.nan)
    return {
        "gait": gait,
        "fixed_point_ours": [float(v) for v in x_star],
        "fixed_point_drake": [float(v) for v in drake_from_ours(x_star, slope)],
        "period": st.period,
        "pre_impact_ours": [float(v) for v in st.x_minus],
        "step_length": st.toe_advance,
        "scuffs_ignored_per_step": st.scuffs_ignored,
        "residual": residual,
        "floquet_multipliers": [complex(v) for v in mult],
        "stable": bool(np.max(np.abs(mult)) < 1.0) if J is not None else None,
        "slope": slope, "accuracy": accuracy, "integrator": integrator, "warmup_steps": warmup_steps,
        "drake_version": drake_version(),
    }


def drake_forward_fixed_point(x_ref: Sequence[float], slope: float = SLOPE, accuracy: float = 1e-8,
                              integrator: str = "rk5", n_steps: int = 60, tail: int = 10) -> dict[str, Any]:
    """Fixed point a setting gives by forward simulation (stable gait) from ``x_ref``, and its error.

    Walks ``n_steps`` steps; ``error`` is the largest |x_k - x_ref|_inf over the last ``tail`` steps
    (post-impact states, ours), ``jitter`` their spread, ``period_error`` likewise for the period.
    """
    w = DrakeWalker(slope=slope, accuracy=accuracy, integrator=integrator)
    x = np.asarray(x_ref, float)
    xs, ts = [], []
    for _ in range(n_steps):
        s = w.step(x)
        x = s.x_plus
        xs.append(x)
        ts.append(s.period)
    last = np.array(xs[-tail:])
    return {"fixed_point_ours": [float(v) for v in last[-1]], "period": ts[-1],
            "error": float(np.max(np.abs(last - np.asarray(x_ref, float)))),
            "jitter": float(np.max(np.ptp(last, axis=0)))}


def drake_step_time(integrator: str = "rk5", accuracy: float = 1e-8, n_steps: int = 200,
                    slope: float = SLOPE, x0: Sequence[float] | None = None, period: float | None = None,
                    repeats: int = 3, monitor: bool = False) -> float:
    """Seconds of wall time per step for Drake's Simulator walking the passive (stable) gait.

    ``monitor=False``: times one ``AdvanceTo`` over ``n_steps + 0.5`` step periods (the C++ loop
    alone; system, context and Initialize excluded) and checks that exactly ``n_steps`` heel
    strikes happened. ``monitor=True``: times ``n_steps`` calls of ``DrakeWalker.step`` (Python
    monitor on every integrator step, Initialize and the reset per step included), the way the
    fixed-point search runs. From the fixed point ``x0`` (ours; default: the scipy reference);
    best of ``repeats``.
    """
    if x0 is None or period is None:
        ref = scipy_fixed_point("stable", slope)
        x0 = ref["fixed_point_ours"] if x0 is None else x0
        period = ref["period"] if period is None else period
    w = DrakeWalker(slope=slope, accuracy=accuracy, integrator=integrator, monitor=monitor)
    best = math.inf
    for _ in range(repeats):
        if monitor:
            x = np.asarray(x0, float)
            t0 = time.perf_counter()
            for _ in range(n_steps):
                x = w.step(x).x_plus
            best = min(best, (time.perf_counter() - t0) / n_steps)
            continue
        elapsed, impacts = w.advance_passive(x0, (n_steps + 0.5) * period)
        if impacts != n_steps:
            raise GaitError("fall", f"{impacts} heel strikes in {n_steps + 0.5} periods ({integrator}, {accuracy:g})")
        best = min(best, elapsed / (n_steps + 0.5))
    return best


def mapping_checks(x: Sequence[float], slope: float = SLOPE) -> dict[str, float]:
    """Independent physical checks of the mapping at state ``x`` (ours), Drake's toe at 0.

    Compares Drake's kinetic and potential energy and its floating-base hip position with the same
    quantities computed from our convention (slope frame, gravity with a +X component), and
    returns the largest discrepancies plus the swing-foot height above the ramp.
    """
    w = DrakeWalker(slope=slope, accuracy=1e-8, monitor=False)
    w.set_state(x)
    t1, t2, w1, w2 = (float(v) for v in x)
    ke, pe = _energy_ours(np.array([t1, t2, w1, w2]), slope)
    fb = w.plant.get_floating_base_state_output_port().Eval(w.context)
    hip_X, hip_Z = TABLE_I["length_leg"] * math.sin(t1), TABLE_I["length_leg"] * math.cos(t1)
    hip_x = hip_X * math.cos(slope) + hip_Z * math.sin(slope)  # slope frame -> world frame
    hip_z = -hip_X * math.sin(slope) + hip_Z * math.cos(slope)
    hip_dX = TABLE_I["length_leg"] * w1 * math.cos(t1)
    hip_dx = hip_dX * math.cos(slope) - TABLE_I["length_leg"] * w1 * math.sin(t1) * math.sin(slope)
    return {
        "kinetic_energy_diff": abs(float(w.plant.CalcKineticEnergy(w.context)) - ke),
        "potential_energy_diff": abs(float(w.plant.CalcPotentialEnergy(w.context)) - pe),
        "hip_position_diff": max(abs(fb[0] - hip_x), abs(fb[2] - hip_z)),
        "hip_velocity_diff": abs(fb[7] - hip_dx),
        "swing_foot_height": TABLE_I["length_leg"] * (math.cos(t1) - math.cos(t2)),
    }


# --------------------------------------------------------------------------------------------
# Independent scipy compass gait (sanity check of the mapping only)
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _P:
    mH: float = TABLE_I["mass_hip"]
    m: float = TABLE_I["mass_leg"]
    b: float = TABLE_I["center_of_mass_leg"]  # hip -> leg mass
    l: float = TABLE_I["length_leg"]
    g: float = TABLE_I["gravity"]
    a: float = field(init=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", self.l - self.b)  # foot -> leg mass


_PAR = _P()


def _energy_ours(x: np.ndarray, slope: float, p: _P = _PAR) -> tuple[float, float]:
    """Kinetic and potential energy from point masses in the slope frame (stance foot at 0)."""
    pos, vel = _kinematics(x[:2], x[2:], np.zeros(2), p)
    ke = 0.5 * sum(mi * float(v @ v) for mi, v in zip((p.m, p.mH, p.m), vel))
    # gravity in the slope frame (X down the slope, Z along the normal): g (sin gamma, -cos gamma)
    pe = sum(mi * p.g * (r[1] * math.cos(slope) - r[0] * math.sin(slope)) for mi, r in zip((p.m, p.mH, p.m), pos))
    return ke, pe


def _kinematics(th: Sequence[float], om: Sequence[float], foot: np.ndarray,
                p: _P = _PAR) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Positions and velocities of [stance mass, hip, swing mass] for a stance foot at ``foot``."""
    t1, t2 = th
    w1, w2 = om
    e1, d1 = np.array([math.sin(t1), math.cos(t1)]), np.array([math.cos(t1), -math.sin(t1)])
    e2, d2 = np.array([math.sin(t2), math.cos(t2)]), np.array([math.cos(t2), -math.sin(t2)])
    hip = foot + p.l * e1
    return [foot + p.a * e1, hip, hip - p.b * e2], [p.a * w1 * d1, p.l * w1 * d1, p.l * w1 * d1 - p.b * w2 * d2]


def _cross(r: np.ndarray, v: np.ndarray) -> float:
    return float(r[0] * v[1] - r[1] * v[0])


def scipy_rhs(t: float, x: np.ndarray, slope: float = SLOPE, p: _P = _PAR) -> list[float]:
    """Goswami compass-gait stance dynamics in our convention (Lagrange, point masses, slope)."""
    t1, t2, w1, w2 = x
    c, s = math.cos(t1 - t2), math.sin(t1 - t2)
    M = np.array([[p.mH * p.l**2 + p.m * (p.a**2 + p.l**2), -p.m * p.l * p.b * c],
                  [-p.m * p.l * p.b * c, p.m * p.b**2]])
    h = np.array([-p.m * p.l * p.b * s * w2**2 - (p.mH * p.l + p.m * (p.a + p.l)) * p.g * math.sin(t1 + slope),
                  p.m * p.l * p.b * s * w1**2 + p.m * p.b * p.g * math.sin(t2 + slope)])
    dw = np.linalg.solve(M, -h)
    return [w1, w2, float(dw[0]), float(dw[1])]


def scipy_impact(x_minus: Sequence[float], p: _P = _PAR) -> np.ndarray:
    """Plastic heel strike by angular-momentum conservation (whole walker about the new contact,
    the new swing leg about the hip), then leg exchange; no double support."""
    t1, t2, w1, w2 = (float(v) for v in x_minus)
    pos, vel = _kinematics((t1, t2), (w1, w2), np.zeros(2), p)
    hip = pos[1]
    new_foot = hip - p.l * np.array([math.sin(t2), math.cos(t2)])
    ms = (p.m, p.mH, p.m)
    rhs = [sum(mi * _cross(r - new_foot, v) for mi, r, v in zip(ms, pos, vel)), p.m * _cross(pos[0] - hip, vel[0])]
    A = np.zeros((2, 2))
    for j in range(2):  # post-impact momenta are linear in the new rates: build columns
        pos2, vel2 = _kinematics((t2, t1), np.eye(2)[j], new_foot, p)  # new stance leg = old swing leg
        A[0, j] = sum(mi * _cross(r - new_foot, v) for mi, r, v in zip((p.m, p.mH, p.m), pos2, vel2))
        A[1, j] = p.m * _cross(pos2[2] - hip, vel2[2])
    w_plus = np.linalg.solve(A, rhs)
    return np.array([t2, t1, w_plus[0], w_plus[1]])


def scipy_step(x: Sequence[float], slope: float = SLOPE, rtol: float = 1e-12, t_max: float = 5.0,
               min_hip_angle: float = MIN_HIP_ANGLE) -> Step:
    """One step with solve_ivp (DOP853): heel strike is theta1 + theta2 crossing 0 upwards with a
    hip angle above ``min_hip_angle`` (mid-stance scuffs are ignored)."""

    def strike(t: float, y: np.ndarray) -> float:
        return min(y[0] + y[1], y[0] - y[1] - min_hip_angle)

    def strike_only(t: float, y: np.ndarray) -> float:
        return y[0] + y[1]

    def fall(t: float, y: np.ndarray) -> float:
        return MAX_STANCE_ANGLE - abs(y[0])

    for ev in (strike, strike_only, fall):
        ev.terminal = True  # type: ignore[attr-defined]
    strike.direction = strike_only.direction = 1.0  # type: ignore[attr-defined]
    t0, y0, events = 0.0, np.asarray(x, float), [strike, fall]
    while True:
        sol = solve_ivp(lambda t, y: scipy_rhs(t, y, slope), (t0, t_max), y0, method="DOP853",
                        rtol=rtol, atol=rtol, events=events)
        if sol.status != 1:
            raise GaitError("timeout", f"no heel strike within {t_max} s")
        if sol.t_events[-1].size:
            raise GaitError("fall", f"fall at t = {sol.t_events[-1][0]:.4f} s")
        te, ye = float(sol.t_events[0][0]), sol.y_events[0][0]
        if abs(ye[0] + ye[1]) < 1e-9:
            return Step(ye.copy(), scipy_impact(ye), te)
        # the swing foot is still below the ramp when the hip angle reaches min_hip_angle: go on
        # with the plain theta1 + theta2 event from here
        t0, y0, events = te, ye, [strike_only, fall]


def scipy_fixed_point(gait: str = "stable", slope: float = SLOPE, x0: Sequence[float] | None = None,
                      warmup_steps: int = 40) -> dict[str, Any]:
    """The scipy check's fixed point, period and Floquet multipliers (same recipe as Drake's)."""

    def P(z: np.ndarray) -> np.ndarray:
        return section(scipy_step(from_section(z), slope).x_plus)

    if gait == "stable":
        x = np.asarray(x0, float) if x0 is not None else ours_from_drake(DRAKE_DEMO_STATE, slope)
        for _ in range(warmup_steps):
            x = scipy_step(x, slope).x_plus
        z = section(x)
    elif gait == "unstable":
        z = section(x0 if x0 is not None else UNSTABLE_GUESS)
    else:
        raise ValueError(f"gait must be 'stable' or 'unstable' (got {gait!r})")
    z, residual, J = newton_fixed_point(P, z, tol=1e-13, h=1e-6)
    x_star = from_section(z)
    st = scipy_step(x_star, slope)
    mult = np.linalg.eigvals(J)
    return {"gait": gait, "fixed_point_ours": [float(v) for v in x_star], "period": st.period,
            "pre_impact_ours": [float(v) for v in st.x_minus], "residual": residual,
            "floquet_multipliers": [complex(v) for v in mult], "stable": bool(np.max(np.abs(mult)) < 1.0),
            "step_length": 2.0 * _PAR.l * math.sin(0.5 * (st.x_minus[0] - st.x_minus[1]))}


# --------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------
def _fmt(v: Sequence[float]) -> str:
    return "[" + ", ".join(f"{x: .10f}" for x in v) + "]"


def _fmt_mult(v: Sequence[complex]) -> str:
    return ", ".join(f"{z.real:.6f}{z.imag:+.6f}j" if abs(z.imag) > 1e-12 else f"{z.real:.6f}" for z in v)


def main(argv: Sequence[str] | None = None) -> int:
    """Print both gaits (Drake and scipy), the mapping checks, timings and fixed-point errors."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--accuracy", type=float, default=1e-10, help="reference Drake accuracy")
    ap.add_argument("--n-steps", type=int, default=200, help="steps per timing run")
    ap.add_argument("--no-timing", action="store_true")
    args = ap.parse_args(argv)

    print(f"drake {drake_version()}, slope {SLOPE}, Table I {TABLE_I}")
    refs: dict[str, dict[str, Any]] = {}
    for gait in ("stable", "unstable"):
        t0 = time.perf_counter()
        d = drake_fixed_point(accuracy=args.accuracy, gait=gait)
        td = time.perf_counter() - t0
        s = scipy_fixed_point(gait)
        refs[gait] = d
        diff = np.max(np.abs(np.subtract(d["fixed_point_ours"], s["fixed_point_ours"])))
        print(f"\n== {gait} gait (Drake RK5 accuracy {args.accuracy:g}, {td:.1f} s; scipy DOP853 rtol 1e-12)")
        print(f"  Drake fixed point, ours : {_fmt(d['fixed_point_ours'])}   period {d['period']:.10f} s")
        print(f"  Drake fixed point, Drake: {_fmt(d['fixed_point_drake'])}")
        print(f"  scipy fixed point, ours : {_fmt(s['fixed_point_ours'])}   period {s['period']:.10f} s")
        print(f"  |Drake - scipy|_inf = {diff:.2e}, period diff {abs(d['period'] - s['period']):.2e} s, "
              f"Drake residual {d['residual']:.1e}")
        print(f"  pre-impact (ours, Drake): {_fmt(d['pre_impact_ours'])}")
        print(f"  step length: Drake toe advance {d['step_length']:.10f} m, scipy {s['step_length']:.10f} m")
        print(f"  Floquet multipliers scipy: {_fmt_mult(s['floquet_multipliers'])} -> stable={s['stable']}")
        print(f"  Floquet multipliers Drake: {_fmt_mult(d['floquet_multipliers'])} -> stable={d['stable']}")
        print(f"  mid-stance scuffs ignored per step (Drake): {d['scuffs_ignored_per_step']}")
        for name, x in (("post", d["fixed_point_ours"]), ("pre", d["pre_impact_ours"])):
            c = mapping_checks(x)
            print(f"  mapping checks at {name}-impact: " + ", ".join(f"{k} {v:.1e}" for k, v in c.items()))

    # Forward simulation from Drake's demo state: which gait does Drake walk into?
    w = DrakeWalker(accuracy=args.accuracy)
    x = ours_from_drake(DRAKE_DEMO_STATE)
    for _ in range(60):
        x = w.step(x).x_plus
    for gait, d in refs.items():
        print(f"forward simulation (60 steps from Drake's demo state) -> |x - {gait}| = "
              f"{np.max(np.abs(x - d['fixed_point_ours'])):.1e}")

    if args.no_timing:
        return 0
    x_ref, T = refs["stable"]["fixed_point_ours"], refs["stable"]["period"]
    print(f"\n== Drake Simulator timing, passive stable gait, {args.n_steps} steps, best of 3 "
          "(AdvanceTo alone | per-step loop with the Python monitor)")
    for integ, acc in (("rk5", 1e-8), ("rk3", 1e-8), ("default", 1e-4)):
        sec = drake_step_time(integ, acc, n_steps=args.n_steps, x0=x_ref, period=T)
        sec_m = drake_step_time(integ, acc, n_steps=args.n_steps, x0=x_ref, period=T, monitor=True)
        e = drake_forward_fixed_point(x_ref, accuracy=acc, integrator=integ)
        print(f"  {integ:7s} accuracy {acc:.0e}: {1e3 * sec:6.3f} | {1e3 * sec_m:6.3f} ms/step; fixed point "
              f"error vs reference {e['error']:.1e} (jitter {e['jitter']:.1e}), period error "
              f"{abs(e['period'] - T):.1e} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
