"""Analyzer component: per-step gait metrics recomputed from the raw state, torque and heel-strike
streams (Eqs. 28-31, 39), tolerant of messages arriving out of order across topics."""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from itertools import pairwise

from ..config import WalkerConfig
from ..virtual_gravity import virtual_gravity_sample
from .messages import AppliedTorque, Command, GaitMetrics, HeelStrike, VirtualGravity, WalkerState

Output = GaitMetrics | VirtualGravity
TORQUE_SOURCES = ("applied", "command")


@dataclass
class _StepStart:
    index: int
    t: float
    x: tuple[float, float, float, float]
    com_x: float
    contact_x: float


class AnalyzerCore:
    """Streams in (any order within a few ticks), virtual gravity and per-step metrics out.

    A virtual-gravity sample (Eqs. 5-7, 19-24) is emitted for each stamp once both its state and
    the law's command for it (``on_command``) are in.

    Actuator work over a step is the trapezoid rule on |power| at the sample instants, each
    control period using its held torque (and the pre/post-impact states at the impact instant),
    so the specific resistance carries an O(dt^2) sampling error per period; period, step length,
    CoM advance, restored energy and heel-strike loss come exactly from the impact events.
    The held torques are, with ``torque_source="applied"``, the simulator's ``AppliedTorque`` of
    each tick (what was integrated, in any mode; a step closes once every one of its ticks has
    it), or with ``"command"`` the commands, each held until the next (exact in lockstep; for
    records without applied torques; a step closes once the command of its last tick is in, or
    ten ticks after its impact without it).
    """

    def __init__(self, config: WalkerConfig, torque_source: str = "applied") -> None:
        if torque_source not in TORQUE_SOURCES:
            raise ValueError(f"torque_source must be one of {', '.join(TORQUE_SOURCES)} (got {torque_source!r})")
        self.config = config
        self.torque_source = torque_source
        self.model, _ = config.build()
        self._state_t: list[float] = []
        self._states: dict[float, WalkerState] = {}
        self._law: dict[float, tuple[float, float]] = {}   # the law's command per state: virtual gravity
        self._cmd_t: list[float] = []                      # the held torques: work
        self._cmds: dict[float, tuple[float, float]] = {}
        self._strikes: dict[int, HeelStrike] = {}
        self._start: _StepStart | None = None
        self.metrics: list[GaitMetrics] = []

    # ---- input ---------------------------------------------------------------------------------
    def on_state(self, s: WalkerState) -> list[Output]:
        new = s.t not in self._states
        if new:
            bisect.insort(self._state_t, s.t)
        self._states[s.t] = s
        if self._start is None:
            self._start = _StepStart(s.step_index, s.t, s.state, s.com[0], s.contact_x)
        out: list[Output] = []
        if new and s.t in self._law:
            out.append(VirtualGravity(s.t, virtual_gravity_sample(self.model, s.state, self._law[s.t])))
        return out + self._finalize()

    def on_command(self, c: Command) -> list[Output]:
        """The law's torques for the state stamped ``c.t``."""
        u = (float(c.u[0]), float(c.u[1]))
        new = c.t not in self._law
        self._law[c.t] = u
        out: list[Output] = []
        if new and c.t in self._states:
            out.append(VirtualGravity(c.t, virtual_gravity_sample(self.model, self._states[c.t].state, u)))
        if self.torque_source == "command":
            self._hold(c.t, u)
        return out + self._finalize()

    def on_applied(self, a: AppliedTorque) -> list[GaitMetrics]:
        """The torques the simulator held over the tick starting at ``a.t``."""
        if self.torque_source != "applied":
            return []
        self._hold(a.t, (float(a.u[0]), float(a.u[1])))
        return self._finalize()

    def _hold(self, t: float, u: tuple[float, float]) -> None:
        if t not in self._cmds:
            bisect.insort(self._cmd_t, t)
        self._cmds[t] = u

    def on_heel_strike(self, h: HeelStrike) -> list[GaitMetrics]:
        self._strikes[h.step_index] = h
        return self._finalize()

    # ---- metrics -------------------------------------------------------------------------------
    def _held(self, t: float) -> tuple[float, float] | None:
        """The torque held at time t: the command with the largest stamp <= t."""
        i = bisect.bisect_right(self._cmd_t, t + 1e-12)
        return self._cmds[self._cmd_t[i - 1]] if i else None

    def _powers(self, x: tuple, u: tuple[float, float]) -> tuple[float, float]:
        return abs(x[2] * u[0]), abs((x[2] - x[3]) * u[1])

    def missing_torques(self) -> tuple[int, list[float]] | None:
        """(step, tick stamps without applied torque) of a step whose impact and following state are
        in but which waits for applied torques; None if no step waits for them."""
        st = self._start
        h = self._strikes.get(st.index) if st is not None else None
        if h is None or self.torque_source != "applied" or not self._state_t \
                or self._state_t[-1] < h.t - 1e-12:
            return None
        i = bisect.bisect_left(self._state_t, h.t - 1e-12)
        lo = max(bisect.bisect_right(self._state_t, st.t + 1e-12) - 1, 0)  # type: ignore[union-attr]
        missing = [t for t in self._state_t[lo:i] if t not in self._cmds]
        return (st.index, missing) if missing else None  # type: ignore[union-attr]

    def _ready(self, h: HeelStrike) -> bool:
        """All samples of the step are in: a state at or after the impact, and the held torques
        (applied: of every tick of the step; command: of the tick containing the impact)."""
        if not self._state_t or self._state_t[-1] < h.t - 1e-12:
            return False
        i = bisect.bisect_left(self._state_t, h.t - 1e-12)
        if self.torque_source == "applied":
            return self.missing_torques() is None
        last_before = self._state_t[i - 1] if i else self._start.t  # type: ignore[union-attr]
        return last_before in self._cmds or self._state_t[-1] > h.t + 10 * self.config.control_period

    def _finalize(self) -> list[GaitMetrics]:
        out = []
        while self._start is not None and self._start.index in self._strikes \
                and self._ready(self._strikes[self._start.index]):
            out.append(self._close_step(self._strikes.pop(self._start.index)))
        return out

    def _close_step(self, h: HeelStrike) -> GaitMetrics:
        model, p = self.model, self.model.params
        st = self._start
        assert st is not None
        lo = bisect.bisect_right(self._state_t, st.t + 1e-12)
        hi = bisect.bisect_left(self._state_t, h.t - 1e-12)
        points = [(st.t, st.x)] + [(t, self._states[t].state) for t in self._state_t[lo:hi]] + \
                 [(h.t, h.pre_impact_state)]
        work = [0.0, 0.0]
        for (ta, xa), (tb, xb) in pairwise(points):
            u = self._held(ta)
            if u is None or tb <= ta:
                continue
            pa, pb = self._powers(xa, u), self._powers(xb, u)
            work[0] += 0.5 * (pa[0] + pb[0]) * (tb - ta)
            work[1] += 0.5 * (pa[1] + pb[1]) * (tb - ta)
        origin = h.contact_x - float(model.contact_x(h.post_impact_state[:2]))
        com_x = origin + model.point(h.post_impact_state).X
        dX = com_x - st.com_x
        period = h.t - st.t
        real = sum(w for w, is_real in zip(work, model.real_actuators) if is_real)
        restored = model.point(h.pre_impact_state).E - model.point(st.x).E
        m = GaitMetrics(t=h.t, step_index=h.step_index, period=period,
                        step_length=h.contact_x - st.contact_x,
                        com_advance=dX, speed=dX / period if period > 0 else math.nan,
                        specific_resistance=real / (p.M * p.g * dX) if dX > 0 else math.inf,
                        restored_energy=restored, heel_strike_loss=h.energy_lost)
        # drop consumed samples, keep the tick containing the impact for the next step's first period
        keep_from = self._state_t[hi - 1] if hi else st.t
        for t in [t for t in self._state_t if t < keep_from]:
            del self._states[t]
        self._state_t = [t for t in self._state_t if t >= keep_from]
        cmd_keep = [t for t in self._cmd_t if t >= keep_from]
        self._cmds = {t: self._cmds[t] for t in cmd_keep}
        self._cmd_t = cmd_keep
        self._law = {t: u for t, u in self._law.items() if t >= keep_from}
        self._start = _StepStart(h.step_index + 1, h.t, h.post_impact_state, com_x, h.contact_x)
        self.metrics.append(m)
        return m
