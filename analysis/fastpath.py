"""The fast paths: which parameters can change the state trajectories at all, outputs
re-evaluated on a stored trajectory, and the fluid integrated alone with the mechanics solved
afterwards - one module, used by the calibration and the analyses alike.

* :func:`classify` - each parameter is a *state* parameter (it changes x(t)), *algebraic*
  (it only enters a decoupled algebraic block: a Newton re-solve of z(t) on the stored grid
  is enough) or *output-only* (the outputs are re-evaluated, nothing solved); whether the
  ODE can go alone (``ParameterStructure.ode_alone``);
* :class:`OutputEvaluator` - the outputs' cycle means on a stored trajectory, for many
  parameter vectors in one vectorised call;
* :class:`AlgebraicSolver` - z(t) on a stored grid (states fixed): the re-solve of the
  decoupled blocks, and the mechanics after an ODE-alone integration
  (``solver.interval.IntervalIntegrator(..., ode_alone=quadratures)``).

A parameter whose column of the Jacobian d(ode, alg, x0, z0, events)/dp is structurally zero
cannot change the states x(t) or the algebraic unknowns z(t) (CasADi SX sparsity, exact: it
is computed on the expression graph of the assembled model, not sampled). For such an
*output-only* parameter - the friction coefficients of a rig whose speed is prescribed by
the dynamometer - a new value needs no new integration: the outputs are re-evaluated on the
stored periodic trajectory (``Model.values_fn``, vectorised over the stored time grid with
``Function.map``). The integration for a parameter vector that differs from a stored one
only in output-only parameters would be bit for bit the same (the integrator never sees
them), so the fast path gives exactly the full simulation's numbers.

A quadrature (``m.integral``) is integrated by the solver, not re-evaluated: a parameter that
enters a quadrature used by the calibration counts as *state-like* here (it is part of the
trajectory cache key).

Index-1 DAE (IDAS): the algebraic equations are split into blocks (connected components of
the bipartite graph equations - algebraic unknowns). A block whose unknowns reach the ODE,
the event functions or a quadrature in use is *coupled*: its parameters are state
parameters. The other blocks are *decoupled* - a mechanical equilibrium solved implicitly
(Coulomb friction of the pistons) that the fluid states never see. Their parameters are
*algebraic*: a new value needs no integration either, only a Newton re-solve of the
algebraic unknowns at the stored time points (states fixed, started from the stored
values; ``Traj``), then the outputs. On the hydro-mechanical SH7V55 rig the whole
mechanics is decoupled: f_pi_cb, f_pi_sh are algebraic, C_d, f_roll output-only. For a DAE
the fast path equals a full re-simulation to the integrator's tolerance (IDAS's Newton
iterations see every unknown, so the stored x(t) is the one of the old parameters to
within rtol), for an ODE bit for bit.
"""
from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hydrospice.solver.interval import Z_TOL, AlgebraicNewton, Dae
from hydrospice.solver.sundials import in_temp_dir


@dataclass
class ParameterStructure:
    names: list
    state: np.ndarray                 # bool per parameter: changes x(t) (or coupled z(t))
    quad_deps: dict                   # quadrature name -> bool mask of parameters
    value_deps: dict                  # value name -> bool mask
    algebraic: np.ndarray = None      # bool: only in decoupled algebraic blocks (re-solve)
    decoupled_z: np.ndarray = None    # bool per algebraic unknown: in a decoupled block
    feed_z: np.ndarray = None         # bool per algebraic unknown: seen by the ODE, the events
    #                                   or a quadrature in use
    value_z: dict = None              # value name -> True when it depends on an algebraic unknown

    @property
    def ode_alone(self) -> bool:
        """The ODE, the events and the quadratures in use see no algebraic unknown: the
        states can be integrated alone (CVODES) and z(t) solved afterwards, where needed."""
        return self.feed_z is not None and len(self.feed_z) > 0 and not self.feed_z.any()

    @property
    def decoupled_alg(self) -> list:
        return [n for n, a in zip(self.names, self.algebraic) if a]

    def output_only(self) -> list:
        return [n for n, s, a in zip(self.names, self.state, self.algebraic) if not s and not a]

    def kind(self, i) -> str:
        return "state" if self.state[i] else ("algebraic" if self.algebraic[i] else
                                              "output-only")

    def describe(self, names) -> dict:
        """{name: 'state' | 'algebraic' | 'output-only'} for the given parameter names."""
        idx = {n: i for i, n in enumerate(self.names)}
        return {n: self.kind(idx[n]) for n in names}


def _cols(expr, p, n):
    mask = np.zeros(n, bool)
    if expr.numel() == 0:
        return mask
    sp = ca.jacobian_sparsity(expr, p)
    mask[np.unique(np.asarray(sp.get_col(), int))] = True
    return mask


