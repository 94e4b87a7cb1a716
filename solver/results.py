"""Named, unit-carrying time series of every variable, output and quadrature."""
from __future__ import annotations

import difflib
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class Result:
    t: np.ndarray
    names: list[str]
    units: list[str]
    data: np.ndarray                  # (n_values, n_times)
    wall_s: float = 0.0
    stats: dict = field(default_factory=dict)
    name: str = ""
    _index: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        self._index = {n: i for i, n in enumerate(self.names)}

    def __contains__(self, key):
        return key in self._index or any(n.startswith(key + "[") for n in self.names)

    def __getitem__(self, key: str) -> np.ndarray:
        """A variable by name; a vector base name (``pistons.p``) gives (width, n_times)."""
        if key in self._index:
            return self.data[self._index[key]]
        rows = [i for n, i in self._index.items() if n.startswith(key + "[") and
                n[len(key) + 1:-1].isdigit()]
        if rows:
            rows.sort(key=lambda i: int(self.names[i][len(key) + 1:-1]))
            return self.data[rows]
        close = difflib.get_close_matches(key, self.names, n=3)
        raise KeyError(f"no variable {key!r}" + (f"; did you mean {', '.join(close)}?" if close
                                                  else ""))

    def unit(self, key: str) -> str:
        if key in self._index:
            return self.units[self._index[key]]
        return self.units[next(i for n, i in self._index.items() if n.startswith(key + "["))]

    def last_period(self, period: float) -> np.ndarray:
        return self.t >= self.t[-1] - period * (1 + 1e-9)

    def to_frame(self):
        cols = {"time [s]": self.t}
        for n, u, row in zip(self.names, self.units, self.data):
            cols[f"{n} [{u}]"] = row
        import pandas as pd              # a table: imported when one is made
        return pd.DataFrame(cols)

    def to_dataset(self):
        """An xarray Dataset over time, one variable per result, units in attrs."""
        import xarray as xr              # a writer: imported when a file is written
        ds = xr.Dataset({n: ("time", row) for n, row in zip(self.names, self.data)},
                        coords={"time": self.t})
        ds["time"].attrs["units"] = "s"
        for n, u in zip(self.names, self.units):
            ds[n].attrs["units"] = u
        ds.attrs["circuit"] = self.name
        return ds

    def save(self, path):
        """CSV, Parquet or netCDF (``.nc``, for large runs) by extension; written to a
        temporary file, then renamed, so nothing half-written is left behind."""
        path = Path(path)
        tmp = path.with_name(path.name + ".part")
        try:
            if path.suffix == ".nc":
                self.to_dataset().to_netcdf(tmp, engine="scipy")
            elif path.suffix == ".parquet":
                self.to_frame().to_parquet(tmp)
            else:
                self.to_frame().to_csv(tmp, index=False)
            os.replace(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()
        return path
