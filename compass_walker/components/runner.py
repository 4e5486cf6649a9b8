"""Standalone lockstep run: the simulator, controller and analyzer components wired in one loop,
exactly as the ROS nodes wire them over topics (same ticks, same held torques)."""
from __future__ import annotations

from collections.abc import Callable, Sequence

from ..config import WalkerConfig
from .analyzer import AnalyzerCore
from .controller import ControllerCore
from .messages import (
    AppliedTorque,
    Command,
    GaitFailureEvent,
    GaitMetrics,
    HeelStrike,
    JointStates,
    VirtualGravity,
    WalkerState,
)
from .simulator import SimulatorCore

Message = (WalkerState | JointStates | Command | AppliedTorque | HeelStrike | GaitMetrics | GaitFailureEvent
           | VirtualGravity)
Sink = Callable[[Message], None]


def run_lockstep(config: WalkerConfig, steps: int, sink: Sink | None = None,
                 x0: Sequence[float] | None = None) -> tuple[list[GaitMetrics], GaitFailureEvent | None]:
    """Walk ``steps`` heel strikes; every message the ROS suite would publish goes to ``sink``.

    Returns the analyzer's per-step metrics and the failure, if the walker fell.
    """
    if not isinstance(steps, int) or steps < 1:
        raise ValueError(f"steps must be an integer >= 1 (got {steps!r})")
    sim, ctl, ana = SimulatorCore(config, x0), ControllerCore(config), AnalyzerCore(config)
    emit = sink or (lambda msg: None)
    state = sim.state()
    metrics: list[GaitMetrics] = []
    failure = None
    while len(metrics) < steps:
        emit(state)
        emit(sim.joint_states())
        metrics += _emit_all(emit, ana.on_state(state))
        result = ctl.command(state)
        emit(result.command)
        metrics += _emit_all(emit, ana.on_command(result.command))
        if result.failure is not None:
            failure = result.failure
            emit(failure)
            break
        tick = sim.tick(result.command)
        if tick.applied is not None:
            emit(tick.applied)
            metrics += _emit_all(emit, ana.on_applied(tick.applied))
        for h in tick.heel_strikes:
            emit(h)
            metrics += _emit_all(emit, ana.on_heel_strike(h))
        state = tick.state
        if tick.failure is not None:
            failure = tick.failure
            emit(state)
            emit(sim.joint_states())
            emit(failure)
            break
    if failure is None:  # the state after the last impact completes the last step's samples
        emit(state)
        emit(sim.joint_states())
        metrics += _emit_all(emit, ana.on_state(state))
    return metrics, failure


def _emit_all(emit: Sink, items: list) -> list[GaitMetrics]:
    """Send the analyzer's outputs on; return its gait metrics."""
    for item in items:
        emit(item)
    return [m for m in items if isinstance(m, GaitMetrics)]
