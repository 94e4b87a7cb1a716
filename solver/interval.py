"""Interval integration: the one compiled integrator, its restart policy, and the one
consistent-initialisation routine of the solver layer.

Problem
-------
The assembled model (``solver.assemble.Model``) is the semi-explicit index-1 DAE

    x' = f(t, x, z, p),    0 = g(t, x, z, p),    q' = h(t, x, z, p)

in scaled states x and algebraic unknowns z (both divided by their nominal values), with
quadratures q (``m.integral`` in components: delivered mass, energy). Everything above the
solver integrates it over intervals [t_a, t_b] from a given (x, z), usually many times: a
transient (one interval, its output grid: ``solver.integrate.Integrator``), the intervals
between events and the re-integrations of the root location (``solver.events``), the
segments of a run with a progress bar (``solver.run``), the periods of a periodic steady
state (``analysis.periodic``) and of a calibration (``calibration.rig``). All of them go
through :class:`IntervalIntegrator`.

Algorithm
---------
1. Time mapping (:func:`interval_dae`). With t = t_a + tau dt, dt = t_b - t_a, tau in
   [0, 1]: dx/dtau = dt f(t, x, z, p), 0 = g(t, x, z, p), dq/dtau = dt h(t, x, z, p); t_a
   and dt are two parameters after p. One compiled SUNDIALS integrator (outputs at a fixed
   tau grid) then serves every interval and every parameter vector: CVODES' BDF for an ODE,
   IDAS' for a DAE (Hindmarsh et al., "SUNDIALS: Suite of nonlinear and
   differential/algebraic equation solvers", ACM TOMS 31, 2005), with the exact sparse
   Jacobian from CasADi's AD. A single transient keeps absolute time (``t_grid``): its
   compiled code is the model's own DAE.
2. ODE alone (``ode_alone``: names of quadratures). When f and the chosen quadratures do
   not depend on z (the fluid of the hydro-mechanical unit never sees its mechanical
   equilibrium), the states are integrated alone by CVODES with those quadratures; z(t) is
   solved afterwards on the output grid where an output needs it (``analysis.fastpath``).
   The reduction is checked on the expression graph (:meth:`Dae.ode_alone`).
3. Consistent initialisation (:class:`AlgebraicNewton`): Newton's method on g(t, x, z, p) = 0
   in z at fixed t, x, p, with the exact sparse Jacobian (CasADi's ``newton`` rootfinder,
   with its line search). One tolerance policy (:data:`NEWTON`): iterate to round-off, i.e.
   stop when the residual is at most 1e-15 (in the equations' own units: kg/s, N, ...) or
   the Newton step at most 1e-15 (z is scaled to about 1: a few units in the last place),
   after at most 100 iterations; of the guess and Newton's result the one with the smaller
   residual is kept. The result is *consistent* when its residual is at most :data:`Z_TOL`
   (1e-8); above :data:`Z_FAIL` (1e-6) a solve that must succeed (a model without states,
   an initialisation) is an error. Before this module there were five copies with four
   stopping rules (residual / step / iterations): 1e-15 / 1e-15 / 100 for a transient's
   start and polish, 1e-14 / 1e-16 / 50 for the periodic runner, 1e-10 / 1e-12 / 100 for the
   initialisation, CasADi's defaults 1e-12 / 1e-12 / 1000 for models without states. The
   tightest residual and iteration limits are kept; of the step limits 1e-15, because
   1e-16 makes the polish 14 % slower (line-search halvings at round-off) and changes
   no result: the periodic means of 11 operating points of the SH7V55-like unit are
   identical to the last bit with either.
   The same routine, mapped over the grid, polishes the algebraic values at the output
   times (IDAS' interpolated z are outside its error test, see ``suppress_algebraic``).
4. Restart policy (:meth:`IntervalIntegrator.run`). Every start of an interval (the first,
   the next period, after an event, the next segment) (a) makes z consistent with
   (t_a, x, p) by step 3, then (b) starts IDAS from it with IDACalcIC (``calc_ic=True``, the
   default: transients, events, segments, the calibration's periods) or without it
   (``calc_ic=False``: the periodic runner). IDACalcIC also computes the state derivatives
   x'; without it CasADi starts IDAS with x' = 0 and the first steps find the slope
   (measured on the SH7V55-like unit, one revolution at rtol 1e-6: 1.6 % more steps, results
   5e-6 apart). The periodic runner starts without it because its line search failed on
   restarts from perfectly consistent values (residual 4e-13) of that unit at 25 %
   displacement and 225 bar; at the runner's rtol 1e-8 x' = 0 costs no extra steps.
   (c) A start that Newton could not make consistent always goes through IDACalcIC.
   (d) When IDACalcIC itself fails from a consistent z, the interval is integrated again
   without it. A failure of every route is a ``SolverError`` naming the interval (a
   transient names the variables too: ``Integrator.explain``).
5. Outputs: x, z and q at the output grid (columns; q from 0 at t_a), and ``z_start``, the
   algebraic values the integration started from (consistent with the start state).

The compiled integrators themselves are made in one place, ``solver.sundials.
make_integrator``: with ``jit`` the C code is compiled once per model structure and
settings on a machine and kept in an on-disk cache keyed by a hash of the DAE's expression
graph.
"""
from __future__ import annotations

