"""``compass-walker`` command line: one module per subcommand, each with ``add_parser`` and ``run``.

Exit codes (a contract): 0 success, 2 bad input (message names the parameter), 3 no gait found.
"""
from __future__ import annotations

import argparse
import importlib
import sys

SUBCOMMANDS = ("limit_cycle", "simulate", "sweep", "figures", "analyze")
EXIT_OK, EXIT_BAD_INPUT, EXIT_NO_GAIT = 0, 2, 3


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="compass-walker", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f"{__name__}.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{name}":
                raise
            continue  # subcommand not installed in this build
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args))
    except ValueError as exc:  # validated bad input from the library
        print(f"compass-walker: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT

