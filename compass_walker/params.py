"""Physical parameters of the compass-like biped (Table I of the paper)."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields


@dataclass(frozen=True)
class WalkerParams:
    """Masses (kg), lengths (m) and gravity (m/s^2); Table I defaults, R = 0 is point/flat feet.

    ``a`` is the distance from the foot (tip) to a leg's mass, ``b`` from the hip to it, so the leg
    length is ``l = a + b``; ``R`` is the radius of the semicircular feet (Fig. 7).
    """

    mH: float = 10.0
    m: float = 5.0
    a: float = 0.5
    b: float = 0.5
    R: float = 0.0
    g: float = 9.81

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{f.name} must be a finite number (got {value!r})")
        for name in ("mH", "m", "a", "b", "g"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"{name} must be > 0 (got {getattr(self, name)!r})")
        if not 0.0 <= self.R <= self.l:
            raise ValueError(f"R must be in [0, l] = [0, {self.l:g}] m (got {self.R!r})")

    @property
    def l(self) -> float:
        """Leg length l = a + b (m)."""
        return self.a + self.b

    @property
    def M(self) -> float:
        """Total mass M = mH + 2m (kg), Eq. 4."""
        return self.mH + 2.0 * self.m

    def replace(self, **changes: float) -> WalkerParams:
        """A validated copy with some fields changed."""
        return WalkerParams(**{**asdict(self), **changes})

    def as_dict(self) -> dict[str, float]:
        return asdict(self)