import time as _time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hydrospice.ports.errors import SolverError

from .sundials import capture_stderr, integrator_options, make_integrator

#: Newton's stopping rule: iterate to round-off (see the module docstring, 3.)
NEWTON = {"error_on_fail": False, "max_iter": 100, "abstol": 1e-15, "abstolStep": 1e-15}
#: largest residual (max abs, in the equations' own units) of consistent algebraic values
Z_TOL = 1e-8
#: above this residual there are no consistent algebraic values (where a solve must succeed)
Z_FAIL = 1e-6


# ---------------------------------------------------------------- the system integrated
@dataclass(frozen=True, eq=False)
class Dae:
    """The DAE the solver layer integrates, as CasADi expressions: scaled states ``xs``,
    algebraic unknowns ``zs``, parameters ``p``, time ``t``; right-hand sides ``ode``,
    residuals ``alg``, quadratures ``quad`` (named ``quad_names``); ``name`` and the
    algebraic unknowns' names ``z_names`` for messages."""
    xs: ca.SX
    zs: ca.SX
    p: ca.SX
    t: ca.SX
    ode: ca.SX
    alg: ca.SX
    quad: ca.SX
    quad_names: tuple = ()
    name: str = "model"
    z_names: tuple = ()

    @classmethod
    def of(cls, model) -> "Dae":
        """The DAE of an assembled ``Model`` (a ``Dae`` is returned as it is)."""
        if isinstance(model, Dae):
            return model
        table = model.flat.table
        return cls(model.xs, model.zs, model.p, model.t, model.ode, model.alg, model.quad,
                   tuple(model.quad_names), model.flat.circuit.name,
                   tuple(table.vars[v].name for v in model.z))

    @classmethod
    def from_function(cls, F, nx, nz, n_p, quad_names, name) -> "Dae":
        """The DAE of a serialized function ``F(t, xs, zs, p) -> (ode, alg, quad)`` (what a
        worker process receives instead of a netlist)."""
        xs, zs = ca.SX.sym("xs", nx), ca.SX.sym("zs", nz)
        p, t = ca.SX.sym("p", n_p), ca.SX.sym("t")
        ode, alg, quad = F(t, xs, zs, p)
        return cls(xs, zs, p, t, ode, alg, quad, tuple(quad_names), name)

    @property
    def nx(self) -> int:
        return int(self.xs.numel())

    @property
    def nz(self) -> int:
        return int(self.zs.numel())

    @property
    def is_ode(self) -> bool:
        return self.nz == 0

    def ode_alone(self, quads) -> "Dae":
        """The states alone with the quadratures ``quads`` (names, in that order): valid when
        neither the ODE nor those quadratures depend on an algebraic unknown."""
        rows = [self.quad_names.index(q) for q in quads]
        quad = ca.vertcat(*[self.quad[i] for i in rows]) if rows else ca.SX(0, 1)
        if self.nz:
            for what, e in (("the ODE", self.ode), ("a quadrature", quad)):
                if e.numel() and ca.jacobian_sparsity(e, self.zs).nnz():
                    raise SolverError(f"{self.name}: {what} depends on algebraic unknowns: "
                                      "the states cannot be integrated alone")
        return Dae(self.xs, ca.SX(0, 1), self.p, self.t, self.ode, ca.SX(0, 1), quad,
                   tuple(quads), self.name)


