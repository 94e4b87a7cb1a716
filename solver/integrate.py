"""Time integration: variable-order, variable-step BDF from SUNDIALS through CasADi.

The assembled model is ``d xs/dt = ode(t, xs, zs, p)``, ``0 = alg(t, xs, zs, p)`` (scaled).
When the reduced system has no algebraic unknowns left (the usual case after causalisation:
valve plates, orifices and gaps are explicit), CVODES' BDF (orders 1-5, Newton with the exact
sparse Jacobian from CasADi's AD) integrates it; otherwise IDAS, the DAE form of the same BDF
family, with consistent initial algebraic values computed by IDACalcIC. Both are the methods of
Hindmarsh et al., "SUNDIALS: Suite of nonlinear and differential/algebraic equation solvers"
(ACM TOMS 31, 2005): fixed-leading-coefficient BDF, local error test on the weighted RMS norm
with weights 1/(rtol |y| + atol).

Failures are explained: the message names the time reached and, from the residual and the
Jacobian at the last good point, the variables and components that dominate.
"""
from __future__ import annotations

import shutil
import time as _time

import casadi as ca
import numpy as np

from hydrospice.ports.errors import SolverError


def _opts(settings, grid, dae=False):
    o = {"abstol": float(settings.get("atol", 1e-6)), "reltol": float(settings.get("rtol", 1e-6)),
         "max_num_steps": int(settings.get("max_num_steps", 200000)),
         "print_stats": False, "show_eval_warnings": False}
    if dae:
        # the algebraic unknowns are left out of IDAS' local error test (they follow the
        # states and are polished by Newton at the output times), which keeps steep
        # algebraic transients from stalling the start (IDA_ERR_FAIL at t0). IDACalcIC
        # still runs, from the consistent z of our own Newton solve.
        o["calc_ic"] = True
        o["suppress_algebraic"] = True
        # IDACalcIC's first trial step is 0.001 of the distance to its "first requested
        # time", which CasADi takes as this fraction of the whole interval (default: all of
        # it). Over a long run (the full bent-axis units in circuits, issue #9: ~0.1 us
        # chamber time constants) that trial step is far too long and the line search fails
        # (IDA_LINESEARCH_FAIL at t0) even from a consistent z; 1e-4 of the interval fixes it
        # and changes nothing else (z0 is already consistent)
        o["first_time"] = 1e-4
    if settings.get("max_step"):
        o["max_step_size"] = float(settings["max_step"])
    if settings.get("quad_err_con"):
        o["quad_err_con"] = True
    if settings.get("jit") and shutil.which("gcc"):
        o["jit"] = True
        o["compiler"] = "shell"
        import tempfile
        # the compiler's object files go to the temporary folder, not the working directory.
        # -O1: measured on the full SH7V55-like unit, as fast as -O2/-O3 (0.085 s per
        # revolution) for 3.7 s of gcc instead of 5.5-6.5 s
        o["jit_options"] = {"flags": [str(settings.get("jit_flags", "-O1"))], "verbose": False,
                            "directory": tempfile.gettempdir() + "/"}
        # a saved integrator carries its compiled code (make_integrator's disk cache)
        o["jit_serialize"] = "embed"
    return o


# ---------------------------------------------------------------- compiled-integrator cache
def cache_dir():
    """Where JIT-compiled integrators are kept between runs: ``$HYDROSPICE_CACHE`` or
    ``$XDG_CACHE_HOME/hydrospice/jit`` (default ``~/.cache/hydrospice/jit``); the value
    ``off`` (or an unwritable folder) turns the cache off."""
    import os
    from pathlib import Path
    env = os.environ.get("HYDROSPICE_CACHE")
    if env is not None and env.strip().lower() in ("off", "0", "none", ""):
        return None
    d = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME") or
                                   Path.home() / ".cache") / "hydrospice" / "jit"
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return d if os.access(d, os.W_OK) else None


