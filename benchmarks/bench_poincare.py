"""Speed of one Poincare-map evaluation and of a limit-cycle search, ours next to Drake's.

Run: ``python benchmarks/bench_poincare.py`` (Drake rows appear when ``pydrake`` imports).
Both sides walk the same passive point-foot gait (Table I, slope 0.0525), measured in one run
on this machine, so the printed ratios are what to compare.
"""
from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

import compass_walker as cw
from compass_walker.limit_cycle import PoincareMap, _to_section

SLOPE = 0.0525


def _best_of(fn, repeat: int, number: int) -> float:
    """Median over ``repeat`` rounds of the mean time of ``number`` calls (s)."""
    rounds = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        rounds.append((time.perf_counter() - t0) / number)
    return statistics.median(rounds)


def ours() -> dict:
    model = cw.make_model("flat", cw.WalkerParams(), slope=SLOPE)
    law = cw.make_controller("passive")
    tol = cw.Tolerances()  # the library default
    ref = cw.find_limit_cycle(model, law, tolerances=cw.Tolerances(rtol=1e-13, atol=1e-15))
    P = PoincareMap(model, law, tol)
    z = _to_section(ref.fixed_point)
    t_map = _best_of(lambda: P(z), repeat=7, number=50)
    t_lc = _best_of(lambda: cw.find_limit_cycle(model, law, tolerances=tol), repeat=7, number=3)
    lc = cw.find_limit_cycle(model, law, tolerances=tol)
    ctr = cw.make_model("flat")  # CTR mu = 2.5: the hip power changes sign within the step
    ctr_law = cw.make_controller("ctr", ctr, phi=0.02, mu=2.5)
    P_ctr = PoincareMap(ctr, ctr_law, tol)
    x_ctr = cw.find_limit_cycle(ctr, ctr_law).fixed_point
    t_sr = _best_of(lambda: P_ctr.step(x_ctr, quadrature=True), repeat=7, number=20)
    t_ctr = _best_of(lambda: P_ctr.step(x_ctr, quadrature=False), repeat=7, number=20)
    return {"map": t_map, "search": t_lc, "error": float(np.max(np.abs(lc.fixed_point - ref.fixed_point))),
            "period": lc.period, "sr": t_sr, "ctr": t_ctr}


def main() -> int:
    print(f"compass_walker {cw.__version__}, numpy {np.__version__}, Python {sys.version.split()[0]}")
    row = ours()
    print(f"ours  DOP853 rtol {cw.Tolerances().rtol:g}: {row['map'] * 1e3:7.3f} ms per step (Poincare map), "
          f"limit-cycle search {row['search'] * 1e3:6.1f} ms, fixed-point error {row['error']:.1e}")
    print(f"ours  CTR mu 2.5 step: {row['ctr'] * 1e3:7.3f} ms without, {row['sr'] * 1e3:7.3f} ms with the actuator "
          f"works (SR, power zeros located): ratio {row['sr'] / row['ctr']:.2f}")
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    try:
        import drake_compass
    except ImportError as exc:
        print(f"Drake rows skipped: {exc}")
        return 0
    for integrator, accuracy in (("rk5", 1e-8), ("rk3", 1e-8), ("rk3", 1e-4)):
        t = drake_compass.drake_step_time(integrator, accuracy)
        print(f"Drake {integrator.upper()} accuracy {accuracy:g}: {t * 1e3:7.3f} ms per step; "
              f"ours/Drake = {row['map'] / t:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