# ---------------------------------------------------------------- consistent initialisation
class Newton:
    """Newton's method on ``fun(u, par) = 0`` in u with the policy :data:`NEWTON`; of the
    guess and the result, the one with the smaller residual."""

    def __init__(self, fun: ca.Function, name="newton"):
        self.fun = fun
        self.rf = ca.rootfinder(name, "newton", fun, NEWTON)
        self._maps = {}

    def residual(self, u, par) -> float:
        r = np.abs(np.array(self.fun(u, par)).ravel())
        return float(r.max()) if r.size else 0.0

    def solve(self, guess, par):
        """(u, max abs residual)."""
        guess = np.asarray(guess, float)
        with capture_stderr():
            u = np.array(self.rf(guess, par)).ravel()
        r1 = self.residual(u, par) if np.all(np.isfinite(u)) else np.inf
        r0 = self.residual(guess, par) if np.all(np.isfinite(guess)) else np.inf
        r1, r0 = (r if np.isfinite(r) else np.inf for r in (r1, r0))
        return (u, r1) if r1 <= r0 else (guess, r0)

    def columns(self, U, PAR, keep=True):
        """Newton from every column of U with the parameters of the same column of PAR (one
        mapped call); a column that comes out non-finite keeps its start (``keep``) or
        stays non-finite."""
        N = U.shape[1]
        if N not in self._maps:
            self._maps[N] = self.rf.map(N)
        with capture_stderr():
            Un = np.array(self._maps[N](U, PAR))
        if not keep:
            return Un
        ok = np.all(np.isfinite(Un), axis=0)
        return np.where(ok[None, :], Un, U)


class AlgebraicNewton(Newton):
    """The consistent-initialisation routine: z with 0 = alg(t, xs, z, p) at fixed t, xs, p
    (one start: :meth:`consistent`; along a grid: :meth:`polish`)."""

    def __init__(self, model, name="rf"):
        d = self.dae = Dae.of(model)
        super().__init__(ca.Function("g", [d.zs, ca.vertcat(d.xs, d.p, d.t)], [d.alg]), name)

    def consistent(self, t, xs, zs, p):
        """(z, residual, consistent?) from the guess ``zs``."""
        if self.dae.is_ode:
            return np.zeros(0), 0.0, True
        z, r = self.solve(zs, np.concatenate([xs, p, [t]]))
        return z, r, bool(r <= Z_TOL)

    def worst(self, t, xs, z, p, k=5) -> list:
        """Names of the unknowns at the positions of the largest residuals: unknowns of the
        offending blocks (the assembly appends a block's unknowns and residuals together)."""
        res = np.abs(np.array(self.fun(z, np.concatenate([xs, p, [t]]))).ravel())
        names = list(self.dae.z_names) or [f"z[{i}]" for i in range(len(res))]
        return [names[i] for i in np.argsort(-np.nan_to_num(res, nan=np.inf))[:k]]

    def polish(self, grid, X, Z, p):
        """Z at every output time (columns of X: scaled states), by Newton from Z."""
        N = Z.shape[1]
        par = np.vstack([X, np.repeat(np.asarray(p, float)[:, None], N, 1),
                         np.asarray(grid, float)[None, :]])
        return self.columns(Z, par)


