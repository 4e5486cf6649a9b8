"""Real-time factor of the standalone lockstep run with and without recording a bag.

Run: ``python benchmarks/bench_bag.py [--steps 10] [--rounds 3]``. The Fig. 8 preset
(``config/uvpdw.yaml``: UVPDW, R = 0.5, phi = 0.01, 1 kHz control) walks ``--steps`` steps with
``run_lockstep`` (no bag), then into an mcap and an sqlite3 bag (``record_lockstep``, what
``compass-walker simulate --bag`` runs, bag opened and closed included), the three modes
interleaved in ``--rounds`` rounds, measured in one run. Printed per mode: simulated time / wall
time (the real-time factor; median over the rounds) and the wall time relative to no bag.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

from compass_walker.bags import record_lockstep
from compass_walker.components.runner import run_lockstep
from compass_walker.components.simulator import initial_state
from compass_walker.config import WalkerConfig, load_config

PRESET = Path(__file__).resolve().parents[1] / "config" / "uvpdw.yaml"
MODES = ("no bag", "mcap", "sqlite3")


def _run(config: WalkerConfig, mode: str, steps: int, workdir: Path, round_: int) -> tuple[float, float]:
    """(simulated time, wall time) of one run in ``mode``."""
    t0 = time.perf_counter()
    if mode == "no bag":
        metrics, _ = run_lockstep(config, steps)
    else:
        metrics, _ = record_lockstep(workdir / f"{mode}_{round_}", config, steps, storage=mode)
    return metrics[-1].t, time.perf_counter() - t0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    config = load_config(PRESET)
    config = config.with_changes(initial_state=initial_state(config))  # no run pays for the gait search
    walls: dict[str, list[float]] = {mode: [] for mode in MODES}
    simulated = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for round_ in range(args.rounds):
            for mode in MODES:
                simulated, wall = _run(config, mode, args.steps, Path(tmp), round_)
                walls[mode].append(wall)
    print(f"{PRESET.name}, {args.steps} steps = {simulated:.3f} s simulated at 1 kHz control, "
          f"median of {args.rounds} interleaved rounds (Python {sys.version.split()[0]})")
    base = statistics.median(walls["no bag"])
    for mode in MODES:
        wall = statistics.median(walls[mode])
        print(f"  {mode:8s} wall {wall:6.3f} s   real-time factor {simulated / wall:5.2f}   "
              f"wall / no bag {wall / base:4.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
