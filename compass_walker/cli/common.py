"""Options shared by the subcommands: model, law and physical parameters, and a YAML config."""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from ..config import WalkerConfig, load_config


def add_walker_options(p: argparse.ArgumentParser) -> None:
    """--model/--control/--phi/--mu/--slope and the Table I parameters (defaults from --config or Table I)."""
    p.add_argument("--config", type=Path, help="ROS-style params YAML (config/*.yaml); options below override it")
    p.add_argument("--model", choices=("flat", "semicircular", "virtual-flat", "linearized"))
    p.add_argument("--control", choices=("passive", "vpdw", "ctr", "uvpdw"), help="control law")
    p.add_argument("--phi", type=float, help="virtual slope angle (rad)")
    p.add_argument("--mu", type=float, help="CTR torque ratio u1/u2")
    p.add_argument("--slope", type=float, help="real ground slope (rad), > 0 descends forward")
    for name, unit in (("mH", "KG"), ("m", "KG"), ("a", "M"), ("b", "M"), ("R", "M"), ("g", "MS2")):
        p.add_argument(f"--{name}", type=float, metavar=unit)


def walker_config(args: argparse.Namespace) -> WalkerConfig:
    """The config file (if any) with the command-line options applied; validated."""
    overrides: dict[str, Any] = {}
    for key in ("model", "phi", "mu", "slope", "mH", "m", "a", "b", "R", "g"):
        value = getattr(args, key, None)
        if value is not None:
            overrides[key] = value
    if getattr(args, "control", None) is not None:
        overrides["law"] = args.control
    if overrides.get("model") == "flat" and "R" not in overrides and args.config is None:
        overrides["R"] = 0.0  # flat feet have no radius; the default config is Fig. 8's R = 0.5
    return load_config(args.config, overrides)


def dump_json(obj: Any) -> str:
    """JSON with non-finite floats written as null (strict JSON)."""
    def clean(v: Any) -> Any:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v
    return json.dumps(clean(obj))