def classify(model, quads=(), values=()) -> ParameterStructure:
    """Which parameters change the trajectories; which enter the given quadratures and
    values (names)."""
    m = model
    n = len(m.param_names)
    nz = len(m.z)
    parts = [m.ode]
    if len(m.x):
        parts.append(m.x0(m.p))
    if m.event_fn is not None:
        parts.append(m.event_fn(m.t, m.xs, m.zs, m.p))
    parts = [ca.vec(ca.SX(e)) for e in parts if e.numel()]
    feed_expr = ca.vertcat(*parts) if parts else ca.SX(0, 1)
    state = _cols(feed_expr, m.p, n) if parts else np.zeros(n, bool)
    qd = {}
    for q in quads:
        i = m.quad_names.index(q)
        qd[q] = _cols(m.quad[i], m.p, n)
    algebraic = np.zeros(n, bool)
    dec_z = np.zeros(nz, bool)
    feed = set()
    if nz:
        # algebraic unknowns that feed the states, the events or a quadrature in use
        used_q = [m.quad[m.quad_names.index(q)] for q in quads]
        for e in [feed_expr] + used_q:
            if e.numel():
                feed |= set(np.asarray(ca.jacobian_sparsity(e, m.zs).get_col(), int).tolist())
        Jz = ca.jacobian_sparsity(m.alg, m.zs)
        rows, cols = (np.asarray(v, int) for v in Jz.get_triplet())
        parent = list(range(nz))

        def find(a):
            while parent[a] != a:
                parent[a] = parent[parent[a]]
                a = parent[a]
            return a
        by_row: dict = {}
        for r, c in zip(rows, cols):
            by_row.setdefault(int(r), []).append(int(c))
        for cs in by_row.values():
            for c in cs[1:]:
                ra, rb = find(cs[0]), find(c)
                if ra != rb:
                    parent[ra] = rb
        coupled_roots = {find(c) for c in feed}
        dec_z = np.array([find(c) not in coupled_roots for c in range(nz)], bool)
        Jp = ca.jacobian_sparsity(m.alg, m.p)
        prow, pcol = (np.asarray(v, int) for v in Jp.get_triplet())
        row_dec = np.array([all(dec_z[c] for c in by_row.get(r, [])) if by_row.get(r)
                            else True for r in range(m.alg.numel())], bool)
        for r, c in zip(prow, pcol):
            if row_dec[r]:
                algebraic[c] = True
            else:
                state[c] = True
        algebraic &= ~state
    vd, vz = {}, {}
    if values:
        V = m.values_fn(m.t, m.xs, m.zs, m.p)
        for v in values:
            e = V[m.value_names.index(v)]
            vd[v] = _cols(e, m.p, n)
            vz[v] = bool(nz) and bool(_cols(e, m.zs, nz).any())
    feed_z = np.zeros(nz, bool)
    feed_z[sorted(feed)] = True
    return ParameterStructure(list(m.param_names), state, qd, vd, algebraic, dec_z, feed_z, vz)


class AlgebraicSolver:
    """Newton re-solve of the algebraic unknowns at stored time points, states fixed.

    A batched speed path first: CasADi's ``fast_newton`` (plain Newton on the exact sparse
    Jacobian, no line search; C-compiled with ``jit``), mapped over every (time point,
    parameter vector) column at once, stopping at a residual of ``abstol`` (absolute, in
    the equations' units) or a step of ``abstol_step`` - inside the solver layer's
    consistency tolerance ``Z_TOL``. A column it leaves non-finite or above ``Z_TOL`` is
    solved again by the solver layer's consistent-initialisation routine
    (``solver.interval.AlgebraicNewton``: Newton with line search, to round-off)."""

    def __init__(self, model, jit=False, abstol=1e-10, abstol_step=1e-13):
        d = Dae.of(model)
        self.newton = AlgebraicNewton(d, "rf_cal")
        g = self.g = self.newton.fun
        fast = ca.rootfinder("rf_cal_fast", "fast_newton", g, {
            "error_on_fail": False, "max_iter": 50, "abstol": float(abstol),
            "abstolStep": float(abstol_step)})
        # the solution and its residual in one call (compiled together with jit): the
        # check that fast_newton converged costs no second pass over the columns
        zz = ca.MX.sym("z", g.size1_in(0))
        pp = ca.MX.sym("q", g.size1_in(1))
        zsol = fast(zz, pp)
        both = ca.Function("rf_cal_both", [zz, pp], [zsol, g(zsol, pp)])
        self.fast = _compiled(both) if jit and shutil.which("gcc") else both
        self._maps = {}

    def _map(self, N):
        if N not in self._maps:
            self._maps[N] = self.fast.map(N, "serial")
        return self._maps[N]

    def solve_path(self, t, X, z0, p):
        """z(t) along a trajectory by continuation: each grid point from the previous one's
        solution (the first from ``z0``); NaN columns where Newton failed (nz, g)."""
        p = np.asarray(p, float)
        z = np.asarray(z0, float)
        out = np.full((len(z), len(t)), np.nan)
        for j in range(len(t)):
            zj = self.solve(t[j:j + 1], X[:, j:j + 1], z[:, None], p[:, None])[:, 0]
            if not np.all(np.isfinite(zj)):
                break
            out[:, j] = z = zj
        return out

    def solve(self, t, X, Z, P):
        """Z for each column of P (k parameter vectors): array (nz, g * k), blocks of g.
        ``Z``: the starting values (nz, g)."""
        P = np.atleast_2d(np.asarray(P, float))
        g = len(t)
        k = P.shape[1]
        N = g * k
        par = np.vstack([np.tile(X, (1, k)), np.repeat(P, g, axis=1), np.tile(t, k)[None, :]])
        Zg = np.tile(Z, (1, k))
        Zs, R = self._map(N)(Zg, par)
        Zs, R = np.array(Zs), np.abs(np.array(R))
        ok = np.all(np.isfinite(Zs), axis=0) & np.all(np.isfinite(R), axis=0)
        ok &= np.where(ok, R.max(axis=0, initial=0.0), np.inf) <= Z_TOL
        if not ok.all():
            bad = np.nonzero(~ok)[0]
            Zs[:, bad] = self.newton.columns(Zg[:, bad], par[:, bad], keep=False)
            ok = np.all(np.isfinite(Zs), axis=0)
        return np.where(ok[None, :], Zs, np.nan)


