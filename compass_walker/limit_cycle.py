"""Period-1 limit cycles: Poincare map at post-impact, Newton fixed point, Floquet multipliers."""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import schema
from .controllers import Controller
from .gait import GaitFailure, StepRecord
from .models import CompassModel
from .simulation import DEFAULT_TOLERANCES, HybridStepper, Tolerances

DEFAULT_GUESSES = ((-0.25, 0.25, 1.1, 0.4), (-0.2, 0.2, 1.0, 0.0), (-0.3, 0.3, 1.3, 1.0))
"""Post-impact states tried in turn; forward simulation from them reaches the paper's (stable) gaits."""


class NoGaitFound(RuntimeError):
    """No period-1 gait near the initial guess; ``reason`` says why (a fall, no convergence)."""

    def __init__(self, reason: str, failure: GaitFailure | None = None) -> None:
        super().__init__(reason)
        self.reason, self.failure = reason, failure


@dataclass(frozen=True)
class LimitCycle:
    """A period-1 gait: fixed point on the post-impact section, its step and Floquet multipliers."""

    fixed_point: np.ndarray  # post-impact [theta1, theta2, dtheta1, dtheta2]
    step: StepRecord  # the step walked from the fixed point
    floquet_multipliers: np.ndarray  # eigenvalues of the Poincare map's Jacobian (3 on the section)
    residual: float  # |P(x*) - x*| (inf norm)
    iterations: int

    @property
    def stable(self) -> bool:
        return bool(np.max(np.abs(self.floquet_multipliers)) < 1.0)

    @property
    def period(self) -> float:
        return self.step.period

    @property
    def speed(self) -> float:
        return self.step.speed

    @property
    def step_length(self) -> float:
        return self.step.step_length

    @property
    def specific_resistance(self) -> float:
        return self.step.specific_resistance

    @property
    def restored_energy(self) -> float:
        return self.step.restored_energy

    @property
    def heel_strike_loss(self) -> float:
        return self.step.heel_strike_loss

    def descriptors(self) -> dict:
        """The gait descriptors as plain JSON-ready values (CLI contract)."""
        return {"period": self.period, "speed": self.speed, "step_length": self.step_length,
                "specific_resistance": self.specific_resistance, "restored_energy": self.restored_energy,
                "heel_strike_loss": self.heel_strike_loss,
                "floquet_moduli": [float(v) for v in np.abs(self.floquet_multipliers)],
                "stable": self.stable, "post_impact_state": [float(v) for v in self.fixed_point]}


def _to_state(z: Sequence[float]) -> tuple[float, float, float, float]:
    """Section coordinates (theta1, dtheta1, dtheta2) -> post-impact state (theta2 = -theta1)."""
    return (float(z[0]), -float(z[0]), float(z[1]), float(z[2]))


def _to_section(x: Sequence[float]) -> np.ndarray:
    return np.array([x[0], x[2], x[3]], dtype=float)


class PoincareMap:
    """One step of a model under a law, from post-impact to post-impact."""

    def __init__(self, model: CompassModel, controller: Controller, tolerances: Tolerances = DEFAULT_TOLERANCES) -> None:
        self.model, self.law, self.tol = model, controller.bind(model), tolerances

    def step(self, x: Sequence[float], quadrature: bool = True) -> StepRecord | GaitFailure:
        """The step walked from post-impact state ``x``, or the failure that stopped it."""
        st = HybridStepper(self.model, x, tolerances=self.tol, quadrature=quadrature)
        done = st.advance(math.inf, self.law, max_impacts=1)
        return done[0] if done else st.failure  # type: ignore[return-value]

    def __call__(self, z: np.ndarray) -> np.ndarray:
        """The map on section coordinates (theta1, dtheta1, dtheta2); raises NoGaitFound on a fall."""
        out = self.step(_to_state(z), quadrature=False)
        if isinstance(out, GaitFailure):
            raise NoGaitFound(f"the walker fails within the step from {_to_state(z)}: {out}", out)
        return _to_section(out.x_plus)

    def jacobian(self, z: np.ndarray, rel: float = 1e-6, central: bool = True) -> np.ndarray:
        """Finite-difference Jacobian of the map on the section."""
        J = np.empty((3, 3))
        f0 = None if central else self(z)
        for i in range(3):
            dz = np.zeros(3)
            dz[i] = rel * max(1.0, abs(z[i]))
            if central:
                J[:, i] = (self(z + dz) - self(z - dz)) / (2 * dz[i])
            else:
                J[:, i] = (self(z + dz) - f0) / dz[i]
        return J