def integrator_key(solver, dae, t0, tout, opts) -> str:
    """Hash of everything the compiled integrator is made of: CasADi's serialisation of the
    DAE's expression graph (which the generated C code is written from), the solver, the
    output grid, the options (tolerances, flags), the CasADi version and the compiler."""
    import hashlib
    import json
    names = [k for k in ("x", "z", "p", "t") if k in dae]
    outs = [k for k in ("ode", "alg", "quad") if k in dae]
    f = ca.Function("dae_key", [dae[k] for k in names], [dae[k] for k in outs])
    h = hashlib.sha256()
    h.update(f.serialize().encode())
    cc = shutil.which("gcc") or ""
    h.update(json.dumps({"solver": solver, "t0": float(t0), "tout": [float(v) for v in tout],
                         "opts": {k: v for k, v in opts.items() if k != "jit_options"},
                         "flags": (opts.get("jit_options") or {}).get("flags"),
                         "in": names, "out": outs, "casadi": ca.__version__, "cc": cc},
                        sort_keys=True, default=str).encode())
    return h.hexdigest()[:24]


#: what make_integrator did last in this process (tests, benchmarks): "compiled",
#: "loaded" (from the disk cache) or "plain" (no JIT: nothing to cache)
CACHE_LOG: list = []


#: the cache keeps at most this many bytes (the least recently used entries go first)
CACHE_MAX_BYTES = 1 << 30


def _prune(d):
    files = sorted(d.glob("*.casadi"), key=lambda f: f.stat().st_atime, reverse=True)
    total = 0
    for f in files:
        total += f.stat().st_size
        if total > CACHE_MAX_BYTES:
            for g in (f, f.with_name(f.name + ".lock")):
                try:
                    g.unlink()
                except OSError:
                    pass


class _in_temp_dir:
    """Run CasADi's JIT code generation (and the loading of saved JIT functions) in the
    temporary folder: some of the C sources it writes (jit_tmp*.c) ignore the ``directory``
    option and would land in the user's working directory."""

    def __enter__(self):
        import os
        import tempfile
        self.cwd = os.getcwd()
        os.chdir(tempfile.gettempdir())

    def __exit__(self, *exc):
        import os
        os.chdir(self.cwd)


def _build(name, solver, dae, t0, tout, opts):
    if not opts.get("jit"):
        return ca.integrator(name, solver, dae, t0, tout, opts)
    with _in_temp_dir():
        return ca.integrator(name, solver, dae, t0, tout, opts)


def make_integrator(name, solver, dae, t0, tout, opts):
    """``casadi.integrator`` with a persistent on-disk cache of JIT-compiled integrators.

    Without ``jit`` this is ``casadi.integrator``. With it, the integrator is looked up in
    :func:`cache_dir` under :func:`integrator_key`; a miss compiles it (gcc) and saves it
    with its binary embedded (``jit_serialize: embed``), so the compilation is paid once per
    model structure and settings on a machine, not once per run or worker process. Writers
    take a file lock (a second process waits for the first one's result instead of
    compiling the same code again) and write atomically (a torn file is never loaded); an
    unreadable entry is compiled again."""
    import os
    if not opts.get("jit"):
        CACHE_LOG.append("plain")
        return _build(name, solver, dae, t0, tout, opts)
    d = cache_dir()
    if d is None:
        CACHE_LOG.append("compiled")
        return _build(name, solver, dae, t0, tout, opts)
    key = integrator_key(solver, dae, t0, tout, opts)
    path = d / f"{name}-{key}.casadi"

    def load():
        if path.is_file():
            try:
                with _in_temp_dir():      # loading an embedded binary writes its source
                    F = ca.Function.load(str(path))
                CACHE_LOG.append("loaded")
                return F
            except Exception:          # a file of another CasADi build, or damaged
                return None
        return None

    F = load()
    if F is not None:
        return F
    lock = open(str(path) + ".lock", "a")
    try:
        try:
            import fcntl
            fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
        except (ImportError, OSError):    # pragma: no cover  (not POSIX)
            pass
        F = load()                        # another process may have written it meanwhile
        if F is not None:
            return F
        F = _build(name, solver, dae, t0, tout, opts)
        CACHE_LOG.append("compiled")
        tmp = path.with_name(f"{path.name}.{os.getpid()}.part")
        try:
            with _in_temp_dir():
                F.save(str(tmp))
            os.replace(tmp, path)
            _prune(d)
        except Exception:                 # a full disk: the run goes on without caching
            pass
        finally:
            if tmp.exists():
                tmp.unlink()
        return F
    finally:
        lock.close()


