"""``compass-walker`` command line: one module per subcommand, each with ``add_parser`` and ``run``.

Exit codes (a contract): 0 success, 2 bad input (message names the parameter), 3 no gait found.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

SUBCOMMANDS = ("limit_cycle", "simulate", "sweep", "figures", "analyze", "urdf", "animate")
EXIT_OK, EXIT_BAD_INPUT, EXIT_NO_GAIT = 0, 2, 3


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="compass-walker", description=(
        "Compass-like biped walkers: limit cycles, simulation, parameter studies, figures, bag analysis."))
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        importlib.import_module(f"{__name__}.{name}").add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except ValueError as exc:  # validated bad input from the library
        print(f"compass-walker: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:  # output piped into e.g. `head`: not an error
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK

