"""The Coriolis matrix of Sec. 4.1: the paper's entries, C dtheta + g = bias, and the passivity
property that dM/dt - 2C is skew-symmetric (which a sign error in C breaks)."""
from __future__ import annotations

import numpy as np
import pytest

from compass_walker import WalkerParams, make_model


@pytest.mark.parametrize("R", [0.0, 0.3, 0.5, 1.0])
def test_coriolis_matrix(R: float) -> None:
    rng = np.random.default_rng(7)
    model = make_model("semicircular", WalkerParams(R=R))
    p = model.params
    m, mH, a, b, l = p.m, p.mH, p.a, p.b, p.l
    for _ in range(20):
        x = rng.uniform([-0.6, -0.6, -3, -3], [0.6, 0.6, 3, 3])
        t1, t2, d1, d2 = x
        tH = t1 - t2
        paper = np.array([
            [-m * R * (a - R) * d1 * np.sin(t1) - (mH + m) * R * (l - R) * d1 * np.sin(t1),
             m * b * d2 * (R * np.sin(t2) - (l - R) * np.sin(tH))],
            [m * b * (l - R) * d1 * np.sin(tH), 0.0]])
        C = model.coriolis_matrix(x)
        np.testing.assert_allclose(C, paper, rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(C @ x[2:] + model.gravity(x[:2]), model.bias(x), rtol=1e-13, atol=1e-12)
        h = 1e-6  # dM/dt along the motion by central differences
        Mdot = (model.mass_matrix(x[:2] + h * x[2:]) - model.mass_matrix(x[:2] - h * x[2:])) / (2 * h)
        N = Mdot - 2 * C
        np.testing.assert_allclose(N + N.T, 0.0, atol=1e-7 * (1 + np.abs(Mdot).max()))


def test_linearized_coriolis_is_zero() -> None:
    model = make_model("linearized", WalkerParams(R=0.5))
    assert np.all(model.coriolis_matrix(np.array([[0.1, -0.2, 1.0, 2.0]])) == 0.0)
