"""The operating grid of a map: speeds x pressure differences x displacements, cut into
chains along the speed axis (warm starts run along a chain)."""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hydrospice.ports.units import parse_quantity
from hydrospice.solver.yamlmarks import read_yaml

from .rigspec import MapError, Point

#: the seed's operating grid (Fig. 17/18): speeds, pressure differences, displacements
SEED_SPEEDS_RPM = (250.0, 500.0, 750.0, 1000.0, 1500.0, 2000.0)
SEED_DP_BAR = (25.0, 50.0, 100.0, 150.0, 200.0, 225.0)
SEED_DISPLACEMENTS = (0.25, 0.5, 0.75, 1.0)

def _q(value, unit_si, display_factor):
    """A grid value: a number in the display unit, or a quantity string ("1500 rpm")."""
    if isinstance(value, str):
        s = value.strip()
        if s.endswith("%"):
            return float(s[:-1]) / 100.0
        try:
            return float(s)
        except ValueError:
            v = parse_quantity(s, unit_si) * display_factor
            return float(f"{v:.12g}")        # "100 bar" is 100, not 100.00000000000001
    return float(value)


@dataclass(frozen=True)
class Grid:
    """The map's axes in display units: speeds (rpm), pressure differences (bar),
    displacement fractions (1 = full)."""
    speed: tuple = SEED_SPEEDS_RPM
    dp: tuple = SEED_DP_BAR
    displacement: tuple = (1.0,)

    def __post_init__(self):
        for nm in ("speed", "dp", "displacement"):
            v = tuple(sorted({float(x) for x in getattr(self, nm)}))
            if not v:
                raise MapError(f"grid {nm}: no values")
            if any(not math.isfinite(x) or x <= 0 for x in v):
                raise MapError(f"grid {nm}: values must be positive, got {v}")
            object.__setattr__(self, nm, v)
        if any(x > 1.0 + 1e-12 for x in self.displacement):
            raise MapError(f"grid displacement: fractions of the full displacement are at most "
                           f"1 (100 %), got {self.displacement}")

    @property
    def shape(self):
        return len(self.displacement), len(self.dp), len(self.speed)

    @property
    def size(self):
        return int(np.prod(self.shape))

    @classmethod
    def seed(cls, displacement_supported=True):
        return cls(SEED_SPEEDS_RPM, SEED_DP_BAR,
                   SEED_DISPLACEMENTS if displacement_supported else (1.0,))

    @classmethod
    def parse(cls, spec, default: "Grid | None" = None) -> "Grid":
        """A grid from a dict ({speed, dp, displacement}), a YAML/JSON file, ``"seed"`` or a
        string ``"n=250,500,1000;dp=25,100 bar;x=50%,100%"`` (ranges ``a:b:k`` are k values
        from a to b). Missing axes come from ``default``."""
        default = default or cls()
        if spec is None:
            return default
        if isinstance(spec, Grid):
            return spec
        if isinstance(spec, (str, Path)) and str(spec).strip() == "seed":
            return cls(SEED_SPEEDS_RPM, SEED_DP_BAR, SEED_DISPLACEMENTS)
        if isinstance(spec, (str, Path)) and os.path.isfile(str(spec)):
            spec = read_yaml(Path(spec), error=MapError, what="grid file")
            if isinstance(spec, dict) and "grid" in spec:
                spec = spec["grid"]
        if isinstance(spec, str):
            d = {}
            for part in re.split(r"[;\s]+(?=[A-Za-z_]+\s*=)", spec.strip()):
                if not part.strip():
                    continue
                if "=" not in part:
                    raise MapError(f"grid: expected AXIS=V1,V2,... got {part!r}")
                k, v = part.split("=", 1)
                vals = []
                for item in v.split(","):
                    item = item.strip()
                    if not item:
                        continue
                    m = re.fullmatch(r"([^:]+):([^:]+):(\d+)", item)
                    vals += list(np.linspace(float(m[1]), float(m[2]), int(m[3]))) if m \
                        else [item]
                d[k.strip()] = vals
            spec = d
        if not isinstance(spec, dict):
            raise MapError(f"grid: expected a mapping {{speed, dp, displacement}}, got {spec!r}")
        alias = {"n": "speed", "speed": "speed", "rpm": "speed", "dp": "dp", "p": "dp",
                 "x": "displacement", "disp": "displacement", "displacement": "displacement"}
        out = {"speed": default.speed, "dp": default.dp, "displacement": default.displacement}
        for k, v in spec.items():
            if k not in alias:
                raise MapError(f"grid: unknown axis {k!r} (speed|n, dp, displacement|x)")
            if not isinstance(v, (list, tuple)):
                v = [v]
            a = alias[k]
            if a == "speed":
                out[a] = [_q(x, "rad/s", 30 / math.pi) for x in v]
            elif a == "dp":
                out[a] = [_q(x, "Pa", 1e-5) for x in v]
            else:
                out[a] = [_q(x, "1", 1.0) for x in v]
        return cls(**out)

    def points(self):
        """Every point, in chain order: displacement, dp, then increasing speed."""
        return [pt for ch in self.chains() for pt in ch]

    def chains(self):
        """Lists of points along the speed axis (warm starts run along a chain)."""
        out = []
        for ix, x in enumerate(self.displacement):
            for idp, dp in enumerate(self.dp):
                out.append([Point(n, dp, x, (ix, idp, i_n)) for i_n, n in enumerate(self.speed)])
        return out

    def to_dict(self):
        return {"speed": list(self.speed), "dp": list(self.dp),
                "displacement": list(self.displacement)}

