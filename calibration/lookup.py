"""Lookup tables of first-level parameter sets over the operating point (n, dp, V_frac).

The first level calibrates one parameter set per calibration point (the seed's Eq. 36-37);
"these combinations can then be used to create lookup tables that evaluate the parameters
for intermediate operating conditions". A table is a CSV file::

    # hydrospice first-level lookup table
    # target h_PC: unit.pgap.h_PC
    # target h_CV: unit.gap_A.h_CV unit.gap_B.h_CV
    point,n [rpm],dp [bar],V_frac [1],h_PC [um],h_CV [um]
    c1,1000,100,1.0,24.1,19.8
    ...

``LookupTable.load(path)(n_rpm, dp_bar, V_frac)`` interpolates linearly over the axes that
vary in the table (a full grid: multilinear, ``RegularGridInterpolator``; scattered points:
piecewise linear on a Delaunay triangulation of the axes scaled to [0, 1]), clamped to the
table's range (nearest point outside the convex hull). ``overlay(...)`` gives the netlist
overlay ``{target: "value unit"}`` for that operating point (``hydrospice run --params``);
``write_overlay(path, ...)`` writes it.
"""
from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator, RegularGridInterpolator

from hydrospice.ports.units import convert

AXES = ("n", "dp", "V_frac")
AXIS_UNITS = {"n": "rpm", "dp": "bar", "V_frac": "1"}


@dataclass
class LookupTable:
    names: list                 # parameter names
    units: list                 # display units
    targets: dict               # name -> list of model parameters
    si_units: dict              # name -> SI unit of the targets
    points: list                # ids
    X: np.ndarray               # (n_rows, 3): n rpm, dp bar, V_frac
    Y: np.ndarray               # (n_rows, n_params): SI values

    # ------------------------------------------------------------------ io
    def save(self, path):
        path = Path(path)
        lines = ["# hydrospice first-level lookup table (docs/calibration.md)"]
        for n in self.names:
            lines.append(f"# target {n}: {' '.join(self.targets[n])} [{self.si_units[n]}]")
        head = ["point", "n [rpm]", "dp [bar]", "V_frac [1]"] + \
            [f"{n} [{u}]" for n, u in zip(self.names, self.units)]
        lines.append(",".join(head))
        for pid, x, y in zip(self.points, self.X, self.Y):
            vals = [convert(v, self.si_units[n], u) if u != "1" else v
                    for n, u, v in zip(self.names, self.units, y)]
            lines.append(",".join([str(pid)] + [f"{float(v):.12g}" for v in list(x) + vals]))
        path.write_text("\n".join(lines) + "\n")
        return path

    @classmethod
    def load(cls, path):
        path = Path(path)
        targets, si = {}, {}
        rows = []
        header = None
        for line in path.read_text().splitlines():
            s = line.strip()
            if not s:
                continue
            if s.startswith("#"):
                m = re.match(r"#\s*target\s+(\S+):\s*(.*?)\s*\[(.*)\]\s*$", s)
                if m:
                    targets[m.group(1)] = m.group(2).split()
                    si[m.group(1)] = m.group(3)
                continue
            cells = next(csv.reader([line]))
            if header is None:
                header = cells
            else:
                rows.append(cells)
        names, units = [], []
        for h in header[4:]:
            m = re.match(r"\s*(\S+)\s*\[(.*)\]\s*$", h)
            names.append(m.group(1))
            units.append(m.group(2))
        X = np.array([[float(c) for c in r[1:4]] for r in rows])
        Y = np.array([[convert(float(c), u, si[n]) if u != "1" else float(c)
                       for c, n, u in zip(r[4:], names, units)] for r in rows])
        return cls(names, units, targets, si, [r[0] for r in rows], X, Y)

    # ------------------------------------------------------------------ interpolation
    def _axes(self):
        return [i for i in range(3) if len(np.unique(self.X[:, i])) > 1]

    def __call__(self, n_rpm, dp_bar, V_frac=1.0) -> dict:
        """{parameter name: SI value} at the operating point."""
        q = np.array([abs(n_rpm), dp_bar, V_frac], float)
        act = self._axes()
        if not act or len(self.X) == 1:
            return dict(zip(self.names, map(float, self.Y[0])))
        lo, hi = self.X[:, act].min(0), self.X[:, act].max(0)
        qa = np.clip(q[act], lo, hi)
        grid = [np.unique(self.X[:, i]) for i in act]
        if int(np.prod([len(g) for g in grid])) == len(self.X):
            shape = [len(g) for g in grid]
            out = {}
            pos = [np.searchsorted(g, self.X[:, i]) for g, i in zip(grid, act)]
            for j, n in enumerate(self.names):
                V = np.full(shape, np.nan)
                V[tuple(pos)] = self.Y[:, j]
                out[n] = float(RegularGridInterpolator(grid, V)(qa[None, :])[0])
            return out
        s = (self.X[:, act] - lo) / np.where(hi > lo, hi - lo, 1.0)
        qs = (qa - lo) / np.where(hi > lo, hi - lo, 1.0)
        out = {}
        if len(act) == 1:
            o = np.argsort(s[:, 0])
            for j, n in enumerate(self.names):
                out[n] = float(np.interp(qs[0], s[o, 0], self.Y[o, j]))
            return out
        try:
            lin = LinearNDInterpolator(s, self.Y)
            v = lin(qs[None, :])[0]
        except Exception:       # degenerate (collinear) points
            v = np.full(len(self.names), np.nan)
        if not np.all(np.isfinite(v)):
            v = NearestNDInterpolator(s, self.Y)(qs[None, :])[0]
        return dict(zip(self.names, map(float, v)))

    def overlay(self, n_rpm, dp_bar, V_frac=1.0) -> dict:
        """Netlist overlay {target: "value unit"} at the operating point."""
        vals = self(n_rpm, dp_bar, V_frac)
        out = {}
        for n, u in zip(self.names, self.units):
            v = vals[n]
            txt = f"{convert(v, self.si_units[n], u):.8g} {u}" if u != "1" else f"{v:.8g}"
            for t in self.targets[n]:
                out[t] = txt
        return out

    def write_overlay(self, path, n_rpm, dp_bar, V_frac=1.0):
        ov = self.overlay(n_rpm, dp_bar, V_frac)
        head = (f"# first-level parameters interpolated at n = {n_rpm:g} rpm, dp = {dp_bar:g} "
                f"bar, V = {100 * V_frac:g} % (hydrospice.calibration.lookup)\n")
        Path(path).write_text(head + yaml.safe_dump(ov, sort_keys=False))
        return path