def _settle(P: PoincareMap, z: np.ndarray, steps: int) -> np.ndarray:
    """Walk up to ``steps`` steps from ``z``, stopping early once the step-to-step change is small."""
    for _ in range(steps):
        z_next = P(z)
        done = np.max(np.abs(z_next - z)) < 1e-4
        z = z_next
        if done:
            break
    return z


def _newton(P: PoincareMap, z: np.ndarray, tol: float, max_iter: int) -> tuple[np.ndarray, float, int]:
    """Quasi-Newton (Broyden-updated finite-difference Jacobian) on F(z) = P(z) - z."""
    J = P.jacobian(z, rel=1e-7, central=False) - np.eye(3)
    F = P(z) - z
    for it in range(1, max_iter + 1):
        res = float(np.max(np.abs(F)))
        if res < tol:
            return z, res, it
        try:
            dz = np.linalg.solve(J, -F)
        except np.linalg.LinAlgError as exc:
            raise NoGaitFound(f"Newton step singular at {_to_state(z)}") from exc
        dz *= min(1.0, 0.1 / max(float(np.max(np.abs(dz))), 1e-300))  # damp big steps
        z = z + dz
        if not np.all(np.isfinite(z)):
            raise NoGaitFound("Newton iteration diverged")
        if abs(z[0]) >= 1.5:
            raise NoGaitFound(f"Newton left the physical range: |theta1+| = {abs(z[0]):.3f} >= 1.5 rad "
                              "(legs nearly horizontal)")
        F_new = P(z) - z
        J += np.outer(F_new - F - J @ dz, dz) / float(dz @ dz)  # Broyden's good update
        F = F_new
        if it % 8 == 0:  # refresh a stale Jacobian
            J = P.jacobian(z, rel=1e-7, central=False) - np.eye(3)
    raise NoGaitFound(f"Newton did not converge in {max_iter} iterations (residual {res:.3g})")


def find_limit_cycle(model: CompassModel, controller: Controller, x0: Sequence[float] | None = None, *,
                     settle_steps: int = 8, tol: float = 1e-11, max_iter: int = 40,
                     tolerances: Tolerances = DEFAULT_TOLERANCES) -> LimitCycle:
    """Fixed point of the Poincare map on the post-impact section (theta2 = -theta1).

    ``x0`` is a post-impact guess (default: DEFAULT_GUESSES in turn). ``settle_steps`` forward steps
    are walked first, which lands near an attracting gait: the stable one of a stable/unstable
    pair. For an unstable gait pass a close ``x0`` with ``settle_steps=0``. Raises NoGaitFound
    with a reason when there is no gait nearby.
    """
    if x0 is not None:
        x0 = schema.require_state("x0", x0)
    settle_steps = schema.require("settle_steps", settle_steps, "integer", 0, 10_000)
    max_iter = schema.require("max_iter", max_iter, "integer", 1, 1_000)
    tol = schema.require("tol", tol, "double", 1e-15, 1e-2)
    P = PoincareMap(model, controller, tolerances)
    errors = []
    for guess in ([x0] if x0 is not None else DEFAULT_GUESSES):
        z = _to_section(guess)
        z[0] = -abs(z[0])
        try:
            z, res, it = _newton(P, _settle(P, z, settle_steps), tol, max_iter)
        except NoGaitFound as exc:
            errors.append(exc)
            continue
        step = P.step(_to_state(z))
        assert isinstance(step, StepRecord)
        mult = np.linalg.eigvals(P.jacobian(z, rel=1e-7, central=False))
        return LimitCycle(np.array(_to_state(z)), step, mult, res, it)
    raise NoGaitFound("; ".join(e.reason for e in errors), errors[0].failure)
