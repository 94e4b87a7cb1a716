"""The result of a map: records per point, a tidy table, an xarray dataset, files.

Outputs (``MapResult.save``): ``map.csv`` and ``map.parquet`` (tidy: one row per operating
point, one column per quantity, ``name [unit]`` headers as in ``Result.to_frame``; the
Parquet schema also holds ``{"units": ...}``), ``map.nc`` (xarray, dims displacement x dp x
n, plus ``angle`` for the last period's torque and flow traces; units in attrs; netCDF3 via
scipy) and ``map_summary.json``. Plots: ``analysis.map_plots``. Unconverged points are
flagged in the table and NaN in the dataset and the plots.

The checkpoint (``checkpoint-KEY.jsonl`` in the output folder, KEY the rig's key) holds one
record per finished point; :func:`read_checkpoint` gives those of a rig.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..parallel import JsonlCheckpoint, read_jsonl
from ..rigspec import MapError, Point
from ..grid import Grid

__all__ = ["MapResult", "checkpoint_path", "read_checkpoint", "open_checkpoint"]


@dataclass
class MapResult:
    rig_name: str
    grid: Grid
    units: dict
    trace_units: dict
    records: dict                         # point key -> record
    stats: dict = field(default_factory=dict)
    mode: str = "motor"
    n_per_period: int = 360
    period: str = "revolution"

    def record(self, point: Point):
        return self.records.get(point.key)

    @property
    def failed(self):
        return [r for r in self.records.values() if not r.get("converged")]

    def table(self):
        """Tidy table: one row per point, ``name [unit]`` columns (units also in
        ``df.attrs["units"]``)."""
        value_cols = [k for k in self.units if k not in ("n", "dp", "displacement", "converged",
                                                          "periods", "wall", "start", "error")]
        rows = []
        for pt in self.grid.points():
            r = self.records.get(pt.key)
            row = {"n": pt.n, "dp": pt.dp, "displacement": pt.x}
            if r is None:
                row.update(converged=False, periods=0, error="not computed", start="",
                           wall=float("nan"))
            else:
                row.update(converged=bool(r["converged"]), periods=int(r["periods"]),
                           error=r.get("error") or "", start=r.get("start", ""),
                           wall=float(r.get("wall", float("nan"))))
                for k in value_cols:
                    row[k] = float(r["values"].get(k, float("nan"))) if r["values"] else \
                        float("nan")
            rows.append(row)
        order = ["n", "dp", "displacement", "converged", "periods"] + value_cols + \
            ["wall", "start", "error"]
        import pandas as pd              # a table: imported when one is made
        df = pd.DataFrame(rows)
        for k in order:
            if k not in df:
                df[k] = float("nan")
        df = df[order]
        df.columns = [f"{k} [{self.units[k]}]" for k in order]
        df.attrs["units"] = {k: self.units[k] for k in order}
        return df

    def dataset(self):
        """xarray Dataset over (displacement, dp, n) [+ angle for traces]; units in attrs;
        unconverged points are NaN (their flag and periods are variables)."""
        g = self.grid
        shape = g.shape
        skip = ("n", "dp", "displacement", "converged", "periods", "wall", "start", "error")
        names = [k for k in self.units if k not in skip]
        data = {k: np.full(shape, np.nan) for k in names + ["wall"]}
        conv = np.zeros(shape, np.int8)
        per = np.zeros(shape, np.int32)
        na = self.n_per_period + 1
        tr = {k: np.full(shape + (na,), np.nan) for k in self.trace_units}
        for pt in g.points():
            r = self.records.get(pt.key)
            if r is None:
                continue
            i = pt.index
            per[i] = int(r["periods"])
            data["wall"][i] = float(r.get("wall", np.nan))
            if not r["converged"]:
                continue
            conv[i] = 1
            for k in names:
                data[k][i] = r["values"].get(k, np.nan)
            for k in tr:
                y = r["traces"].get(k)
                if y is not None and len(y) == na:
                    tr[k][i] = y
        dims = ("displacement", "dp", "n")
        import xarray as xr              # a writer: imported when a file is written
        ds = xr.Dataset({k: (dims, v) for k, v in data.items()},
                        coords={"displacement": list(g.displacement), "dp": list(g.dp),
                                "n": list(g.speed)})
        ds["converged"] = (dims, conv)
        ds["periods"] = (dims, per)
        turn = 360.0 if self.period == "revolution" else float("nan")
        ds = ds.assign_coords(angle=np.linspace(0.0, 1.0, na) * 360.0)
        for k, v in tr.items():
            ds[k] = (dims + ("angle",), v)
            ds[k].attrs["units"] = self.trace_units[k]
            ds[k].attrs["long_name"] = f"{k[:-6]} over the last period"
        for k in names:
            ds[k].attrs["units"] = self.units[k]
        ds["wall"].attrs["units"] = "s"
        ds["converged"].attrs.update(units="1", long_name="1: periodic steady state reached")
        ds["periods"].attrs.update(units="1", long_name="periods integrated")
        ds["n"].attrs.update(units="rpm", long_name="shaft speed")
        ds["dp"].attrs.update(units="bar", long_name="pressure difference set on the rig")
        ds["displacement"].attrs.update(units="1", long_name="fraction of full displacement")
        ds["angle"].attrs.update(units="deg", long_name="shaft angle over the last period"
                                 if turn == 360.0 else "fraction of the last period x 360")
        # (not "mode": scipy's netCDF writer keeps its file mode under that attribute name)
        ds.attrs.update(rig=self.rig_name, operating_mode=self.mode, period=self.period,
                        note="NaN where converged == 0 (the table keeps those values, flagged)")
        return ds

    def save(self, out) -> dict:
        """map.csv, map.parquet, map.nc and map_summary.json in ``out``; returns the paths."""
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        df = self.table()
        paths = {}

        def atomic(path, write):
            tmp = path.with_name(path.name + ".part")
            try:
                write(tmp)
                os.replace(tmp, path)
            finally:
                if tmp.exists():
                    tmp.unlink()
            paths[path.suffix[1:]] = str(path)

        atomic(out / "map.csv", lambda p: df.to_csv(p, index=False))
        units = df.attrs["units"]

        def wpq(p):
            import pyarrow as pa         # a writer: imported when the file is written
            import pyarrow.parquet as pq
            t = pa.Table.from_pandas(df, preserve_index=False)
            md = dict(t.schema.metadata or {})
            md[b"units"] = json.dumps(units).encode()
            pq.write_table(t.replace_schema_metadata(md), p)
        atomic(out / "map.parquet", wpq)
        atomic(out / "map.nc", lambda p: self.dataset().to_netcdf(p, engine="scipy"))
        summ = {"rig": self.rig_name, "points": self.grid.size,
                "converged": int(sum(1 for r in self.records.values() if r.get("converged"))),
                "failed": [r["key"] for r in self.failed], "grid": self.grid.to_dict(),
                **self.stats}
        (out / "map_summary.json").write_text(json.dumps(summ, indent=2, default=str))
        paths["summary"] = str(out / "map_summary.json")
        return paths


def checkpoint_path(out, key) -> Path:
    return Path(out) / f"checkpoint-{key}.jsonl"


def read_checkpoint(path: Path, key: str) -> dict:
    """Finished points of this rig (a torn last line from an interrupt is skipped)."""
    return read_jsonl(path, lambda r: r.get("spec_key") == key)


def open_checkpoint(path: Path | None) -> JsonlCheckpoint:
    """The map's checkpoint, locked: a second map on it is refused."""
    return JsonlCheckpoint(path, "another map is running on {path} (the same spec and output "
                           "folder); wait for it or use another --out", error=MapError)
