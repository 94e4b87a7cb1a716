"""SUNDIALS integrators through CasADi: their options from simulation settings, their
creation (the one place: :func:`make_integrator`, with an on-disk cache of JIT-compiled
integrators), and the capture of SUNDIALS' messages.

With ``jit`` an integrator's C code (residual, Jacobian, quadratures) is compiled by gcc
once per model structure and settings on a machine and kept in :func:`cache_dir`, keyed by
a hash of the DAE's expression graph (:func:`integrator_key`), so neither a second run nor a
worker process compiles it again.
"""
from __future__ import annotations

import ctypes
import hashlib
import io
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

import casadi as ca

try:                                     # file locks of the cache (POSIX)
    import fcntl
except ImportError:                      # pragma: no cover
    fcntl = None


# ---------------------------------------------------------------- integrator options
def integrator_options(settings, dae=False) -> dict:
    """CasADi options of a SUNDIALS integrator from simulation settings (rtol, atol,
    max_num_steps, max_step, quad_err_con, jit, jit_flags); ``dae``: IDAS' options."""
    settings = settings or {}
    o = {"abstol": float(settings.get("atol", 1e-6)), "reltol": float(settings.get("rtol", 1e-6)),
         "max_num_steps": int(settings.get("max_num_steps", 200000)),
         "print_stats": False, "show_eval_warnings": False}
    if dae:
        # the algebraic unknowns are left out of IDAS' local error test (they follow the
        # states and are polished by Newton at the output times), which keeps steep
        # algebraic transients from stalling the start (IDA_ERR_FAIL at t0)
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


class in_temp_dir:
    """Run CasADi's JIT code generation (and the loading of saved JIT functions) in the
    temporary folder: some of the C sources it writes (jit_tmp*.c) ignore the ``directory``
    option and would land in the user's working directory."""

    def __enter__(self):
        self.cwd = os.getcwd()
        os.chdir(tempfile.gettempdir())

    def __exit__(self, *exc):
        os.chdir(self.cwd)


def _build(name, solver, dae, t0, tout, opts):
    if not opts.get("jit"):
        return ca.integrator(name, solver, dae, t0, tout, opts)
    with in_temp_dir():
        return ca.integrator(name, solver, dae, t0, tout, opts)


def _load(path):
    if path.is_file():
        try:
            with in_temp_dir():          # loading an embedded binary writes its source
                F = ca.Function.load(str(path))
            CACHE_LOG.append("loaded")
            return F
        except Exception:                # a file of another CasADi build, or damaged
            return None
    return None


def make_integrator(name, solver, dae, t0, tout, opts):
    """``casadi.integrator`` with a persistent on-disk cache of JIT-compiled integrators:
    the one place the solver layer creates integrators.

    Without ``jit`` this is ``casadi.integrator``. With it, the integrator is looked up in
    :func:`cache_dir` under :func:`integrator_key`; a miss compiles it (gcc) and saves it
    with its binary embedded (``jit_serialize: embed``), so the compilation is paid once per
    model structure and settings on a machine, not once per run or worker process. Writers
    take a file lock (a second process waits for the first one's result instead of
    compiling the same code again) and write atomically (a torn file is never loaded); an
    unreadable entry is compiled again."""
    if not opts.get("jit"):
        CACHE_LOG.append("plain")
        return _build(name, solver, dae, t0, tout, opts)
    d = cache_dir()
    if d is None:
        CACHE_LOG.append("compiled")
        return _build(name, solver, dae, t0, tout, opts)
    path = d / f"{name}-{integrator_key(solver, dae, t0, tout, opts)}.casadi"
    F = _load(path)
    if F is not None:
        return F
    with open(str(path) + ".lock", "a") as lock:
        if fcntl is not None:
            try:
                fcntl.flock(lock.fileno(), fcntl.LOCK_EX)
            except OSError:               # pragma: no cover
                pass
        F = _load(path)                   # another process may have written it meanwhile
        if F is not None:
            return F
        F = _build(name, solver, dae, t0, tout, opts)
        CACHE_LOG.append("compiled")
        tmp = path.with_name(f"{path.name}.{os.getpid()}.part")
        try:
            with in_temp_dir():
                F.save(str(tmp))
            os.replace(tmp, path)
            _prune(d)
        except Exception:                 # a full disk: the run goes on without caching
            pass
        finally:
            if tmp.exists():
                tmp.unlink()
        return F


class capture_stderr:
    """Capture C-level stderr (SUNDIALS prints its diagnostics there)."""

    def __enter__(self):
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
        sys.stdout, sys.stderr = self._py
        self.text = self._buf.getvalue()
        if self._tmp is not None:
            try:                      # flush C stdio buffers into the captured fd
                ctypes.CDLL(None).fflush(None)
            except Exception:
                pass
            os.dup2(self._fd, 2)
            os.close(self._fd)
            self._tmp.seek(0)
            self.text += self._tmp.read().decode(errors="replace")
            self._tmp.close()
        return False

