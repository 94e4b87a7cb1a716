"""Model outputs at measured operating points, for any parameter values: what compare,
diagnose and series comparison ask of a rig.

    ev = RigEvaluator.from_netlist("netlists/sh7v55_motor_rig.yaml")
    frame = ev.evaluate(meas.data, {"unit.pgap.h_PC": 18e-6})   # one row per point

Every evaluation is :meth:`Rig.run_periodic` / :meth:`Rig.evaluate_si` - the same periodic
steady state and the same efficiencies as a map point or a calibration point (``analysis.rig``)
- with two economies of repeated evaluation at the same points:

* warm starts: each point keeps the periodic state of its last evaluation and the next one
  starts there (a fitting loop changes parameters a little at a time); a point seen for the
  first time starts from the last converged state of any point (evaluations run in a fixed
  order, so the result does not depend on anything else);
* outputs alone: when the parameters that changed enter neither the model's equations nor
  the quadratures averaged (a friction torque on a speed-driven shaft), the stored last period
  (t, X, Z) is kept and only the outputs are evaluated on it. The cycle mean of an output
  that the solver integrated (``means: quadrature``) moves by the trapezoidal mean of the
  change of the output over the stored grid: exact at the stored parameters, and the change
  of a smooth loss term is what the rule integrates well.

``jac=True`` is a finite-difference neighbour of the last evaluation: the same start state and
the same number of periods, so that the difference carries no convergence noise, and the
stored state is left as it was.

Points are the rows of a ``Measurements`` frame (``analysis.measurements``: ``mode``,
``n_rpm`` signed, ``dp`` [Pa], ``p_LP`` [Pa], ``V_frac``, ``mu`` [Pa s]), as
:func:`point_of_row` reads them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np
import pandas as pd

from hydrospice.ports.errors import HydrospiceError

from .fastpath import OutputEvaluator
from .periodic import PeriodicRunner
from .rig import Rig
from .rigderive import case_source
from .rigspec import Point

__all__ = ["RigEvaluator", "point_of_row", "COLUMNS"]

#: frame columns of an evaluation (SI) <- the rig's si names
COLUMNS = {"Q_HP": "Q_high", "Q_LP": "Q_low", "Q_dr": "Q_drain", "M": "torque",
           "dp_model": "dp", "V_g": "V_g", "eta_v": "eta_v", "eta_hm": "eta_hm",
           "eta_t": "eta_t"}


def _finite(v) -> bool:
    try:
        return v is not None and math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def point_of_row(rig: Rig, row) -> Point:
    """The rig's operating point of a measured row (a Series/dict in SI)."""
    n = float(row["n_rpm"]) if "n_rpm" in row and _finite(row.get("n_rpm")) else \
        float(row["w"]) * 30 / math.pi
    x = float(row["V_frac"]) if _finite(row.get("V_frac")) else 1.0
    p_low = float(row["p_LP"]) if _finite(row.get("p_LP")) else None
    sets = []
    if rig.mu_name and _finite(row.get("mu")):
        sets.append((rig.mu_name, float(row["mu"])))
    mode = row.get("mode") if isinstance(row.get("mode"), str) else None
    hp = row.get("high_port")
    if hp in ("A", "B"):         # the port pressures say which way the unit turns
        n = abs(n) * rig.direction(mode, hp)
    return Point(n, abs(float(row["dp"])) * 1e-5, x, (), mode, p_low, tuple(sets))


@dataclass
class _State:
    """A point's last full evaluation."""
    xs: np.ndarray                      # warm start of the next one (end of its last period)
    zs: np.ndarray
    t_end: float
    start: tuple                        # (xs, zs, t0) it started from
    periods: int
    p: np.ndarray                       # its parameters
    traj: tuple | None                  # (t, X, Z) of its last period
    averages: dict
    V: np.ndarray | None = None         # grid means of the outputs on traj at p (lazy)


