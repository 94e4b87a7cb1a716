"""A rig netlist and its map spec as a function (operating point, parameter vector) ->
efficiencies, by periodic steady state.

The operating point -> model parameters mapping, the outputs and the geometric displacement
come from the map spec (``hydrospice.analysis.maps``: ``speed``, ``p_high``, ``p_low``,
``displacement``, ``follow``, ``outputs: {Q_high, torque, p_high_port, p_low_port, Q_drain}``,
``V_g``, ``rho``), so a calibration runs on any rig a map runs on. This module adds what a
calibration needs on top:

* measured points (``measurements.Point``) -> parameter vectors: the map's point (n, dp,
  V_frac) and, when the row gives the port pressures and the map has a ``p_low``
  parameter, the measured low pressure;
* **evaluations from a fixed reference state**: each point has a periodic state computed
  once (at the rig's own values clipped into the bounds: ``levels.theta_reference``); an evaluation integrates ``settle_periods`` periods
  from it and keeps the next one. The result is a function of (point, parameters) alone -
  not of the evaluation order, the worker, or a previous candidate - so runs are
  reproducible and resumable whatever the parallel schedule;
* the last period's trajectory (t, X, Z) is returned, so outputs can be re-evaluated on it
  (``analysis.fastpath.OutputEvaluator``) for parameters that change no state.

Efficiencies: ``hydrospice.library.bentaxis.efficiency`` (eta_v from Q_high, the speed and
V_g; eta_hm from the torque, dp at the unit's ports and V_g).
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import pickle
import signal
import tempfile
import time as _time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from hydrospice.analysis.fastpath import AlgebraicSolver, OutputEvaluator, classify
from hydrospice.analysis.periodic import cycle_change
from hydrospice.analysis.rig import Rig
from hydrospice.analysis.rigspec import MapSpec
from hydrospice.analysis.rigspec import Point as MapPoint
from hydrospice.ports.errors import HydrospiceError, SolverError
from hydrospice.ports.units import parse_quantity
from hydrospice.solver.interval import Dae, IntervalIntegrator

from .problem import RigSpec
from .temperature import Temperature

__all__ = ["CalRig", "Traj", "simulate_task", "worker_rig"]


@dataclass
class Traj:
    """One evaluation: the last period of a periodic solution."""
    t: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    qavg: dict                      # quadrature name -> cycle mean
    periods: int
    change: float                   # max relative change of the cycle means, last 2 periods
    converged: bool
    xs_end: np.ndarray
    zs_end: np.ndarray
    t_end: float
    wall: float
    error: str | None = None
    p: np.ndarray | None = None     # the parameter vector simulated
    z_ok: bool = True               # Z holds z(t) on the grid (False: the ODE was integrated
    #                                 alone and z(t) is solved when an output needs it)
    solver: str = ""                # idas | cvodes | ode alone | ode alone + newton (...)

    @classmethod
    def failed(cls, msg, wall=0.0):
        e = np.zeros((0, 0))
        return cls(e, e, e, {}, 0, float("inf"), False, np.zeros(0), np.zeros(0), 0.0, wall,
                   msg)


@dataclass
class Operating:
    """A measured point on the rig: the map point and its parameter vector (no free
    parameters yet)."""
    index: int
    point: object                   # measurements.Point
    map_point: object               # analysis.maps.Point
    p: np.ndarray
    T: float
    w: float
    V_g: float
    notes: list = field(default_factory=list)


class _Sim:
    """Periodic evaluations of a DAE (``self.dae``: the assembled model's or, in a worker,
    the deserialized one) - shared by the full rig and the worker's copy.

    ``self.ode_alone``: the ODE and the quadratures in use see no algebraic unknown (the
    hydro-mechanical unit: the fluid never sees the mechanical equilibrium). An evaluation
    then integrates the states alone (the interval integrator's ``ode_alone`` reduction:
    CVODES, the used quadratures only) and leaves z(t) unsolved (``Traj.z_ok`` False);
    :meth:`solve_z` solves it on the stored grid when an output needs it (the fast path's
    ``AlgebraicSolver``). References and confirmations (``full=True``) integrate the whole
    DAE (IDAS)."""

    ode_alone = False
    _dae = _integ = _ode_integ = _alg = None

    @property
    def dae(self) -> Dae:
        if self._dae is None:
            self._dae = Dae.of(self.model)
        return self._dae

    def integrator(self, full=True) -> IntervalIntegrator:
        """A period's integrator: the whole DAE, or the states alone (``ode_alone``)."""
        s = {"rtol": self.spec.rtol, "atol": self.spec.atol, "jit": self.spec.jit}
        if full or not self.ode_alone:
            if self._integ is None:
                self._integ = IntervalIntegrator(self.dae, s, self.tau[1:])
            return self._integ
        if self._ode_integ is None:
            self._ode_integ = IntervalIntegrator(self.dae, s, self.tau[1:],
                                                 ode_alone=list(self.quads))
        return self._ode_integ

    def alg_solver(self) -> AlgebraicSolver:
        if self._alg is None:
            self._alg = AlgebraicSolver(self.dae, jit=bool(self.spec.jit))
        return self._alg

    def _z_guess(self, p, zs0=None):
        """Algebraic start values: ``zs0``, else the model's guesses (the main process)."""
        if not self.dae.nz:
            return np.zeros(0)
        return np.asarray(zs0, float) if zs0 is not None else np.array(self.model.z0(p)).ravel()

    def _period(self, t_a, T, xs, zs, p, full=True):
        integ = self.integrator(full)
        Xr, Zr, Qr = integ.run(t_a, t_a + T, xs, zs, p)
        X = np.hstack([xs[:, None], Xr])
        # at the start: the algebraic values the integration started from (consistent with
        # xs), not the first output's
        Z = np.hstack([integ.z_start[:, None], Zr]) if Zr.size else np.zeros((0, self.n + 1))
        names = integ.dae.quad_names
        qend = {q: float(Qr[names.index(q), -1]) for q in self.quads} if Qr.size else {}
        return t_a + self.tau * T, X, Z, qend

    def _means(self, t, X, Z, qend, p, T, z_ok=True):
        q = {name: qend[name] / T for name in self.quads}
        vals = [v for v in self.values if z_ok or not self.values_z.get(v, True)]
        if not vals:
            return q, {}
        V = self.out.means(t, X, Z if z_ok else np.zeros((self.dae.nz, len(t))),
                           p[:, None])[:, 0]
        return q, {n: float(V[self.values.index(n)]) for n in vals}

    def solve_z(self, traj: Traj, guess) -> bool:
        """z(t) of an ODE-alone trajectory on its grid (Newton from ``guess``: the point's
        reference period, same phase); True when every grid point converged."""
        if traj.z_ok:
            return True
        Z = self.alg_solver().solve(traj.t, traj.X, np.asarray(guess, float), traj.p[:, None])
        if not np.all(np.isfinite(Z)):
            return False
        traj.Z = Z
        traj.z_ok = True
        return True

    def simulate(self, p, T, xs0, zs0=None, t0=0.0, settle=None, converge=False,
                 tol=None, max_periods=None, full=None, scales=None) -> Traj:
        """``settle`` periods then one kept (``converge``: until the cycle means change by
        less than ``tol`` between two periods, at most ``max_periods``). ``full`` (default:
        ``converge``): integrate the whole DAE even when the ODE could go alone. When IDAS
        fails on a model whose ODE can go alone, the run is repeated with the ODE alone
        (CVODES) and z(t) solved by Newton along the kept period (continuation from the
        start's z) - the same DAE solution by another route (``Traj.solver``)."""
        tic = _time.perf_counter()
        full = bool(converge) if full is None else bool(full)
        alone = self.ode_alone and not full
        try:
            tr = self._simulate(p, T, xs0, zs0, t0, settle, converge, tol, max_periods, alone,
                                scales)
            if alone and converge and tr.error is None:
                # a reference state: z(t) along the kept period too (Newton's start later)
                if not self._mechanics_after(tr, zs0, "ode alone + newton"):
                    raise SolverError("the algebraic unknowns did not converge along the "
                                      "period (ODE alone)")
        except SolverError as exc:
            if alone or not self.ode_alone:
                return Traj.failed(str(exc), _time.perf_counter() - tic)
            try:
                tr = self._simulate(p, T, xs0, zs0, t0, settle, converge, tol, max_periods,
                                    True)
            except SolverError as exc2:
                return Traj.failed(f"{exc}; ODE alone: {exc2}", _time.perf_counter() - tic)
            how = f"ode alone + newton (IDAS: {str(exc).splitlines()[-1][-120:]})"
            if tr.error is None and not self._mechanics_after(tr, zs0, how):
                return Traj.failed(f"{exc}; ODE alone: the algebraic unknowns did not "
                                   "converge along the period", _time.perf_counter() - tic)
        tr.wall = _time.perf_counter() - tic
        return tr

    def _mechanics_after(self, tr: Traj, zs0, how) -> bool:
        """z(t) of an ODE-alone trajectory along its period (Newton continuation from the
        start's z: the mechanics after the fluid); False when it does not converge."""
        Z = self.alg_solver().solve_path(tr.t, tr.X, self._z_guess(tr.p, zs0), tr.p)
        if not np.all(np.isfinite(Z)):
            return False
        tr.Z, tr.z_ok = Z, True
        tr.zs_end = Z[:, -1].copy()
        tr.solver = how
        return True

    def _simulate(self, p, T, xs0, zs0, t0, settle, converge, tol, max_periods, alone,
                  scales=None):
        """See :meth:`simulate`; the convergence test is the periodic runner's
        (``analysis.periodic.cycle_change``, ``scales``: the absolute floors)."""
        tic = _time.perf_counter()
        nz = self.dae.nz
        p = np.asarray(p, float)
        xs = np.asarray(xs0, float)
        zs = self._z_guess(p, zs0)
        settle = self.spec.settle_periods if settle is None else int(settle)
        tol = self.spec.tol if tol is None else float(tol)
        max_periods = self.spec.max_periods if max_periods is None else int(max_periods)
        t_a = float(t0)
        prev = None
        change = float("inf")
        k = 0
        while True:
            k += 1
            t, X, Z, qend = self._period(t_a, T, xs, zs, p, full=not alone)
            xs, zs = X[:, -1], (Z[:, -1] if Z.size else zs)
            t_a += T
            if converge or (settle >= 1 and k >= settle):
                q, v = self._means(t, X, Z, qend, p, T, z_ok=not alone)
                cur = {**q, **v}
                if prev is not None:
                    change = cycle_change(cur, prev, scales)
                prev = cur
            if converge:
                if k >= 2 and change < tol:
                    break
                if k >= max_periods:
                    break
            elif k >= settle + 1:
                break
        if not np.all(np.isfinite(X)):
            return Traj.failed("non-finite states", _time.perf_counter() - tic)
        qavg = {name: qend[name] / T for name in self.quads}
        if alone:
            return Traj(t, X, np.zeros((nz, 0)), qavg, k, change,
                        bool(change < tol) if math.isfinite(change) else None, xs.copy(),
                        np.asarray(zs).copy(), t_a, _time.perf_counter() - tic, None, p.copy(),
                        z_ok=False, solver="ode alone")
        if nz and self._polish:
            # the algebraic unknowns at the kept grid, polished by Newton (states fixed): the
            # same solve the fast path makes for new algebraic parameters
            Zp = self.alg_solver().solve(t, X, Z, p[:, None])
            if np.all(np.isfinite(Zp)):
                Z = Zp
        ok = bool(change < tol) if math.isfinite(change) or k > 1 else None   # None: unchecked
        return Traj(t, X, Z, qavg, k, change, ok, xs.copy(),
                    np.asarray(zs).copy(), t_a, _time.perf_counter() - tic, None, p.copy(),
                    solver="idas" if nz else "cvodes")


