"""Compass-like biped models: dynamics M(theta) ddtheta + C dtheta + g(theta) = S u (Eqs. 1, 25).

Every model shares the state convention of docs/conventions.md and the input ``u = (u1, u2)``
(ankle, hip) with ``S = [[1, 1], [0, -1]]``. The semicircular-feet terms are those of Sec. 4.1;
``R = 0`` gives the point/flat-feet model of Eq. 1. Formulas are written once over sines and
cosines, so they evaluate on floats (the integrator's hot path) and on numpy arrays (analysis).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .params import WalkerParams

MODEL_NAMES = ("flat", "semicircular", "virtual-flat", "linearized")

S = np.array([[1.0, 1.0], [0.0, -1.0]])
"""Input matrix of Eq. 1: generalised force S u for u = (ankle u1, hip u2)."""


@dataclass(frozen=True)
class CompassModel:
    """Base: geometry and dynamics of a compass walker with foot radius ``R_dyn`` in its stance phase.

    ``impact_radius`` is the foot radius of the heel-strike model, ``real_actuators`` flags the
    (ankle, hip) inputs that are real motors (specific resistance counts only those),
    ``free_ankle`` is True where u1 must be zero, ``slope`` the ground inclination (rad, > 0 descends
    in +X).
    """

    params: WalkerParams
    slope: float = 0.0
    name: str = field(default="", init=False)
    R_dyn: float = field(default=0.0, init=False)
    impact_radius: float = field(default=0.0, init=False)
    real_actuators: tuple[bool, bool] = field(default=(True, True), init=False)
    free_ankle: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        if not isinstance(self.slope, (int, float)) or not math.isfinite(self.slope) or abs(self.slope) >= 0.5:
            raise ValueError(f"slope must be a finite angle in (-0.5, 0.5) rad (got {self.slope!r})")
        p = self.params
        object.__setattr__(self, "_K1", p.mH * p.l + p.m * p.a + p.m * p.l)  # mH l + m a + m l
        object.__setattr__(self, "_K2", p.m * p.b)  # m b

    def _finish(self, **kw: Any) -> None:
        """Set the subclass's fixed attributes, then build the dynamics kernel from them."""
        self._set(**kw)
        object.__setattr__(self, "_kernel", self._make_terms())

    def _set(self, **kw: Any) -> None:
        for k, v in kw.items():
            object.__setattr__(self, k, v)

    # ---- kernel shared by the float and the array paths -------------------------------------
    def _make_terms(self):
        """Closure (s1, c1, s2, c2, sH, cH, d1, d2) -> (M11, M12, M22, C11, C12, C21, g1, g2): the terms
        of Sec. 4.1 with R -> R_dyn (C22 = 0), gravity rotated by the slope (g = M g Jg^T [-sin, cos])."""
        p, R = self.params, self.R_dyn
        m, mH, a, l, b = p.m, p.mH, p.a, p.l, p.b
        M = mH + 2.0 * m
        K1, K2 = self._K1, self._K2
        cg, sg = p.g * math.cos(self.slope), p.g * math.sin(self.slope)
        A0 = m * (R * R + (a - R) ** 2) + (mH + m) * (R * R + (l - R) ** 2)
        A1 = 2.0 * R * (m * (a - R) + (mH + m) * (l - R))
        mbR, mbl = m * b * R, m * b * (l - R)
        M22 = m * b * b
        G1, G1c, G1s, G2c, G2s = -(K1 - M * R) * cg, -(K1 - M * R) * sg, -M * R * sg, K2 * cg, K2 * sg

        def terms(s1, c1, s2, c2, sH, cH, d1, d2):
            return (A0 + A1 * c1, -mbR * c2 - mbl * cH, M22,
                    -0.5 * A1 * d1 * s1, (mbR * s2 - mbl * sH) * d2, mbl * d1 * sH,
                    G1 * s1 + G1c * c1 + G1s, G2c * s2 + G2s * c2)
        return terms

    def _terms(self, s1, c1, s2, c2, sH, cH, d1, d2):
        """M11, M12, M22 and the bias h = C dtheta + g (Eqs. 1, 25)."""
        M11, M12, M22, C11, C12, C21, g1, g2 = self._kernel(s1, c1, s2, c2, sH, cH, d1, d2)
        return M11, M12, M22, C11 * d1 + C12 * d2 + g1, C21 * d1 + g2

    # ---- float hot path ----------------------------------------------------------------------
    def accel(self, t1: float, t2: float, d1: float, d2: float, u1: float, u2: float) -> tuple[float, float]:
        """Angular accelerations from Eq. 1/25 with generalised force S u."""
        return self.accel_fn()(t1, t2, d1, d2, u1, u2)

    def accel_fn(self):
        """A fast closure (theta1, theta2, dtheta1, dtheta2, u1, u2) -> (ddtheta1, ddtheta2)."""
        terms, sin, cos = self._kernel, math.sin, math.cos

        def accel(t1, t2, d1, d2, u1, u2):
            s1, c1, s2, c2 = sin(t1), cos(t1), sin(t2), cos(t2)
            M11, M12, M22, C11, C12, C21, g1, g2 = terms(s1, c1, s2, c2, s1 * c2 - c1 * s2, c1 * c2 + s1 * s2, d1, d2)
            r1 = u1 + u2 - C11 * d1 - C12 * d2 - g1
            r2 = -u2 - C21 * d1 - g2
            det = M11 * M22 - M12 * M12
            return (M22 * r1 - M12 * r2) / det, (M11 * r2 - M12 * r1) / det
        return accel

    def jx(self, t1: float, t2: float) -> tuple[float, float]:
        """Row J_X of the CoM Jacobian (Eqs. 4, 38) on floats: dXg = J_X dtheta."""
        jx1, jx2, _, _ = self._jac(0.0, math.cos(t1), 0.0, math.cos(t2))
        return jx1, jx2

    def xg_dot(self, t1: float, t2: float, d1: float, d2: float) -> float:
        """CoM forward velocity used by the VPDW laws (Eq. 38)."""
        j1, j2 = self.jx(t1, t2)
        return j1 * d1 + j2 * d2

    # ---- array API ---------------------------------------------------------------------------
    @staticmethod
    def _trig(q: np.ndarray):
        q = np.asarray(q, dtype=float)
        t1, t2 = q[..., 0], q[..., 1]
        return np.sin(t1), np.cos(t1), np.sin(t2), np.cos(t2), np.sin(t1 - t2), np.cos(t1 - t2)

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Inertia matrix M(theta), shape (..., 2, 2)."""
        s1, c1, s2, c2, sH, cH = self._trig(q)
        M11, M12, M22, _, _ = self._terms(s1, c1, s2, c2, sH, cH, 0.0, 0.0)
        M11, M12, M22 = np.broadcast_arrays(M11, M12, M22)
        return np.stack([np.stack([M11, M12], -1), np.stack([M12, M22], -1)], -2)

    def bias(self, x: np.ndarray) -> np.ndarray:
        """C(theta, dtheta) dtheta + g(theta), shape (..., 2)."""
        x = np.asarray(x, dtype=float)
        s1, c1, s2, c2, sH, cH = self._trig(x[..., :2])
        *_, h1, h2 = self._terms(s1, c1, s2, c2, sH, cH, x[..., 2], x[..., 3])
        return np.stack(np.broadcast_arrays(h1, h2), -1)

    def coriolis_matrix(self, x: np.ndarray) -> np.ndarray:
        """C(theta, dtheta) of Sec. 4.1 ([[C11, C12], [C21, 0]]), shape (..., 2, 2)."""
        x = np.asarray(x, dtype=float)
        s1, c1, s2, c2, sH, cH = self._trig(x[..., :2])
        _, _, _, C11, C12, C21, _, _ = self._kernel(s1, c1, s2, c2, sH, cH, x[..., 2], x[..., 3])
        C11, C12, C21 = np.broadcast_arrays(C11, C12, C21)
        return np.stack([np.stack([C11, C12], -1), np.stack([C21, np.zeros_like(C21)], -1)], -2)

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity vector g(theta) = dP/dtheta, shape (..., 2)."""
        q = np.asarray(q, dtype=float)
        return self.bias(np.concatenate([q, np.zeros_like(q)], -1))

    def _com_xz(self, t1, s1, c1, s2, c2):
        """CoM in the step frame, Eq. 37 (and its Z counterpart), on floats or arrays."""
        p, R = self.params, self.R_dyn
        X = R * (t1 - s1) + (self._K1 * s1 - self._K2 * s2) / p.M
        Z = R + ((self._K1 - p.M * R) * c1 - self._K2 * c2) / p.M
        return X, Z

    def _jac(self, s1, c1, s2, c2):
        """Entries (J_X1, J_X2, J_Z1, J_Z2) of the CoM Jacobian, Eqs. 4 and 38."""
        p, R = self.params, self.R_dyn
        return (R * (1.0 - c1) + self._K1 * c1 / p.M, -self._K2 * c2 / p.M,
                -(self._K1 - p.M * R) * s1 / p.M, self._K2 * s2 / p.M)

    def com(self, q: np.ndarray) -> np.ndarray:
        """CoM [Xg, Zg] in the step frame (contact at X = R theta1), Eq. 37; shape (..., 2)."""
        s1, c1, s2, c2, _, _ = self._trig(q)
        return np.stack(np.broadcast_arrays(*self._com_xz(np.asarray(q, dtype=float)[..., 0], s1, c1, s2, c2)), -1)

    def com_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Jg(theta) with d rg = Jg dtheta (Eqs. 4, 38), shape (..., 2, 2)."""
        s1, c1, s2, c2, _, _ = self._trig(q)
        jx1, jx2, jz1, jz2 = np.broadcast_arrays(*self._jac(s1, c1, s2, c2))
        return np.stack([np.stack([jx1, jx2], -1), np.stack([jz1, jz2], -1)], -2)

    def point(self, x: Sequence[float]) -> tuple[float, float, float, float, float]:
        """(Xg, Zg, dXg, dZg, E) of one state on floats, step frame (the simulator's per-tick path)."""
        t1, t2, d1, d2 = (float(v) for v in x[:4])
        s1, c1, s2, c2 = math.sin(t1), math.cos(t1), math.sin(t2), math.cos(t2)
        X, Z = self._com_xz(t1, s1, c1, s2, c2)
        jx1, jx2, jz1, jz2 = self._jac(s1, c1, s2, c2)
        return X, Z, jx1 * d1 + jx2 * d2, jz1 * d1 + jz2 * d2, self._energy_f(t1, t2, d1, d2, X, Z)

    def _energy_f(self, t1: float, t2: float, d1: float, d2: float, X: float, Z: float) -> float:
        M11, M12, M22, *_ = self._kernel(math.sin(t1), math.cos(t1), math.sin(t2), math.cos(t2),
                                         math.sin(t1 - t2), math.cos(t1 - t2), 0.0, 0.0)
        p = self.params
        kin = 0.5 * (M11 * d1 * d1 + 2.0 * M12 * d1 * d2 + M22 * d2 * d2)
        return kin + p.M * p.g * (Z * math.cos(self.slope) - X * math.sin(self.slope))

    def com_velocity(self, x: np.ndarray) -> np.ndarray:
        """CoM velocity [dXg, dZg], shape (..., 2)."""
        x = np.asarray(x, dtype=float)
        return np.einsum("...ij,...j->...i", self.com_jacobian(x[..., :2]), x[..., 2:4])

    def contact_x(self, q: np.ndarray) -> np.ndarray:
        """X of the stance contact point in the step frame (R theta1, Sec. 4.3)."""
        return self.R_dyn * np.asarray(q, dtype=float)[..., 0]

    def hip_height(self, t1: float) -> float:
        """Height of the hip above the ground."""
        return self.R_dyn + (self.params.l - self.R_dyn) * math.cos(t1)

    def contact_jump(self, t1: float, t2: float) -> float:
        """Distance from the stance contact point to the swing foot's contact point at heel strike
        (the rolled distance of the stance foot during the step is not included)."""
        return (self.params.l - self.R_dyn) * (math.sin(t1) - math.sin(t2))

    def potential(self, q: np.ndarray) -> np.ndarray:
        """Potential energy P(theta) = M g (Zg cos(slope) - Xg sin(slope)) in the step frame."""
        rg = self.com(q)
        p = self.params
        return p.M * p.g * (rg[..., 1] * math.cos(self.slope) - rg[..., 0] * math.sin(self.slope))

    def energy(self, x: np.ndarray) -> np.ndarray:
        """Mechanical energy E = 1/2 dtheta^T M dtheta + P (Eq. 2), step frame."""
        x = np.asarray(x, dtype=float)
        dq = x[..., 2:4]
        kin = 0.5 * np.einsum("...i,...ij,...j->...", dq, self.mass_matrix(x[..., :2]), dq)
        return kin + self.potential(x[..., :2])


@dataclass(frozen=True)
class FlatFeetModel(CompassModel):
    """Fully actuated flat-feet model of Eq. 1 (ankle and hip torques; point-foot geometry)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.params.R != 0.0:
            raise ValueError(f"R must be 0 for the flat-feet model (got {self.params.R!r}); "
                             "use the semicircular or virtual-flat model for R > 0")
        self._finish(name="flat", R_dyn=0.0, impact_radius=0.0, real_actuators=(True, True), free_ankle=False)


@dataclass(frozen=True)
class SemicircularFeetModel(CompassModel):
    """Underactuated semicircular-feet model of Eq. 25 (hip torque only; R = 0 is point feet)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        R = self.params.R
        self._finish(name="semicircular", R_dyn=R, impact_radius=R, real_actuators=(False, True), free_ankle=True)


@dataclass(frozen=True)
class VirtualFlatFeetModel(CompassModel):
    """Virtual flat-feet model (Sec. 5.2): flat-feet dynamics, semicircular (radius R) heel strike.

    Its ankle input carries the virtual ankle torque -M R g sin(theta1) of the rolling effect,
    which is not a real actuator.
    """

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.slope != 0.0:
            raise ValueError(f"slope must be 0 for the virtual-flat model (got {self.slope!r})")
        self._finish(name="virtual-flat", R_dyn=0.0, impact_radius=self.params.R,
                  real_actuators=(False, True), free_ankle=False)


@dataclass(frozen=True)
class LinearizedModel(CompassModel):
    """Linearised semicircular-feet model M0 ddtheta + G0 theta = S uH (Eqs. 33, 41, 42).

    Its controller uses the linearised CoM velocity of Eq. 48; heel strike is the nonlinear
    semicircular one (Appendix). Positions (CoM, contact) use the nonlinear kinematics.
    """

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.slope != 0.0:
            raise ValueError(f"slope must be 0 for the linearized model (got {self.slope!r})")
        p = self.params
        R = p.R
        M0 = np.array([[p.mH * p.l ** 2 + p.m * p.a ** 2 + p.m * p.l ** 2, -p.m * p.b * p.l],
                       [-p.m * p.b * p.l, p.m * p.b ** 2]])
        G0 = np.diag([-(self._K1 - p.M * R) * p.g, self._K2 * p.g])
        self._finish(name="linearized", R_dyn=R, impact_radius=R, real_actuators=(False, True), free_ankle=True,
                  M0=M0, G0=G0, _g0=(float(G0[0, 0]), float(G0[1, 1])),
                  _M0inv=tuple(tuple(float(v) for v in row) for row in np.linalg.inv(M0)))

    def accel_fn(self):
        """Eq. 41: ddtheta = M0^-1 (S u - G0 theta)."""
        (i11, i12), (i21, i22) = self._M0inv
        g11, g22 = self._g0

        def accel(t1, t2, d1, d2, u1, u2):
            r1 = u1 + u2 - g11 * t1
            r2 = -u2 - g22 * t2
            return i11 * r1 + i12 * r2, i21 * r1 + i22 * r2
        return accel

    def xg_dot(self, t1: float, t2: float, d1: float, d2: float) -> float:
        """Linearised CoM velocity of Eq. 48: ((mH l + 2 m a) dtheta1 + m b dthetaH) / M."""
        p = self.params
        return ((p.mH * p.l + 2 * p.m * p.a) * d1 + p.m * p.b * (d1 - d2)) / p.M

    def jx(self, t1: float, t2: float) -> tuple[float, float]:
        """Linearised J_X of Eq. 48 in (theta1, theta2) coordinates."""
        return self._K1 / self.params.M, -self._K2 / self.params.M

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Constant M0 (Eq. 33), broadcast to the shape of q."""
        q = np.asarray(q, dtype=float)
        return np.broadcast_to(self.M0, q.shape[:-1] + (2, 2)).copy()

    def coriolis_matrix(self, x: np.ndarray) -> np.ndarray:
        """Zero: the linearisation of C dtheta about the equilibrium vanishes (Sec. 5.1)."""
        x = np.asarray(x, dtype=float)
        return np.zeros(x.shape[:-1] + (2, 2))

    def bias(self, x: np.ndarray) -> np.ndarray:
        """G0 theta (Eq. 41; the linearised C dtheta is zero)."""
        x = np.asarray(x, dtype=float)
        return x[..., :2] * np.diag(self.G0)

    def _energy_f(self, t1: float, t2: float, d1: float, d2: float, X: float, Z: float) -> float:
        (m11, m12), (_, m22) = self.M0
        g11, g22 = self._g0
        kin = 0.5 * (m11 * d1 * d1 + 2.0 * m12 * d1 * d2 + m22 * d2 * d2)
        return kin + self.params.g * (self._K1 - self._K2) + 0.5 * (g11 * t1 * t1 + g22 * t2 * t2)

    def potential(self, q: np.ndarray) -> np.ndarray:
        """Quadratic potential P(0) + 1/2 theta^T G0 theta, whose gradient is G0 theta."""
        q = np.asarray(q, dtype=float)
        p0 = self.params.g * (self._K1 - self._K2)
        return p0 + 0.5 * (self.G0[0, 0] * q[..., 0] ** 2 + self.G0[1, 1] * q[..., 1] ** 2)


_MODELS = {"flat": FlatFeetModel, "semicircular": SemicircularFeetModel,
           "virtual-flat": VirtualFlatFeetModel, "linearized": LinearizedModel}


def make_model(name: str, params: WalkerParams | None = None, slope: float = 0.0) -> CompassModel:
    """Build a model by name: one of MODEL_NAMES ('virtual_flat' is accepted for 'virtual-flat')."""
    key = name.replace("_", "-")
    if key not in _MODELS:
        raise ValueError(f"model must be one of {', '.join(MODEL_NAMES)} (got {name!r})")
    return _MODELS[key](params or WalkerParams(), slope)
