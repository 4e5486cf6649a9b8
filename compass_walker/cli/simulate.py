"""``compass-walker simulate``: walk N steps and print a per-step table (or write CSV)."""
from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from ..limit_cycle import DEFAULT_GUESSES
from ..simulation import simulate
from . import EXIT_OK
from .common import add_walker_options, walker_config

COLUMNS = ("step", "t_start", "period", "step_length", "com_advance", "speed", "specific_resistance",
           "restored_energy", "heel_strike_loss", "theta1_plus", "dtheta1_plus", "dtheta2_plus")


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("simulate", help="walk N steps and print one line per step")
    add_walker_options(p)
    p.add_argument("--steps", type=int, default=10, help="number of steps (default 10)")
    p.add_argument("--x0", type=float, nargs=4, metavar=("TH1", "TH2", "DTH1", "DTH2"),
                   help=f"post-impact initial state (default: config initial_state, else {DEFAULT_GUESSES[0]})")
    p.add_argument("--control-period", type=float, help="sample the law with a zero-order hold (s)")
    p.add_argument("--csv", type=Path, help="also write the table to this CSV file")
    p.set_defaults(run=run)


def _rows(result) -> list[tuple]:
    return [(s.index, s.t_start, s.period, s.step_length, s.com_advance, s.speed, s.specific_resistance,
             s.restored_energy, s.heel_strike_loss, s.x_plus[0], s.x_plus[2], s.x_plus[3]) for s in result.steps]


def run(args: argparse.Namespace) -> int:
    cfg = walker_config(args)
    model, law = cfg.build()
    x0 = args.x0 or list(cfg.initial_state) or DEFAULT_GUESSES[0]
    result = simulate(model, law, x0, args.steps, control_period=args.control_period, record=False)
    rows = _rows(result)
    print(f"# {model.name} / {cfg.law}  phi={cfg.phi:g} mu={cfg.mu:g} slope={cfg.slope:g} R={cfg.R:g}  "
          f"x0={list(x0)}")
    print(" ".join(f"{c:>12s}" if i else f"{c:>4s}" for i, c in enumerate(COLUMNS)))
    for r in rows:
        print(f"{r[0]:4d} " + " ".join(f"{v:12.6f}" for v in r[1:]))
    if args.csv:
        with open(args.csv, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(COLUMNS)
            w.writerows(rows)
    if result.failure is not None:
        print(f"# the walker failed: {result.failure}", file=sys.stderr)
        print(f"# failure: {result.failure.kind.value} at t={result.failure.time:.6f} s step "
              f"{result.failure.step_index}")
    return EXIT_OK