# ---------------------------------------------------------------- the interval integrator
def interval_dae(model, quad=None):
    """The DAE on tau in [0, 1] for an interval [t_a, t_a + dt]: t = t_a + tau dt,
    right-hand sides (ode, quadratures) times dt, the algebraic equations at t; t_a and dt
    are two parameters after the model's. ``quad`` replaces the model's quadratures.
    Returns (dae dict, "cvodes" or "idas")."""
    m = Dae.of(model)
    quad = m.quad if quad is None else quad
    ta, dt = ca.SX.sym("t_a"), ca.SX.sym("dt")
    tau = ca.SX.sym("tau")
    tt = ta + tau * dt

    def sub(e):
        return ca.substitute(e, m.t, tt) * dt

    dae = {"x": m.xs, "p": ca.vertcat(m.p, ta, dt), "t": tau, "ode": sub(m.ode)}
    if quad.numel():
        dae["quad"] = sub(quad)
    if not m.is_ode:
        dae["z"] = m.zs
        dae["alg"] = ca.substitute(m.alg, m.t, tt)
    return dae, ("cvodes" if m.is_ode else "idas")


def absolute_dae(model, quad=None):
    """The model's own DAE in absolute time (a single transient); (dae dict, solver)."""
    m = Dae.of(model)
    quad = m.quad if quad is None else quad
    dae = {"x": m.xs, "p": m.p, "t": m.t, "ode": m.ode}
    if quad.numel():
        dae["quad"] = quad
    if not m.is_ode:
        dae["z"] = m.zs
        dae["alg"] = m.alg
    return dae, ("cvodes" if m.is_ode else "idas")


class IntegrationFailure(Exception):
    """SUNDIALS gave up on an interval: the exception, SUNDIALS' messages, the interval and
    the algebraic values it started from."""

    def __init__(self, exc, messages, ta, tb, z0):
        super().__init__(str(exc))
        self.exc, self.messages, self.ta, self.tb, self.z0 = exc, messages, ta, tb, z0

    @property
    def text(self) -> str:
        return f"{self.messages} {self.exc}"

    def error(self, name) -> SolverError:
        last = str(self.exc).splitlines()[-1] if str(self.exc) else "failed"
        return SolverError(f"{name}: integration failed between t = {self.ta:.6g} and "
                           f"{self.tb:.6g} s ({last})")


