"""One run's configuration, read from the ROS-style params YAML under config/ (``/**: ros__parameters``).

The same file drives the three ROS nodes and the standalone runner, so they build the same
model, law and initial state.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from .controllers import LAW_NAMES, Controller, make_controller
from .models import MODEL_NAMES, CompassModel, make_model
from .params import WalkerParams


@dataclass(frozen=True)
class WalkerConfig:
    """Model, law, physical parameters and loop settings of a run (units SI)."""

    model: str = "semicircular"
    law: str = "uvpdw"
    mH: float = 10.0
    m: float = 5.0
    a: float = 0.5
    b: float = 0.5
    R: float = 0.5
    g: float = 9.81
    slope: float = 0.0
    phi: float = 0.01
    mu: float = 8.0
    control_period: float = 0.001
    lockstep: bool = True
    real_time_factor: float = 0.0
    steps: int = 0
    max_ankle_torque: float = 0.0
    max_hip_torque: float = 0.0
    initial_state: tuple[float, ...] = field(default=())  # post-impact state; () = the limit cycle's

    def __post_init__(self) -> None:
        if self.model.replace("_", "-") not in MODEL_NAMES:
            raise ValueError(f"model must be one of {', '.join(MODEL_NAMES)} (got {self.model!r})")
        if self.law not in LAW_NAMES:
            raise ValueError(f"law must be one of {', '.join(LAW_NAMES)} (got {self.law!r})")
        if not (isinstance(self.control_period, (int, float)) and 1e-5 <= self.control_period <= 0.1):
            raise ValueError(f"control_period must be in [1e-5, 0.1] s (got {self.control_period!r})")
        if not (isinstance(self.real_time_factor, (int, float)) and 0.0 <= self.real_time_factor <= 100.0):
            raise ValueError(f"real_time_factor must be in [0, 100], 0 = as fast as possible "
                             f"(got {self.real_time_factor!r})")
        if isinstance(self.steps, bool) or not isinstance(self.steps, int) or self.steps < 0:
            raise ValueError(f"steps must be an integer >= 0, 0 = unlimited (got {self.steps!r})")
        if self.initial_state and (len(self.initial_state) != 4
                                   or not all(math.isfinite(float(v)) for v in self.initial_state)):
            raise ValueError(f"initial_state must be empty or 4 finite numbers (got {self.initial_state!r})")
        self.build()  # validates the physics parameters and the model/law pairing

    @property
    def params(self) -> WalkerParams:
        return WalkerParams(self.mH, self.m, self.a, self.b, self.R, self.g)

    def build(self) -> tuple[CompassModel, Controller]:
        """The model and the law this configuration describes."""
        model = make_model(self.model, self.params, self.slope)
        law = make_controller(self.law, model, phi=self.phi, mu=self.mu,
                              max_ankle=self.max_ankle_torque, max_hip=self.max_hip_torque)
        return model, law

    def with_changes(self, **changes: Any) -> WalkerConfig:
        """A validated copy with some fields changed."""
        return replace(self, **changes)

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["initial_state"] = list(self.initial_state)
        return d


FIELD_NAMES = tuple(f.name for f in fields(WalkerConfig))


def _coerce(name: str, value: Any) -> Any:
    default = WalkerConfig.__dataclass_fields__[name].default
    if name == "initial_state":
        return tuple(float(v) for v in (value or ()))
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"{name} must be true or false (got {value!r})")
        return value
    if isinstance(default, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{name} must be an integer (got {value!r})")
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{name} must be a number (got {value!r})")
        return float(value)
    return str(value)


def parameters_from_yaml(path: Path) -> dict[str, Any]:
    """The ``ros__parameters`` of a params file: the ``/**`` section merged with every node's."""
    import yaml

    try:
        doc = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise ValueError(f"config file {path}: {exc.strerror}") from exc
    except yaml.YAMLError as exc:
        raise ValueError(f"config file {path} is not valid YAML: {exc}") from exc
    if not isinstance(doc, dict):
        raise ValueError(f"config file {path} must map node names to 'ros__parameters'")
    merged: dict[str, Any] = {}
    for section in sorted(doc, key=lambda k: k != "/**"):
        body = doc[section]
        if isinstance(body, dict) and isinstance(body.get("ros__parameters"), dict):
            merged.update(body["ros__parameters"])
    if not merged:
        raise ValueError(f"config file {path} has no 'ros__parameters' section")
    return merged


def config_from_mapping(values: Mapping[str, Any], base: WalkerConfig | None = None) -> WalkerConfig:
    """A config from parameter values; unknown names are ignored (other nodes' parameters)."""
    known = {k: _coerce(k, v) for k, v in values.items() if k in FIELD_NAMES}
    return replace(base or WalkerConfig(), **known)


def load_config(path: Path | None = None, overrides: Mapping[str, Any] | None = None) -> WalkerConfig:
    """Read ``path`` (or the defaults: Fig. 8 UVPDW) and apply ``overrides``."""
    values: dict[str, Any] = parameters_from_yaml(path) if path is not None else {}
    values.update(overrides or {})
    return config_from_mapping(values)