class CalRig(_Sim):
    """The rig of a calibration problem, built from its :class:`problem.RigSpec`."""

    def __init__(self, spec, maprig=None):
        self.spec = spec
        self.map = maprig if maprig is not None else Rig(MapSpec.from_payload(spec.map_payload))
        m = self.model = self.map.model
        self.mode = self.map.mode
        self.n = int(spec.n_per_period)
        self.tau = np.linspace(0.0, 1.0, self.n + 1)
        self._integ = None
        # fixed parameters (problem's fixed:), SI
        self.fixed = {}
        for k, v in (spec.fixed or {}).items():
            i = m.param_index(k)
            self.fixed[i] = parse_quantity(v, m.structure.table.params[i].unit)
        # outputs: roles of the map spec
        outs = self.map.outputs
        for r in ("Q_high", "torque"):
            if r not in outs:
                raise HydrospiceError(f"the map spec has no output {r}")
        self.roles = {r: outs[r] for r in ("Q_high", "Q_low", "torque", "p_high_port",
                                            "p_low_port", "Q_drain") if r in outs}
        self.quads = sorted({v[0] for v in self.roles.values() if v[2]})
        self.values = sorted({v[0] for v in self.roles.values() if not v[2]})
        self.out = OutputEvaluator(m, self.values, self.n + 1)
        self.rho_i = m.param_index(self.map.rho_name) if self.map.rho_name in m.param_names \
            else None
        self.speed_i = [m.param_index(n) for n in self.map.speed]
        self._structure = None
        self._alg = None
        st = self.structure()
        self._polish = bool(len(m.z)) and bool(st.algebraic.any())
        self.values_z = dict(st.value_z or {})
        mode = getattr(spec, "ode_alone", "auto")
        if mode in (True, "true", "on") and not st.ode_alone:
            raise HydrospiceError("rig.periodic.ode_alone: true, but the model's ODE or a "
                                  "quadrature in use depends on algebraic unknowns")
        self.ode_alone = bool(st.ode_alone) and mode not in (False, "false", "off")
        self.temperature = Temperature(getattr(spec, "temperature", None) or {}, m,
                                        self.map.speed)
        self._ref = None
        self._payload = None

    # ------------------------------------------------------------------ structure
    def structure(self):
        if self._structure is None:
            self._structure = classify(self.model, self.quads, self.values)
        return self._structure

    def eta_deps(self):
        """Parameters (bool masks) that can change eta_v and eta_hm: state parameters plus
        those in the outputs each efficiency uses (also the operating ones)."""
        st = self.structure()
        n = len(st.names)

        def deps(role):
            name, _, q, _ = self.roles[role]
            return (st.quad_deps if q else st.value_deps)[name]

        ev = st.state | deps("Q_high")
        ehm = st.state | deps("torque")
        for r in ("p_high_port", "p_low_port"):
            if r in self.roles:
                ehm = ehm | deps(r)
        # parameters of decoupled algebraic blocks act through the unknowns they set
        if st.algebraic.any():
            if self._role_sees_decoupled_z("Q_high"):
                ev = ev | st.algebraic
            if any(self._role_sees_decoupled_z(r) for r in ("torque", "p_high_port",
                                                              "p_low_port") if r in self.roles):
                ehm = ehm | st.algebraic
        if self.rho_i is not None:
            ev = ev.copy()
            ev[self.rho_i] = True
        return ev, ehm, np.zeros(n, bool) | st.state

    def _role_sees_decoupled_z(self, role):
        name, _, q, _ = self.roles[role]
        m = self.model
        if q:
            return False            # a quadrature never sees a decoupled unknown (by definition)
        V = m.values_fn(m.t, m.xs, m.zs, m.p)[m.value_names.index(name)]
        cols = np.asarray(ca.jacobian_sparsity(V, m.zs).get_col(), int)
        return bool(self.structure().decoupled_z[cols].any()) if cols.size else False

    def cache_mask(self):
        """Parameters that make a trajectory: state ones and those in the quadratures used."""
        st = self.structure()
        mask = st.state.copy()
        for q in self.quads:
            mask |= st.quad_deps[q]
        return mask

    # ------------------------------------------------------------------ points
    def operating(self, index, pt) -> Operating:
        """Parameter vector of a measured point (no free parameters set yet): the rig's
        point (``analysis.rig.Rig.params``: speed, pressures with the measured low pressure,
        displacement, in the point's quadrant), then the problem's fixed parameters and the
        measured temperature."""
        if self.map.disp is None and abs(pt.V_frac - 1.0) > 1e-9:
            raise HydrospiceError(f"{pt.file}:{pt.line}: V_frac {pt.V_frac:g} but the rig has "
                                  "a fixed displacement (no displacement: in its map spec)")
        sign = self.map.direction(pt.mode, pt.high_port) if pt.high_port in ("A", "B") \
            else (-1.0 if pt.w < 0 else 1.0)
        mp = MapPoint(sign * abs(pt.n_rpm), pt.dp / 1e5, pt.V_frac, (), pt.mode, pt.p_low)
        p = np.array(self.map.params(mp), float)
        for i, v in self.fixed.items():
            p[i] = v
        notes = self.temperature.apply(p, pt)
        T = float(self.map.period(mp))
        w = abs(float(self.map.axes(mp)["speed"]))
        V_g = float(self.map.V_g(p, mp))
        return Operating(index, pt, mp, p, T, w, V_g, notes)

    def scales(self, op: Operating, p) -> dict:
        """The absolute floors of the convergence test at a point (``Rig.scales``), for the
        outputs this rig averages."""
        s = self.map.scales(op.map_point, p)
        return {n: s[n] for n in self.quads + self.values if n in s}

    # ------------------------------------------------------------------ simulation
    # ------------------------------------------------------------------ efficiencies
    def roles_for(self, need):
        """Output roles the efficiencies in ``need`` are computed from."""
        roles = set()
        if "eta_v" in need:      # Q_low: the high-pressure flow of the other quadrant
            roles |= {"Q_high", "Q_low", "Q_drain"}
        if "eta_hm" in need:
            roles |= {"torque", "p_high_port", "p_low_port"}
        return [r for r in roles if r in self.roles]

    def efficiencies(self, op: Operating, traj: Traj, P, need=("eta_v", "eta_hm"),
                     z_guess=None) -> list[dict]:
        """eta_v, eta_hm (and the means they come from) for each column of P (parameter
        vectors that share the trajectory's state parameters). ``need``: the efficiencies
        wanted (the others are NaN, their outputs not evaluated); ``z_guess``: where Newton
        starts when an ODE-alone trajectory's z(t) is needed (the reference period)."""
        P = np.asarray(P, float)
        if P.ndim == 1:
            P = P[:, None]
        need = set(need or ("eta_v", "eta_hm"))
        if traj.error is not None:
            return [{"eta_v": float("nan"), "eta_hm": float("nan"), "error": traj.error}
                    for _ in range(P.shape[1])]
        roles = self.roles_for(need)
        vals = sorted({self.roles[r][0] for r in roles if not self.roles[r][2]})
        need_z = bool(len(self.model.z)) and any(self.values_z.get(v, True) for v in vals)
        if need_z and not traj.z_ok:
            if z_guess is None or not self.solve_z(traj, z_guess):
                msg = "algebraic unknowns not solved on the stored trajectory (Newton)"
                return [{"eta_v": float("nan"), "eta_hm": float("nan"), "error": msg}
                        for _ in range(P.shape[1])]
        ZZ = None
        st = self.structure()
        if need_z and st.algebraic.any() and traj.p is not None:
            changed = np.any(P[st.algebraic, :] != traj.p[st.algebraic, None], axis=0)
            if changed.any():       # re-solve the decoupled algebraic blocks (fast path)
                g = len(traj.t)
                ZZ = np.tile(traj.Z, (1, P.shape[1]))
                idx = np.nonzero(changed)[0]
                Zs = self.alg_solver().solve(traj.t, traj.X, traj.Z, P[:, idx])
                for a, c in enumerate(idx):
                    ZZ[:, c * g:(c + 1) * g] = Zs[:, a * g:(a + 1) * g]
        Zt = traj.Z if traj.z_ok else np.zeros((len(self.model.z), len(traj.t)))
        if vals:
            Vsel = self.out.means(traj.t, traj.X, Zt, P, ZZ, rows=[self.values.index(v)
                                                                   for v in vals])
            V = np.full((len(self.values), P.shape[1]), np.nan)
            for a, v in enumerate(vals):
                V[self.values.index(v)] = Vsel[a]
        else:
            V = np.full((len(self.values), P.shape[1]), np.nan)
        vi = {n: i for i, n in enumerate(self.values)}
        out = []
        for c in range(P.shape[1]):
            p = P[:, c]
            avg = {}
            for role in roles:
                name, _, q, _ = self.roles[role]
                avg[name] = traj.qavg[name] if q else float(V[vi[name], c])
            si = self.map.evaluate_si(op.map_point, p, avg)   # the one definition
            r = {"eta_v": float(si["eta_v"]) if "eta_v" in need else float("nan"),
                 "eta_hm": float(si["eta_hm"]) if "eta_hm" in need else float("nan"),
                 "Q_high": si["Q_high"], "torque": si["torque"], "dp": si["dp"],
                 "converged": traj.converged, "change": traj.change, "error": None}
            if "Q_drain" in self.roles:
                r["eta_v_drain"] = float(si.get("eta_v_drain", float("nan")))
            out.append(r)
        return out

    # ------------------------------------------------------------------ for workers
    def payload(self) -> dict:
        """The assembled model as serialized CasADi functions (what a worker integrates):
        every process then integrates exactly this DAE, whatever its own build would give,
        and a worker needs neither the netlist nor a build."""
        if self._payload is None:
            m = self.model
            F = ca.Function("cal_dae", [m.t, m.xs, m.zs, m.p], [m.ode, m.alg, m.quad])
            settings = {k: v for k, v in asdict(self.spec).items()
                        if k not in ("map_payload", "fixed")}
            d = {"dae": F.serialize(), "out": self.out.fn.serialize(), "nx": len(m.x),
                 "nz": len(m.z), "np": len(m.param_names), "quad_names": list(m.quad_names),
                 "quads": list(self.quads), "values": list(self.values),
                 "polish": self._polish, "settings": settings,
                 "ode_alone": bool(self.ode_alone), "values_z": dict(self.values_z),
                 "name": m.flat.circuit.name}
            key = hashlib.sha1(json.dumps({k: v for k, v in d.items()}, sort_keys=True,
                                          default=str).encode()).hexdigest()[:20]
            d["key"] = key
            self._payload = d
        return self._payload

    @property
    def ref(self):
        """What a task names its rig by: the payload's key, a file holding the payload (for
        workers on this machine), and the spec (last resort: build from the netlist)."""
        if self._ref is None:
            d = self.payload()
            path = Path(tempfile.gettempdir()) / f"hydrospice-calrig-{d['key']}.pkl"
            if not path.exists():
                tmp = path.with_name(path.name + f".{os.getpid()}.part")
                tmp.write_bytes(pickle.dumps(d, protocol=pickle.HIGHEST_PROTOCOL))
                os.replace(tmp, path)
            self._ref = RigRef(d["key"], str(path), self.spec)
            _RIGS[d["key"]] = self
        return self._ref