class IntervalIntegrator:
    """One compiled integrator for any interval [t_a, t_b] (time mapped onto tau in [0, 1]),
    outputs at ``tau_grid`` (default: the end); with ``t_grid`` instead, the one interval
    t_grid[0]..t_grid[-1] in absolute time with outputs at t_grid[1:].

    ``extra_quad``: expressions in (t, xs, zs, p) integrated as quadratures after the
    model's; ``ode_alone``: quadrature names - the states alone with those quadratures
    (:meth:`Dae.ode_alone`); ``calc_ic``: the restart policy's choice of IDACalcIC for
    consistent starts (module docstring, 4.). ``run`` and ``step`` integrate."""

    def __init__(self, model, settings, tau_grid=(1.0,), *, extra_quad=None, ode_alone=None,
                 calc_ic=True, t_grid=None, name="Fint"):
        self.model = model
        full = Dae.of(model)
        self.dae = full.ode_alone(ode_alone) if ode_alone is not None else full
        quad = self.dae.quad
        if extra_quad is not None and extra_quad.numel():
            quad = ca.vertcat(quad, extra_quad)
        self.n_quad = int(quad.numel())
        self.mapped = t_grid is None
        if self.mapped:
            self.tau_grid = list(map(float, tau_grid))
            self.t0, self.tout = 0.0, self.tau_grid
            self._dae, solver = interval_dae(self.dae, quad)
        else:
            g = np.asarray(t_grid, float)
            self.tau_grid = list(map(float, g[1:])) if len(g) > 1 else [float(g[0])]
            self.t0, self.tout = float(g[0]), self.tau_grid
            self._dae, solver = absolute_dae(self.dae, quad)
        self.solver = _solver(settings, solver, self.dae)
        self.calc_ic = bool(calc_ic)
        self.name = name
        dae_opts = "z" in self._dae
        self._opts = integrator_options(settings, dae=dae_opts)
        self._integrators = {}
        self.F = self._integrator(self.calc_ic)      # the one a consistent start uses
        self.newton = AlgebraicNewton(self.dae, f"rf_{name}") if dae_opts else None
        self.last = None                   # the integrator that ran last
        self.z_start = None                # the algebraic values the last run started from
        self.messages = ""                 # SUNDIALS' messages of the last run
        self.wall = 0.0                    # seconds in the last SUNDIALS call

    def _integrator(self, ic: bool):
        """The compiled integrator that starts with (``ic``) or without IDACalcIC, made
        when first needed (``make_integrator``: the JIT disk cache). An ODE has one."""
        ic = bool(ic) or "calc_ic" not in self._opts
        if ic not in self._integrators:
            opts, name = dict(self._opts), self.name
            if "calc_ic" in opts:
                opts["calc_ic"] = ic
                if ic != self.calc_ic:
                    name = f"{self.name}_ic" if ic else f"{self.name}_noic"
            self._integrators[ic] = make_integrator(name, self.solver, self._dae, self.t0,
                                                    self.tout, opts)
        return self._integrators[ic]

    @property
    def F_ic(self):
        """The integrator that starts through IDACalcIC."""
        return self._integrator(True)

    def consistent_z(self, t, xs, zs, p, check=False):
        """The consistent-initialisation routine at (t, xs, p) from ``zs`` (``check``:
        (z, consistent?))."""
        if self.newton is None:
            return (zs, True) if check else zs
        z, _, ok = self.newton.consistent(t, xs, zs, p)
        return (z, ok) if check else z

    def integrate(self, ta, tb, xs, zs, p):
        """The raw integrator output over [ta, tb] by the restart policy; raises
        :class:`IntegrationFailure`."""
        xs, p = np.asarray(xs, float), np.asarray(p, float)
        if not self.mapped and (ta != self.t0 or tb != self.t_end):
            raise ValueError(f"this integrator is for [{self.t0:g}, {self.t_end:g}] only")
        args = {"x0": xs, "p": np.concatenate([p, [ta, tb - ta]]) if self.mapped else p}
        if self.newton is None:
            return self._call(self.F, args, ta, tb, None)
        z0, ok = self.consistent_z(ta, xs, zs, p, check=True)
        args["z0"] = self.z_start = z0
        ic = self.calc_ic or not ok            # (b), (c)
        try:
            return self._call(self._integrator(ic), args, ta, tb, z0)
        except IntegrationFailure as f:
            if not (ic and ok and "IDACalcIC" in f.text):
                raise
            return self._call(self._integrator(False), args, ta, tb, z0)      # (d)

    @property
    def t_end(self) -> float:
        return float(self.tout[-1])

    def _call(self, F, args, ta, tb, z0):
        self.last = F
        tic = _time.perf_counter()
        with capture_stderr() as cap:
            try:
                out = F(**args)
                failed = None
            except RuntimeError as exc:
                failed = exc
        self.wall = _time.perf_counter() - tic
        self.messages = cap.text
        if failed is not None:
            raise IntegrationFailure(failed, cap.text, ta, tb, z0)
        return out

    def run(self, ta, tb, xs, zs, p):
        """Integrate from ta to tb; returns (X, Z, Q) at the output grid (columns)."""
        try:
            out = self.integrate(ta, tb, xs, zs, p)
        except IntegrationFailure as f:
            raise f.error(self.dae.name) from None
        n = len(self.tau_grid)
        X = np.array(out["xf"]).reshape(-1, n)
        Z = np.array(out["zf"]).reshape(-1, n) if self.newton is not None else np.zeros((0, n))
        Q = np.array(out["qf"]).reshape(-1, n) if self.n_quad else np.zeros((0, n))
        return X, Z, Q

    def step(self, ta, tb, xs, zs, p):
        """Integrate from ta to tb; the state, algebraic values and quadratures at tb."""
        X, Z, Q = self.run(ta, tb, xs, zs, p)
        return X[:, -1], (Z[:, -1] if Z.size else zs), Q[:, -1]

    def steps(self) -> int:
        """Steps of the last run."""
        try:
            return int((self.last or self.F).stats().get("nsteps", 0))
        except Exception:
            return 0

    def stats(self) -> dict:
        try:
            return dict((self.last or self.F).stats())
        except Exception:
            return {}


def _solver(settings, natural, dae):
    solver = (settings or {}).get("solver", "auto")
    if solver in (None, "auto"):
        return natural
    if solver == "cvodes" and not dae.is_ode:
        raise SolverError("the model has algebraic loops; use solver: idas")
    return solver