class Integrator:
    """A compiled integrator for one model and one output grid (reused across parameter sets)."""

    def __init__(self, model, grid, settings=None):
        settings = settings or {}
        self.model = model
        self.grid = np.asarray(grid, dtype=float)
        t0 = _time.perf_counter()
        dae = {"x": model.xs, "p": model.p, "t": model.t, "ode": model.ode}
        if model.quad.numel():
            dae["quad"] = model.quad
        solver = settings.get("solver", "auto")
        if solver == "auto":
            solver = "cvodes" if model.is_ode else "idas"
        if not model.is_ode:
            if solver == "cvodes":
                raise SolverError("the model has algebraic loops; use solver: idas")
            dae["z"] = model.zs
            dae["alg"] = model.alg
        self.solver = solver
        self.values_map = model.values_fn.map(len(self.grid))
        if len(model.x) == 0:
            # a quasi-static model (no states): algebraic solves at the output times only
            self.F = None
            self.build_s = _time.perf_counter() - t0
            return
        opts = _opts(settings, grid, dae=not model.is_ode)
        self.F = make_integrator("F", solver, dae, float(self.grid[0]), self.grid[1:].tolist()
                                 if len(self.grid) > 1 else [float(self.grid[0])], opts)
        self.build_s = _time.perf_counter() - t0

    def run(self, p=None, x0=None, z0=None):
        m = self.model
        p = m.param_values if p is None else np.asarray(p, dtype=float)
        xs0 = np.array(m.x0(p)).ravel() if x0 is None else np.asarray(x0, float) / m.x_nom
        args = {"x0": xs0, "p": p}
        if not m.is_ode:
            zg = np.array(m.z0(p)).ravel() if z0 is None else np.asarray(z0) / m.z_nom
            args["z0"] = self._consistent_z(p, xs0, zg)
        t0 = _time.perf_counter()
        if self.F is None:
            return self._run_static(p, args.get("z0"), t0)
        with capture_stderr() as cap:
            try:
                out = self.F(**args)
                failed = None
            except RuntimeError as exc:
                failed = exc
        self.messages = cap.text
        if failed is not None:
            raise self.explain(failed, p, xs0, args.get("z0"), cap.text) from None
        wall = _time.perf_counter() - t0
        X = np.hstack([xs0[:, None], np.array(out["xf"])]) if len(self.grid) > 1 else \
            np.array(out["xf"])
        nq = m.quad.numel()
        Q = np.hstack([np.zeros((nq, 1)), np.array(out["qf"])]) if nq else np.zeros((0, len(self.grid)))
        if m.is_ode:
            Z = np.zeros((0, len(self.grid)))
        else:
            zf = np.array(out["zf"])
            Z = np.hstack([args["z0"][:, None], zf]) if len(self.grid) > 1 else zf
            Z = self.polish(p, X, Z)
        V = np.array(self.values_map(self.grid, X, Z, np.repeat(p[:, None], len(self.grid), 1)))
        self.check_values(V)
        try:
            stats = self.F.stats()
        except Exception:
            stats = {}
        return X * m.x_nom[:, None], Z, Q, V, wall, stats

    def _run_static(self, p, z0, t0):
        m = self.model
        N = len(self.grid)
        Z = np.zeros((len(m.z), N))
        if len(m.z):
            g = ca.Function("g", [m.zs, ca.vertcat(m.t, m.p)], [m.alg])
            rf = ca.rootfinder("rf", "newton", g, {"error_on_fail": False})
            z = np.asarray(z0, float)
            for k, t in enumerate(self.grid):
                z = np.array(rf(z, np.concatenate([[t], p]))).ravel()
                res = np.abs(np.array(g(z, np.concatenate([[t], p])))).max()
                if not np.isfinite(res) or res > 1e-6:
                    names = [m.flat.table.vars[v].name for v in m.z]
                    raise SolverError(f"{m.flat.circuit.name}: algebraic solve failed at "
                                      f"t = {t:.6g} s (residual {res:.3g}) in "
                                      f"{', '.join(names[:6])}")
                Z[:, k] = z
        X = np.zeros((0, N))
        V = np.array(self.values_map(self.grid, X, Z, np.repeat(p[:, None], N, 1)))
        self.check_values(V)
        nq = m.quad.numel()
        Q = np.zeros((nq, N))
        if nq:
            qf = ca.Function("q", [m.t, m.xs, m.zs, m.p], [m.quad]).map(N)
            qv = np.array(qf(self.grid, X, Z, np.repeat(p[:, None], N, 1)))
            from scipy.integrate import cumulative_trapezoid
            Q = cumulative_trapezoid(qv, self.grid, axis=1, initial=0)
        return X, Z, Q, V, _time.perf_counter() - t0, {"nsteps": 0}

    def check_values(self, V):
        """Refuse non-finite or physically implausible results (nothing is saved)."""
        m = self.model
        bad = ~np.all(np.isfinite(V), axis=1)
        if bad.any():
            rows = np.where(bad)[0]
            k = rows[0]
            t_bad = self.grid[np.argmax(~np.isfinite(V[k]))]
            raise SolverError(f"{m.flat.circuit.name}: non-finite results from t = {t_bad:.6g} s "
                              f"in {', '.join(m.value_names[i] for i in rows[:8])}")
        table = m.flat.table
        order = sorted(range(len(m.value_names)), key=lambda i: (
            table.index.get(m.value_names[i]) is None or
            table.vars[table.index[m.value_names[i]]].kind != "var", i))
        for i in order:      # component variables before port aliases, for the message
            name = m.value_names[i]
            k = table.index.get(name)
            if k is None or table.vars[k].limits is None:
                continue
            lo, hi = table.vars[k].limits
            out = (V[i] < lo) | (V[i] > hi)
            if out.any():
                j = int(np.argmax(out))
                raise SolverError(
                    f"{m.flat.circuit.name}: {name} = {V[i, j]:.4g} {table.vars[k].unit} at "
                    f"t = {self.grid[j]:.6g} s is outside its plausible range [{lo:g}, {hi:g}] "
                    f"(component {table.vars[k].component}): is a flow trapped in a closed "
                    f"volume, or a relief path missing?")

    def polish(self, p, X, Z):
        """One Newton solve of the algebraic equations at every output time (vectorised
        over the grid): IDAS' interpolated algebraic values are only as good as its error
        test, from which they are excluded."""
        m = self.model
        if not hasattr(self, "_rf"):
            self._consistent_z(p, X[:, 0], Z[:, 0])
        N = Z.shape[1]
        par = np.vstack([X, np.repeat(p[:, None], N, 1), self.grid[None, :]])
        with capture_stderr():
            Zp = np.array(self._rf.map(N)(Z, par))
        ok = np.all(np.isfinite(Zp), axis=0)
        Z = np.where(ok[None, :], Zp, Z)
        return Z

    def _consistent_z(self, p, xs0, guess):
        """Newton on the algebraic equations at t0 given the states (IDAS' calc_ic is off)."""
        m = self.model
        if not hasattr(self, "_rf"):
            g = ca.Function("g", [m.zs, ca.vertcat(m.xs, m.p, m.t)], [m.alg])
            self._g = g
            # tight stopping: residuals are in the units of their equations (kg, N, ...)
            self._rf = ca.rootfinder("rf", "newton", g, {"error_on_fail": False,
                                                         "max_iter": 100, "abstol": 1e-15,
                                                         "abstolStep": 1e-15})
        par = np.concatenate([xs0, p, [self.grid[0]]])
        with capture_stderr():
            z = np.array(self._rf(guess, par)).ravel()
        r = np.abs(np.array(self._g(z, par)).ravel())
        if not np.all(np.isfinite(z)) or (r.size and r.max() > 1e-6):
            names = [m.flat.table.vars[v].name for v in m.z]
            worst = [names[i] for i in np.argsort(-np.nan_to_num(r, nan=np.inf))[:5]]
            raise SolverError(f"{m.flat.circuit.name}: no consistent initial values of the "
                              f"algebraic unknowns at t = {self.grid[0]:.6g} s (residual "
                              f"{np.nanmax(r):.3g}); worst: {', '.join(worst)}")
        return z

    def explain(self, exc, p, xs0, z0, messages="") -> SolverError:
        """Name when, where and which variables when SUNDIALS gives up.

        The time and step size come from SUNDIALS' own message; the state just before the
        failure is recomputed (integrating to a little before the failure time), and the
        variables are ranked by their scaled rate |dx/dt| / nominal (what blows up) and by the
        diagonal of the Jacobian (what is stiffest), each with its component.
        """
        m = self.model
        text = " ".join(messages.split()) + " " + str(exc)
        import re
        tm = re.findall(r"t = ([-+0-9.eE]+)", text)
        hm = re.findall(r"h = ([-+0-9.eE]+)", text)
        code = re.findall(r'returned "([A-Z_]+)"', text)
        t_fail = float(tm[-1]) if tm else None
        h = float(hm[-1]) if hm else None
        names = [m.flat.table.vars[v].name for v in m.x] + [m.flat.table.vars[v].name for v in m.z]
        comps = [m.flat.table.vars[v].component for v in m.x] + \
                [m.flat.table.vars[v].component for v in m.z]
        t0 = float(self.grid[0])
        x, z, t_at = xs0, (z0 if z0 is not None else np.zeros(len(m.z))), t0
        if t_fail is not None and t_fail > t0:
            for frac in (1e-6, 1e-4, 1e-2, 1e-1, 0.5):
                tt = t0 + (t_fail - t0) * (1 - frac)
                try:
                    with capture_stderr():
                        dae = {"x": m.xs, "p": m.p, "t": m.t, "ode": m.ode}
                        if not m.is_ode:
                            dae.update(z=m.zs, alg=m.alg)
                        F1 = ca.integrator("F1", self.solver, dae, t0, [tt],
                                           {"max_num_steps": 100000})
                        r = F1(x0=xs0, p=p, **({} if m.is_ode else {"z0": z}))
                    x = np.array(r["xf"]).ravel()
                    z = np.array(r["zf"]).ravel() if not m.is_ode else z
                    t_at = tt
                    break
                except RuntimeError:
                    continue
        parts = []
        try:
            f = ca.Function("f", [m.t, m.xs, m.zs, m.p],
                            [ca.vertcat(m.ode, m.alg), ca.jacobian(m.ode, m.xs)])
            r, J = f(t_at, x, z, p)
            r = np.abs(np.array(r).ravel())
            J = np.array(J)
            top = [i for i in np.argsort(-np.nan_to_num(r, nan=np.inf))[:4] if i < len(names)]
            parts.append("fastest-changing: " + ", ".join(
                f"{names[i]} ({'rate' if i < len(m.x) else 'residual'} {r[i]:.3g}, "
                f"component {comps[i]})" for i in top))
            if J.size:
                d = np.abs(np.diag(J))
                stiff = [i for i in np.argsort(-np.nan_to_num(d, nan=np.inf))[:3]]
                parts.append("stiffest: " + ", ".join(f"{names[i]} (1/{1/max(d[i],1e-300):.3g} s)"
                                                      for i in stiff))
            vals = ", ".join(f"{names[i]} = {x[i] * m.x_nom[i]:.4g}" for i in top if i < len(m.x))
            if vals:
                parts.append(f"state at t = {t_at:.6g} s: {vals}")
        except Exception:
            pass
        when = f"at t = {t_fail:.6g} s" if t_fail is not None else "during integration"
        step = f", step size {h:.3g} s" if h is not None else ""
        why = f" ({code[-1]})" if code else ""
        return SolverError(f"{m.flat.circuit.name}: integration failed {when}{step}{why}; "
                           + "; ".join(parts))


class capture_stderr:
    """Capture C-level stderr (SUNDIALS prints its diagnostics there)."""

    def __enter__(self):
        import io
        import os
        import sys
        import tempfile
        self.text = ""
        # CasADi routes SUNDIALS' messages through Python's sys.stderr/stdout when it can,
        # else they reach the C file descriptor 2: capture both
        self._py = (sys.stdout, sys.stderr)
        self._buf = io.StringIO()
        sys.stdout = sys.stderr = self._buf
        try:
            self._tmp = tempfile.TemporaryFile(mode="w+b")
            self._fd = os.dup(2)
            os.dup2(self._tmp.fileno(), 2)
        except OSError:
            self._tmp = None
        return self

    def __exit__(self, *a):
        import os
        import sys
        sys.stdout, sys.stderr = self._py
        self.text = self._buf.getvalue()
        if self._tmp is not None:
            try:                      # flush C stdio buffers into the captured fd
                import ctypes
                ctypes.CDLL(None).fflush(None)
            except Exception:
                pass
            os.dup2(self._fd, 2)
            os.close(self._fd)
            self._tmp.seek(0)
            self.text += self._tmp.read().decode(errors="replace")
            self._tmp.close()
        return False