@dataclass(frozen=True)
class RigRef:
    key: str
    path: str
    spec: object


class WorkerRig(_Sim):
    """A worker's copy of the rig: the main process's serialized functions, no netlist
    (``model`` is the deserialized DAE itself, a ``solver.interval.Dae``)."""

    def __init__(self, d: dict):
        self.spec = RigSpec(map_payload={}, **dict(d["settings"]))
        self._dae = self.model = Dae.from_function(ca.Function.deserialize(d["dae"]), d["nx"],
                                                   d["nz"], d["np"], d["quad_names"], d["name"])
        self.n = int(self.spec.n_per_period)
        self.tau = np.linspace(0.0, 1.0, self.n + 1)
        self.quads, self.values = d["quads"], d["values"]
        self.out = OutputEvaluator.from_function(ca.Function.deserialize(d["out"]),
                                                 self.values, self.n + 1)
        self._polish = d["polish"]
        self.ode_alone = bool(d.get("ode_alone", False))
        self.values_z = dict(d.get("values_z", {}))


# ====================================================================== workers
_RIGS: dict = {}


def worker_rig(ref) -> _Sim:
    """The rig a task names (a :class:`RigRef`), in this process: registered (the main
    process, an initializer), else loaded from the payload file, else (no file) built from
    the spec's netlist - the last is exact only when the build is deterministic."""
    if not isinstance(ref, RigRef):              # a RigSpec (older callers)
        k = "spec-" + ref.key()
        r = _RIGS.get(k)
        if r is None:
            r = _RIGS[k] = CalRig(ref)
        return r
    r = _RIGS.get(ref.key)
    if r is None:
        try:
            d = pickle.loads(Path(ref.path).read_bytes())
            r = WorkerRig(d)
        except OSError:
            r = CalRig(ref.spec)
        _RIGS[ref.key] = r
    return r