class RigEvaluator:
    """A rig evaluated at measured points for any parameter values (see the module)."""

    def __init__(self, rig: Rig):
        self.rig = rig
        self.model = rig.model
        self.circuit = rig.model.flat.circuit
        m = self.model
        f = ca.vertcat(m.ode, m.alg)
        self.state_params = set(ca.jacobian(f, m.p).sparsity().get_col()) if f.numel() else set()
        quads = [n for n in rig.averaged if n in m.quad_names]
        rows = [m.quad_names.index(q) for q in quads]
        self.quad_params = set(ca.jacobian(m.quad[rows], m.p).sparsity().get_col()) \
            if rows else set()
        self._values = [n for n in rig.averaged if n not in m.quad_names]
        self._out = None                    # fastpath.OutputEvaluator of self._values
        self.cache: dict = {}
        self._last = None                   # (xs, zs, t) of the last converged evaluation
        self.stats = {"full": 0, "fast": 0, "periods": 0}

    @classmethod
    def from_netlist(cls, netlist, *, spec=None, extra=None, overlays=(), overrides=None,
                     periodic=None) -> "RigEvaluator":
        return cls(Rig.from_netlist(netlist, spec=spec, extra=extra, overlays=overlays,
                                    overrides=overrides, periodic=periodic))

    def with_extra(self, extra: dict) -> "RigEvaluator":
        """The same rig with components added (a diagnosis candidate), warm-started from
        this one's states."""
        rig = Rig(self.rig.spec.with_extra(extra), periodic=self.rig.periodic)
        ev = RigEvaluator(rig)
        ev.warm_from(self)
        return ev

    # ------------------------------------------------------------------ the rig's facts
    def param(self, name) -> float:
        return self.rig.value(name)

    @property
    def unit(self) -> str:
        return self.rig.unit

    def component_names(self) -> set:
        return set(self.circuit.components) | set(self.rig.spec.extra)

    def point(self, row) -> Point:
        return point_of_row(self.rig, row)

    def V_g(self, row, params=None) -> float:
        pt = self.point(row)
        return self.rig.V_g(self.rig.params(pt, params), pt)

    def unit_geometry(self) -> dict:
        """n_p, D_pi, R_A, beta (netlist) and beta_max (the displacement's full angle) of the
        unit's chamber set."""
        r = self.rig
        c = r.vg_comp
        if not c:
            raise HydrospiceError("the rig's spec gives V_g as a value: no chamber set")
        beta = r.value(r.beta_name) if r.beta_name else r.disp["max"]
        bmax = r.disp["max"] if r.disp and r.disp["law"] == "sin" else beta
        return {"n_p": r.n_p, "D_pi": r.value(f"{c}.D_pi"), "R_A": r.value(f"{c}.R_A"),
                "beta": beta, "beta_max": bmax}

    def follow_displacement(self, names):
        self.rig.follow_displacement(names)

    def case_pressure(self) -> float:
        """The pressure of the source behind the unit's case port (Pa; 1 bar when the rig
        has none: ``rigderive.case_source``)."""
        name = case_source(self.circuit, self.model)
        return self.param(name) if name else 1e5

    def viscosity(self) -> float:
        """The netlist's dynamic viscosity (Pa s) where the spec names it (``viscosity:``),
        else that of the fluid at its reference state."""
        r = self.rig
        if r.mu_name:
            return r.value(r.mu_name)
        fl = getattr(self.circuit.components.get("fluid"), "instance", None)
        mu = getattr(fl, "values", {}).get("mu0") if fl is not None else None
        return float(mu) if isinstance(mu, (int, float)) else 0.03

    # ------------------------------------------------------------------ evaluation
    def _fast(self, st: _State, pt, p):
        """Cycle means at p on the stored trajectory (only output-side parameters changed):
        ``analysis.fastpath.OutputEvaluator``'s means at the old and the new parameters, their
        difference added to the stored means."""
        t, X, Z = st.traj
        avg = dict(st.averages)
        if self._values:
            if self._out is None or self._out.n_grid != len(t):
                self._out = OutputEvaluator(self.model, self._values, len(t))
            if st.V is None:
                st.V = self._out.means(t, X, Z, st.p[:, None])[:, 0]
            V = self._out.means(t, X, Z, p[:, None])[:, 0]
            for i, n in enumerate(self._values):
                avg[n] = st.averages[n] + float(V[i] - st.V[i])
        self.stats["fast"] += 1
        return avg

    def _start(self, st, p, jac):
        m = self.model
        if st is None and self._last is not None:    # a new point: from the last one's state
            return self._last, None
        if st is None:
            xs = np.array(m.x0(p)).ravel()
            zs = np.array(m.z0(p)).ravel() if not m.is_ode else np.zeros(0)
            return (xs, zs, 0.0), None
        if jac:
            return st.start, st.periods
        return (st.xs, st.zs, st.t_end), None

    def evaluate_point(self, key, pt: Point, p, jac=False):
        """(cycle means, converged, periods, fast) of one point at parameters p."""
        st = self.cache.get(key)
        if st is not None and st.traj is not None:
            diff = set(np.nonzero(p != st.p)[0])
            if not diff & (self.state_params | self.quad_params):
                return self._fast(st, pt, p), True, st.periods, True
        start, fixed = self._start(st, p, jac)
        self.stats["full"] += 1
        res, _ = self.rig.run_periodic(pt, start[0], start[1], p=p, periods=fixed,
                                       t0=start[2])
        self.stats["periods"] += res.periods
        if not jac:
            if res.converged:
                self._last = (res.xs_end, res.zs_end, res.t_end)
            self.cache[key] = _State(res.xs_end, res.zs_end, res.t_end, start, res.periods,
                                     p.copy(), res.trajectory, dict(res.averages))
        return res.averages, bool(res.converged), res.periods, False

    def row(self, pt: Point, p, avg) -> dict:
        si = self.rig.evaluate_si(pt, p, avg)
        out = {c: float(si[k]) for c, k in COLUMNS.items() if k in si}
        for c in ("Q_HP", "Q_LP", "Q_dr", "M"):
            if c in out:
                out[c] = abs(out[c])
        out.setdefault("Q_LP", np.nan)
        out.setdefault("Q_dr", np.nan)
        return out

    def evaluate(self, points: pd.DataFrame, params: dict | None = None, *, jac=False,
                 keys=None, progress=None) -> pd.DataFrame:
        """Model outputs at every row of ``points`` (SI: ``COLUMNS`` plus converged,
        periods, fast, failed, error) for the parameter values ``params``."""
        rows = []
        keys = list(range(len(points))) if keys is None else list(keys)
        for k, (_, r) in zip(keys, points.iterrows()):
            pt = self.point(r)
            try:
                p = self.rig.params(pt, params)
                avg, conv, periods, fast = self.evaluate_point(k, pt, p, jac=jac)
                out = self.row(pt, p, avg)
                out.update(converged=conv, periods=periods, fast=fast, failed=False, error="")
            except HydrospiceError as e:
                out = {c: np.nan for c in COLUMNS}
                out.update(converged=False, periods=0, fast=False, failed=True, error=str(e))
                self.cache.pop(k, None)
            rows.append(out)
            if progress:
                progress()
        return pd.DataFrame(rows, index=points.index)

    # ------------------------------------------------------------------ one revolution
    def channel_sources(self, row) -> dict:
        """Series channel -> (model name, sign, is a quadrature, SI unit) of the quantity at
        the point's quadrant: ``M`` (the torque, instantaneous: the spec's ripple torque if it
        names one), ``Q_HP``/``Q_LP``/``p_HP``/``p_LP`` and, by the ports the spec's
        ``meters`` name, ``Q_A``/``Q_B``/``p_A``/``p_B``."""
        r = self.rig
        _, swap, s_q, s_m = r.quadrant(self.point(row))
        o = r.outputs
        tq = r.ripple.get("torque") or o["torque"]
        out = {"M": (tq[0], tq[1] * s_m, tq[2], tq[3])}
        hi, lo = ("Q_low", "Q_high") if swap else ("Q_high", "Q_low")
        for ch, role, sg in (("Q_HP", hi, s_q), ("Q_LP", lo, s_q),
                             ("p_HP", "p_low_port" if swap else "p_high_port", 1.0),
                             ("p_LP", "p_high_port" if swap else "p_low_port", 1.0)):
            if role in o:
                out[ch] = (o[role][0], o[role][1] * sg, o[role][2], o[role][3])
        meters = r.spec.map.get("meters") or {}
        for role, port in meters.items():
            if role in o and port in ("A", "B"):
                out[f"Q_{port}"] = (o[role][0], o[role][1] * s_q, o[role][2], o[role][3])
                pr = "p_high_port" if role == "Q_high" else "p_low_port"
                if role != "Q_drain" and pr in o:
                    out[f"p_{port}"] = o[pr]
        return out

    def shaft_angle(self) -> str:
        """The unit's shaft angle: the rotary port the unit exposes as ``shaft``."""
        ports = self.circuit.instance_ports.get(self.unit, {})
        name = f"{ports.get('shaft', '')}.phi"
        if name not in self.model.value_names:
            raise HydrospiceError("time series: the rig's unit exposes no shaft port with an "
                                  "angle (ports: shaft)")
        return name

    def revolution(self, key, row, channels, n=360) -> tuple[np.ndarray, dict]:
        """One revolution from point ``key``'s periodic state (after :meth:`evaluate`): the
        shaft angle (deg, modulo 360) and the channels' instantaneous values (SI; volume
        flows), ``n`` samples."""
        st = self.cache.get(key)
        if st is None or st.traj is None:
            raise HydrospiceError(f"time series: no periodic state of point {key!r} (evaluate "
                                  "the rig at the points first: compare)")
        src = self.channel_sources(row)
        missing = [c for c in channels if c not in src]
        if missing:
            raise HydrospiceError(f"time series: the rig's spec gives no output for "
                                  f"{', '.join(missing)}")
        if getattr(self, "_rev", None) is None or self._rev.n != n:
            pp = self.rig.periodic
            self._rev = PeriodicRunner(self.model, n_per_period=n, settings={
                "rtol": pp["rtol"], "atol": pp["atol"], "jit": False})
        m = self.model
        pt = self.point(row)
        t, X, Z, _, V = self._rev.one_period(st.t_end, 60.0 / abs(pt.n), np.asarray(st.xs),
                                             np.asarray(st.zs), st.p)
        inst = self._instantaneous([src[c][0] for c in channels])
        Y = np.array(inst(t, X, Z, np.repeat(st.p[:, None], len(t), 1)))
        rho = self.rig.value(self.rig.rho_name, st.p) if self.rig.rho_name in \
            self.rig.names else 1.0
        out = {}
        for i, c in enumerate(channels):
            name, sign, _, unit = src[c]
            y = sign * Y[i]
            out[c] = y / rho if unit == "kg/s" else y
        ang = np.degrees(V[m.value_names.index(self.shaft_angle())]) % 360.0
        return ang, out

    def _instantaneous(self, names):
        """A function (t, X, Z, P) -> the instantaneous values of outputs or quadratures
        (their integrands) on a grid."""
        m = self.model
        v = m.values_fn(m.t, m.xs, m.zs, m.p)
        rows = [m.quad[m.quad_names.index(n)] if n in m.quad_names else
                v[m.value_names.index(n)] for n in names]
        return ca.Function("inst", [m.t, m.xs, m.zs, m.p], [ca.vertcat(*rows)]).map(
            self._rev.n + 1)

    # ------------------------------------------------------------------ warm starts
    def _names(self):
        """Per state and per algebraic unknown: the set of variable names it stands for
        (its own and those of its aliases, coefficient +1)."""
        st = self.model.structure
        tab = st.table
        al = {}
        for v, (c, r, k) in (st.alias or {}).items():
            if r is not None and c == 1 and k == 0:
                al.setdefault(r, set()).add(tab.vars[v].name)

        def names(v):
            return frozenset({tab.vars[v].name} | al.get(v, set()))
        return [names(v) for v in self.model.x], [names(v) for v in self.model.z]

    def warm_from(self, other: "RigEvaluator"):
        """Start every point from another evaluator's states, matched by variable name (a
        model with a component added: its own states start at their start values)."""
        (mx, mz), (ox, oz) = self._names(), other._names()

        def match(mine, theirs):
            idx = []
            for a in mine:
                hits = [j for j, b in enumerate(theirs) if a & b]
                idx.append(hits[0] if len(hits) == 1 else -1)
            return np.array(idx, int)
        xi, zi = match(mx, ox), match(mz, oz)
        m, o = self.model, other.model
        p0 = m.param_values               # this model's own states start at their starts
        x0 = np.array(m.x0(p0)).ravel()
        z0 = np.array(m.z0(p0)).ravel() if not m.is_ode else np.zeros(0)
        for key, st in other.cache.items():
            xs = np.where(xi >= 0, np.asarray(st.xs)[np.maximum(xi, 0)] *
                          o.x_nom[np.maximum(xi, 0)] / m.x_nom, x0) if len(xi) else x0
            zs = np.where(zi >= 0, np.asarray(st.zs)[np.maximum(zi, 0)] *
                          o.z_nom[np.maximum(zi, 0)] / m.z_nom, z0) if len(zi) else z0
            self.cache[key] = _State(xs, zs, st.t_end, (xs, zs, st.t_end), st.periods,
                                     np.full(len(p0), np.nan), None, {})
