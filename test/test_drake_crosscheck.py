"""Cross-check of our passive point-feet limit cycles against Drake's ``CompassGait``.

Drake is optional: skipped unless ``pydrake`` imports (``pip install drake``, see docs/drake.md);
with COMPASS_REQUIRE_DRAKE=1 (as tools/run_tests.sh sets it) a missing Drake fails.
Drake's reference is computed once per module (RK5, accuracy 1e-10, Newton on Drake's Poincare
map; about 0.5 s) by benchmarks/drake_compass.py and mapped to our convention
(theta = Drake angle - slope).
"""
from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from compass_walker import WalkerParams, find_limit_cycle, make_controller, make_model

if os.environ.get("COMPASS_REQUIRE_DRAKE") == "1":
    import pydrake  # noqa: F401  - CI installs drake: a missing one is a failure, not a skip
else:
    pytest.importorskip("pydrake")

SLOPE = 0.0525
TOL = 1e-6
DRAKE_ACCURACY = 1e-10


def _load_drake_compass() -> ModuleType:
    path = Path(__file__).resolve().parents[1] / "benchmarks" / "drake_compass.py"
    spec = importlib.util.spec_from_file_location("drake_compass", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses resolve their module through sys.modules
    spec.loader.exec_module(module)
    return module


dc = _load_drake_compass()


@pytest.fixture(scope="module")
def drake_ref() -> dict[str, dict[str, Any]]:
    """Drake's two passive gaits on the slope (our convention)."""
    return {gait: dc.drake_fixed_point(slope=SLOPE, accuracy=DRAKE_ACCURACY, gait=gait)
            for gait in ("stable", "unstable")}


@pytest.fixture(scope="module")
def model() -> Any:
    return make_model("flat", WalkerParams(R=0.0), slope=SLOPE)


def _compare(lc: Any, ref: dict[str, Any]) -> None:
    fp = np.asarray(lc.fixed_point, dtype=float)
    ref_fp = np.asarray(ref["fixed_point_ours"])
    assert fp.shape == (4,)
    err = np.max(np.abs(fp - ref_fp))
    assert err < TOL, f"fixed point {fp} vs Drake {ref_fp}: |diff| = {err:.2e}"
    assert abs(lc.period - ref["period"]) < TOL, f"period {lc.period} vs Drake {ref['period']}"


def test_stable_gait_matches_drake(model: Any, drake_ref: dict[str, dict[str, Any]]) -> None:
    """Default search (forward settling + Newton) finds Drake's stable long-period gait."""
    ref = drake_ref["stable"]
    assert ref["stable"] and ref["residual"] < 1e-9
    lc = find_limit_cycle(model, make_controller("passive"))
    assert lc.stable
    _compare(lc, ref)
    assert np.allclose(np.sort(np.abs(lc.floquet_multipliers)), np.sort(np.abs(ref["floquet_multipliers"])),
                       atol=1e-4)


def test_unstable_gait_matches_drake(model: Any, drake_ref: dict[str, dict[str, Any]]) -> None:
    """Newton from the same rough guess as Drake's finds the unstable short-period gait."""
    ref = drake_ref["unstable"]
    assert not ref["stable"] and ref["residual"] < 1e-9
    lc = find_limit_cycle(model, make_controller("passive"), x0=dc.UNSTABLE_GUESS, settle_steps=0)
    assert not lc.stable
    _compare(lc, ref)
    assert ref["period"] < drake_ref["stable"]["period"]
    assert np.allclose(np.sort(np.abs(lc.floquet_multipliers)), np.sort(np.abs(ref["floquet_multipliers"])),
                       atol=1e-4)


@pytest.mark.parametrize("gait", ["stable", "unstable"])
def test_mapping_against_scipy_and_physics(gait: str, drake_ref: dict[str, dict[str, Any]]) -> None:
    """The convention mapping: Drake agrees with an independent scipy compass gait to ~1e-10, and
    energy, hip position and heel-strike geometry computed in our convention match Drake's."""
    ref = drake_ref[gait]
    sp = dc.scipy_fixed_point(gait, SLOPE)
    assert np.max(np.abs(np.subtract(ref["fixed_point_ours"], sp["fixed_point_ours"]))) < 1e-8
    assert abs(ref["period"] - sp["period"]) < 1e-8
    pre = np.asarray(ref["pre_impact_ours"])
    assert abs(pre[0] + pre[1]) < 1e-9  # heel strike: theta1 + theta2 = 0 on the slope
    assert abs(ref["step_length"] - 2.0 * np.sin(pre[0])) < 1e-9  # Drake's toe advance = 2 l sin(theta1)
    assert np.allclose(ref["fixed_point_drake"], np.add(ref["fixed_point_ours"], [SLOPE, SLOPE, 0.0, 0.0]))
    for x in (ref["fixed_point_ours"], pre):
        checks = dc.mapping_checks(x, SLOPE)
        assert max(v for k, v in checks.items() if k != "swing_foot_height") < 1e-12, checks
        assert abs(checks["swing_foot_height"]) < 1e-9
