"""Simulator component: the hybrid model advanced one control period at a time under a held torque."""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from ..config import WalkerConfig
from ..limit_cycle import DEFAULT_GUESSES, NoGaitFound, find_limit_cycle
from ..simulation import HybridStepper
from .joint_states import JOINT_NAMES, joint_state
from .messages import Command, GaitFailureEvent, HeelStrike, JointStates, WalkerState


@dataclass
class TickResult:
    """What one control period produced: the new state, impacts on the way, a failure if any."""

    state: WalkerState
    heel_strikes: list[HeelStrike] = field(default_factory=list)
    failure: GaitFailureEvent | None = None


def initial_state(config: WalkerConfig) -> tuple[float, float, float, float]:
    """The config's initial_state, else its limit cycle's fixed point, else the default guess."""
    if config.initial_state:
        return tuple(float(v) for v in config.initial_state)  # type: ignore[return-value]
    model, law = config.build()
    try:
        return tuple(float(v) for v in find_limit_cycle(model, law).fixed_point)  # type: ignore[return-value]
    except NoGaitFound:
        return DEFAULT_GUESSES[0]


def validate_command(u: Sequence[float]) -> tuple[float, float]:
    """A torque command must be two finite numbers [ankle, hip]; raises ValueError otherwise."""
    try:
        values = [float(v) for v in u]
    except (TypeError, ValueError) as exc:
        raise ValueError(f"command must be 2 numbers [ankle u1, hip u2] (got {u!r})") from exc
    if len(values) != 2:
        raise ValueError(f"command must have 2 elements [ankle u1, hip u2] (got {len(values)})")
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"command torques must be finite (got {values})")
    return values[0], values[1]


class SimulatorCore:
    """Integrates the configured model over ticks of ``control_period`` with zero-order-hold torques."""

    def __init__(self, config: WalkerConfig, x0: Sequence[float] | None = None) -> None:
        self.config = config
        self.model, _ = config.build()
        self.dt = config.control_period
        self.reset(x0)

    def reset(self, x0: Sequence[float] | None = None) -> WalkerState:
        """Start over at t = 0 from ``x0`` (default: :func:`initial_state`)."""
        self.tick_index = 0
        self.held: tuple[float, float] = (0.0, 0.0)
        self.stepper = HybridStepper(self.model, x0 if x0 is not None else initial_state(self.config))
        return self.state()

    @property
    def t(self) -> float:
        return self.tick_index * self.dt

    @property
    def failed(self) -> bool:
        return self.stepper.failure is not None

    def state(self) -> WalkerState:
        """The current state as a message (world frame)."""
        st = self.stepper
        X, Z, vX, vZ, _ = self.model.point(st.x)
        return WalkerState(self.t, st.step_index, st.stance_leg, st.x, (st.x_origin + X, Z), (vX, vZ),
                           st.contact_x(), st.energy())

    def joint_states(self) -> JointStates:
        """The physical joints now, with the torques held over the last period."""
        st = self.stepper
        pos, vel, eff = joint_state(st.x, st.stance_leg, self.held)
        return JointStates(self.t, JOINT_NAMES, tuple(pos), tuple(vel), tuple(eff))

    def tick(self, command: Command) -> TickResult:
        """Advance one control period holding ``command.u``; the command must be for the current tick."""
        u = validate_command(command.u)
        if not math.isclose(command.t, self.t, abs_tol=1e-9):
            raise ValueError(f"command stamped t = {command.t:.6f} s is not for the current tick t = {self.t:.6f} s")
        if self.failed:
            return TickResult(self.state(), failure=GaitFailureEvent.from_failure(self.stepper.failure))
        st = self.stepper
        self.held = u
        strikes = []
        for rec in st.advance((self.tick_index + 1) * self.dt, u):
            contact = rec.contact_x + rec.step_length  # the new stance contact point
            strikes.append(HeelStrike(rec.t_start + rec.period, rec.index, rec.stance_leg, 1 - rec.stance_leg,
                                      rec.x_minus, rec.x_plus, contact, rec.heel_strike_loss))
        self.tick_index += 1
        failure = GaitFailureEvent.from_failure(st.failure) if st.failure is not None else None
        return TickResult(self.state(), strikes, failure)