def register_rig(rig: CalRig):
    """Let in-process tasks use an already built rig."""
    _RIGS[rig.ref.key] = rig
    _RIGS["spec-" + rig.spec.key()] = rig


def init_worker(ref, payload=None):
    """Process-pool / Dask worker initializer: take the rig (the payload when given); Ctrl-C
    is the parent's."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):
        pass
    if payload is not None and isinstance(ref, RigRef) and ref.key not in _RIGS:
        _RIGS[ref.key] = WorkerRig(payload)
    r = worker_rig(ref)
    r.integrator()
    if r.ode_alone:
        r.integrator(full=False)


def simulate_task(ref, p, T, xs0, zs0, t0, converge=False, full=None, scales=None):
    """The task sent to a worker: one point, one parameter vector (``converge``: to
    periodic convergence, with the absolute floors ``scales``; ``full``: see
    ``_Sim.simulate``)."""
    rig = worker_rig(ref)
    if converge:
        return rig.simulate(p, T, xs0, zs0, t0, converge=True, tol=rig.spec.reference_tol,
                            full=full, scales=scales)
    return rig.simulate(p, T, xs0, zs0, t0, full=full)


def cold_start(rig: CalRig, p):
    m = rig.model
    xs = np.array(m.x0(p)).ravel()
    zs = np.array(m.z0(p)).ravel() if len(m.z) else np.zeros(0)
    return xs, zs


def period_of(w):
    return 2 * math.pi / abs(w)