def _compiled(fast):
    """``fast`` (z, q) -> outputs, C-compiled (its own JIT: a rootfinder, not an
    integrator); ``fast`` itself without a working compiler."""
    zz = ca.MX.sym("z", fast.size1_in(0))
    pp = ca.MX.sym("q", fast.size1_in(1))
    try:
        with in_temp_dir():
            return ca.Function("rf_cal_jit", [zz, pp], fast(zz, pp), {
                "jit": True, "compiler": "shell",
                "jit_options": {"flags": ["-O2"], "verbose": False,
                                "directory": tempfile.gettempdir() + "/"}})
    except RuntimeError:            # pragma: no cover - no working compiler
        return fast


class OutputEvaluator:
    """The outputs a calibration needs (a few value rows of ``values_fn``), evaluated on a
    stored trajectory for one or many parameter vectors at once."""

    def __init__(self, model, names, n_grid, fn=None):
        self.names = list(names)
        if fn is None:
            m = model
            rows = [m.value_names.index(v) for v in self.names]
            V = m.values_fn(m.t, m.xs, m.zs, m.p)
            sel = ca.vertcat(*[V[r] for r in rows]) if rows else ca.SX(0, 1)
            fn = ca.Function("cal_outputs", [m.t, m.xs, m.zs, m.p], [sel])
        self.fn = fn                  # (t, xs, zs, p) -> the named outputs
        self.n_grid = int(n_grid)
        self._maps = {}
        self._sub = {}

    @classmethod
    def from_function(cls, fn, names, n_grid):
        """The evaluator of a (deserialized) output function (a worker's copy)."""
        return cls(None, names, n_grid, fn=fn)

    def _fn(self, rows):
        if rows is None or list(rows) == list(range(len(self.names))):
            return self.fn, None
        rows = tuple(int(r) for r in rows)
        if rows not in self._sub:
            f = self.fn
            args = [ca.SX.sym(f"a{i}", f.sparsity_in(i)) for i in range(f.n_in())]
            out = f(*args)
            self._sub[rows] = ca.Function("cal_outputs_sel", args,
                                          [ca.vertcat(*[out[r] for r in rows])])
        return self._sub[rows], rows

    def _map(self, k, rows=None):
        fn, key = self._fn(rows)
        if (k, key) not in self._maps:
            self._maps[(k, key)] = fn.map(k)
        return self._maps[(k, key)]

    def means(self, t, X, Z, P, ZZ=None, rows=None):
        """Cycle means (trapezoidal rule over the stored period t[0]..t[-1]) of the outputs
        for each column of P (n_param x k): array (len(names), k) - or only the ``rows``
        (indices into ``names``), in that order. ``ZZ``: algebraic unknowns per column
        (nz, g * k) when they were re-solved."""
        P = np.atleast_2d(np.asarray(P, float))
        if P.shape[0] != self.fn.size1_in(3):
            P = P.T
        k = P.shape[1]
        g = len(t)
        n_out = len(self.names) if rows is None else len(rows)
        if not n_out:
            return np.zeros((0, k))
        tt = np.tile(t, k)
        XX = np.tile(X, (1, k))
        if ZZ is None:
            ZZ = np.tile(Z, (1, k)) if Z.size else np.zeros((self.fn.size1_in(2), g * k))
        PP = np.repeat(P, g, axis=1)
        V = np.array(self._map(g * k, rows)(tt, XX, ZZ, PP)).reshape(n_out, k, g)
        T = t[-1] - t[0]
        return np.trapezoid(V, t, axis=2) / T
