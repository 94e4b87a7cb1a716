#!/usr/bin/env python3
"""Independent numpy + scipy reference implementation of benchmark B1.

Benchmark B1 (``shared/benchmarks/B1-bent-axis-fluid.md``) is the fluid model of a
7-piston bent-axis motor on a test rig: a supply line orifice feeds the port-B volume,
the valve plate connects port B to each chamber (``area_B`` table) and each chamber to
the port-A volume (``area_A`` table), a line orifice drains port A to tank, and laminar
gaps leak from every chamber and from both port volumes to the case.  The shaft speed
is prescribed.

This module does not use the hydrospice framework at all; it is written straight from
the spec so that the framework can be checked against it and timed against it.

Usage::

    python bench/b1_scipy_reference.py        # spec: bench/data/B1-bent-axis-fluid.yaml
    python bench/b1_scipy_reference.py --spec PATH [--rtol 1e-6] [--jac fd]

It prints ONE JSON object (see ``run_b1_scipy`` for the keys).

Tests can import it from its path::

    import importlib.util
    s = importlib.util.spec_from_file_location("b1ref", "bench/b1_scipy_reference.py")
    m = importlib.util.module_from_spec(s); s.loader.exec_module(m)
    res = m.run_b1_scipy(m.load_spec())

Numerical choices (documented here because the spec leaves them open)
-----------------------------------------------------------------------
State vector (n_p + 6 = 13 entries)::

    y[0:n_p]   chamber pressures p_i                       [Pa]
    y[n_p]     port-B volume pressure p_B                  [Pa]
    y[n_p+1]   port-A volume pressure p_A                  [Pa]
    y[n_p+2]   int m_lineB dt  (mass supply -> port B)     [kg]
    y[n_p+3]   int m_lineA dt  (mass port A -> tank)       [kg]
    y[n_p+4]   int m_drain dt  (total mass into the case)  [kg]
    y[n_p+5]   int M_kin dt                                [N m s]

* Right-hand side: every flow element (2 n_p valve-plate orifices, 2 line orifices,
  n_p + 2 laminar gaps) is evaluated in one vectorised numpy expression; nodal mass
  balances are an incidence-matrix product.  No Python loop over pistons or elements.
  The RHS also accepts y of shape (n, k) (``vectorized=True`` in solve_ivp).
* Jacobian: analytic by default (``jac="analytic"``: exact partial derivatives of the
  same element laws, assembled with the incidence matrices).  ``jac="fd"`` uses scipy's
  finite differences with the vectorised RHS instead (one RHS call per Jacobian); both
  give the same answers to well within the tolerances (this is a useful self-check).
  With "fd", numpy may warn about an overflow inside scipy's num_jac: the quadrature
  columns of the Jacobian are identically zero, so scipy keeps enlarging their
  perturbation factor; it is harmless (those columns are exactly 0 either way).
* Solver: ``solve_ivp(method="BDF", rtol=1e-6, dense_output=True)``.
* atol on pressures: 1 Pa (the spec).
* atol on the quadrature states: the means are differences of these states over the
  last revolution, so their absolute error is what matters.  BDF uses one weighted RMS
  norm for all components, with weight ``atol + rtol*|y|``.  We use
  ``atol_q = rtol * (typical increment of that quadrature over one revolution)``, i.e.
  the quadratures get the same relative accuracy per revolution as the pressures get
  (rtol), but no more.  Typical increments come from the spec data, not the solution:
      mass per rev  ~ rho0 * V_g          (V_g = n_p * A_pi * 2 R_A sin(beta))
      torque*time   ~ (p_supply - p_tank) * V_g / (2 pi) * T_rev
  For rtol = 1e-6 this is ~5e-8 kg and ~1.2e-5 N m s.  After the first revolution
  ``rtol*|y|`` is larger still, so these states do not drive the step size (checked:
  excluding them from error control, atol_q = 1e30, changes the step count by < 1 %).
  Their integrands are algebraic in the pressures, so their accuracy follows the
  pressures' accuracy anyway.
* Window: the last full revolution [t_end - 60/n, t_end].  The quadrature values at
  t_end are those of the last step; at t_end - 60/n they come from the BDF dense output
  (``sol.sol``), whose interpolation error is of the order of the local error.
* p_max: maximum over all chambers of the dense output evaluated on 20000 equally spaced
  times in the last revolution (0.018 deg resolution), combined (max) with the chamber
  pressures at the accepted steps that fall inside the window.
* Orifice law: with s = sqrt(2|dp|/rho_u) the spec's lambda is d_h*s*rho_u/mu, so
      m = sign(dp)*rho_u*Cq_max*A*tanh(2 lambda/lambda_crit)*s
        = sign(dp)*Cq_max*A*w*tanh(c*w),   w = sqrt(2|dp| rho_u),  c = 2 d_h/(mu lambda_crit)
  which is what is evaluated: no division by |dp| or s, exactly 0 at dp = 0 and for A = 0
  (d_h = 0), with a finite slope 2 c Cq A rho_u at dp = 0 (tanh(x)/x is evaluated by
  its series for tiny x in the Jacobian).
* Upstream density: rho_u = rho(max(p_1, p_2)) for orifices and gaps, including the
  boundaries (supply, tank and case are fixed pressures with rho = rho(p_boundary)).
* Area tables: periodic linear interpolation in degrees (phi_deg mod 360, np.interp);
  tables that do not span [0, 360] are interpolated with ``period=360``.
* Flows are reported as (mean mass flow)/rho0 in L/min.  Q_dr is the sum of the n_p
  piston/bore gaps and the two plate gaps (signed, positive into the case).
* mass_balance_rel = (Q_B - Q_A - Q_dr)/Q_B from the quadratures.  As an independent
  check ``storage_rel`` = (change of the fluid mass stored in all chambers and port
  volumes over the window)/(supply mass over the window); with exact integration
  mass_balance_rel == storage_rel, and at periodic steady state both -> 0.
* n_fev, n_jev, n_steps are scipy's counts (with jac="fd", n_fev excludes the
  finite-difference Jacobian calls); n_rhs_calls counts every call of the RHS function.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from scipy.integrate import solve_ivp

DEFAULT_SPEC = Path(__file__).resolve().parent / "data" / "B1-bent-axis-fluid.yaml"


def load_spec(path: str | Path | None = None) -> dict:
    """Load the B1 YAML parameter file (default: the copy in bench/data)."""
    p = Path(path) if path is not None else DEFAULT_SPEC
    with open(p, "r", encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def _area_interpolator(table: dict):
    """Periodic (360 deg) linear interpolation of an area table, phi in degrees."""
    xp = np.asarray(table["phi"], dtype=float)
    fp = np.asarray(table["area"], dtype=float)
    if xp.ndim != 1 or xp.shape != fp.shape or np.any(np.diff(xp) < 0):
        raise ValueError("area table must have non-decreasing phi and matching area")
    if xp[0] <= 0.0 and xp[-1] >= 360.0:
        return lambda phi_deg: np.interp(np.mod(phi_deg, 360.0), xp, fp)
    return lambda phi_deg: np.interp(phi_deg, xp, fp, period=360.0)


class B1Model:
    """Right-hand side, Jacobian and helpers of the B1 fluid model."""

    def __init__(self, spec: dict):
        g = lambda k: float(spec[k])  # noqa: E731
        n = self.n_p = int(spec["n_pistons"])
        D_pi, R_A = g("D_pi"), g("R_A")
        beta = np.deg2rad(g("beta_deg"))
        self.V_dead = g("V_dead")
        self.n_rpm = g("n_rpm")
        self.p_supply, self.p_tank, self.p_case = g("p_supply"), g("p_tank"), g("p_case")
        self.Bm, self.rho0, self.mu = g("B"), g("rho0"), g("mu")
        self.Cq, self.lam_crit = g("Cq_max"), g("lambda_crit")
        self.V_B, self.V_A = g("V_port_B"), g("V_port_A")
        self.A_lineB, self.A_lineA = g("line_B_area"), g("line_A_area")
        self.p_ref = float(spec.get("p_ref", 0.0))
        self.t_end = g("t_end")

        self.omega = 2.0 * np.pi * self.n_rpm / 60.0
        self.T_rev = 60.0 / self.n_rpm
        A_pi = np.pi / 4.0 * D_pi ** 2
        self.kin = A_pi * R_A * np.sin(beta)     # V_i = V_dead + kin*(1 - cos phi_i)
        self.V_g = 2.0 * n * self.kin            # geometric displacement per rev
        G_piston = np.pi * D_pi * g("h_pc") ** 3 / (12.0 * self.mu * g("L_pc"))
        G_plate = g("k_plate") * g("h_cv") ** 3 / (12.0 * self.mu)
        self.offs = 2.0 * np.pi * np.arange(n) / n
        self.areaB = _area_interpolator(spec["area_B"])
        self.areaA = _area_interpolator(spec["area_A"])

        # Node numbering of the extended pressure vector P:
        #   0..n-1 chambers, n port B, n+1 port A   (states)
        #   n+2 supply, n+3 tank, n+4 case          (fixed boundaries)
        self.n_nodes = n + 2
        ch = np.arange(n)
        iB, iA, iS, iT, iC = n, n + 1, n + 2, n + 3, n + 4
        # orifice elements (flow a -> b): B->chamber i, chamber i->A, supply->B, A->tank
        self.o_a = np.concatenate([np.full(n, iB), ch, [iS, iA]])
        self.o_b = np.concatenate([ch, np.full(n, iA), [iB, iT]])
        self.e_lineB, self.e_lineA = 2 * n, 2 * n + 1
        # gap elements (flow a -> b): chamber i->case, B->case, A->case
        self.g_a = np.concatenate([ch, [iB, iA]])
        self.g_b = np.full(n + 2, iC)
        self.G = np.concatenate([np.full(n, G_piston), [G_plate, G_plate]])
        self.G_col = self.G[:, None]

        # incidence (nodes x elements): +1 where the element flows in, -1 where out
        def incidence(a, b):
            C = np.zeros((self.n_nodes, a.size))
            e = np.arange(a.size)
            ma, mb = a < self.n_nodes, b < self.n_nodes
            C[a[ma], e[ma]] -= 1.0
            C[b[mb], e[mb]] += 1.0
            return C

        def selection(idx):  # (elements x nodes): d p_idx / d p_node
            S = np.zeros((idx.size, self.n_nodes))
            m = idx < self.n_nodes
            S[np.arange(idx.size)[m], idx[m]] = 1.0
            return S

        self.C_o, self.C_g = incidence(self.o_a, self.o_b), incidence(self.g_a, self.g_b)
        self.S_oa, self.S_ob = selection(self.o_a), selection(self.o_b)
        self.S_ga, self.S_gb = selection(self.g_a), selection(self.g_b)
        self.P_fixed = np.array([self.p_supply, self.p_tank, self.p_case])
        self.V_port = np.array([self.V_B, self.V_A])
        self.n_state = n + 6
        self.n_calls = 0
        self.n_jac = 0

    # ---- fluid laws ------------------------------------------------------------
    def rho(self, p):
        return self.rho0 * np.exp((p - self.p_ref) / self.Bm)

    def _orifice(self, p1, p2, A):
        """Mass flow p1 -> p2 (orifice, flow-number form, upstream density)."""
        dp = p1 - p2
        rho_u = self.rho(np.maximum(p1, p2))
        w = np.sqrt(2.0 * np.abs(dp) * rho_u)                 # = rho_u * s
        c = 2.0 * np.sqrt(4.0 * A / np.pi) / (self.mu * self.lam_crit)
        return np.sign(dp) * self.Cq * A * w * np.tanh(c * w)

    def _orifice_d(self, p1, p2, A):
        """(m, dm/dp1, dm/dp2) of the orifice law (1-D inputs)."""
        dp = p1 - p2
        up1 = dp >= 0.0
        rho_u = self.rho(np.where(up1, p1, p2))
        w = np.sqrt(2.0 * np.abs(dp) * rho_u)
        c = 2.0 * np.sqrt(4.0 * A / np.pi) / (self.mu * self.lam_crit)
        x = c * w
        t = np.tanh(x)
        sgn = np.sign(dp)
        xs = np.where(x > 1e-4, x, 1.0)
        t_over_x = np.where(x > 1e-4, t / xs, 1.0 - x * x / 3.0)
        sech2 = 1.0 - t * t
        gp_over_w = c * (t_over_x + sech2)      # g'(w)/w, g(w) = w tanh(c w)
        gp = t + x * sech2                      # g'(w)
        m = sgn * self.Cq * A * w * t
        rho_term = sgn * gp * w / (2.0 * self.Bm)   # from d rho_u / d p_upstream
        d1 = self.Cq * A * (rho_u * gp_over_w + np.where(up1, rho_term, 0.0))
        d2 = self.Cq * A * (-rho_u * gp_over_w + np.where(up1, 0.0, rho_term))
        return m, d1, d2

    def _gap_d(self, p1, p2):
        dp = p1 - p2
        up1 = dp >= 0.0
        rho_u = self.rho(np.where(up1, p1, p2))
        m = rho_u * self.G * dp
        d1 = self.G * rho_u * (1.0 + np.where(up1, dp / self.Bm, 0.0))
        d2 = self.G * rho_u * (-1.0 + np.where(up1, 0.0, dp / self.Bm))
        return m, d1, d2

    # ---- kinematics ------------------------------------------------------------
    def kinematics(self, t):
        phi = self.omega * t + self.offs
        V = self.V_dead + self.kin * (1.0 - np.cos(phi))
        dV = self.kin * self.omega * np.sin(phi)
        phi_deg = np.rad2deg(phi)
        A_o = np.concatenate([self.areaB(phi_deg), self.areaA(phi_deg),
                              [self.A_lineB, self.A_lineA]])
        return phi, V, dV, A_o

    def _extended_P(self, y):
        pn = y[: self.n_nodes]
        if y.ndim == 1:
            return np.concatenate([pn, self.P_fixed])
        return np.concatenate([pn, np.broadcast_to(self.P_fixed[:, None],
                                                    (3, y.shape[1]))], axis=0)

    # ---- ODE ------------------------------------------------------------------
    def rhs(self, t, y):
        self.n_calls += 1
        n = self.n_p
        phi, V, dV, A_o = self.kinematics(t)
        P = self._extended_P(y)
        if y.ndim == 2:
            A_o = A_o[:, None]
            Vn = np.concatenate([V, self.V_port])[:, None]
            dVn = np.concatenate([dV, [0.0, 0.0]])[:, None]
            sinphi = np.sin(phi)[:, None]
            G = self.G_col
        else:
            Vn = np.concatenate([V, self.V_port])
            dVn = np.concatenate([dV, [0.0, 0.0]])
            sinphi = np.sin(phi)
            G = self.G
        m_o = self._orifice(P[self.o_a], P[self.o_b], A_o)
        pga, pgb = P[self.g_a], P[self.g_b]
        m_g = self.rho(np.maximum(pga, pgb)) * G * (pga - pgb)
        net = self.C_o @ m_o + self.C_g @ m_g                   # mass into each node
        pn = P[: self.n_nodes]
        rn = self.rho(pn)
        dpdt = self.Bm / (rn * Vn) * (net - rn * dVn)
        M_kin = np.sum((pn[:n] - self.p_case) * self.kin * sinphi, axis=0)
        q = np.stack([m_o[self.e_lineB], m_o[self.e_lineA], np.sum(m_g, axis=0), M_kin])
        return np.concatenate([dpdt, q], axis=0)

    def jac(self, t, y):
        self.n_jac += 1
        n, nn = self.n_p, self.n_nodes
        phi, V, dV, A_o = self.kinematics(t)
        P = self._extended_P(y)
        m_o, d1o, d2o = self._orifice_d(P[self.o_a], P[self.o_b], A_o)
        m_g, d1g, d2g = self._gap_d(P[self.g_a], P[self.g_b])
        Dm_o = d1o[:, None] * self.S_oa + d2o[:, None] * self.S_ob   # (elem x nodes)
        Dm_g = d1g[:, None] * self.S_ga + d2g[:, None] * self.S_gb
        net = self.C_o @ m_o + self.C_g @ m_g
        Dnet = self.C_o @ Dm_o + self.C_g @ Dm_g
        Vn = np.concatenate([V, self.V_port])
        pn = P[:nn]
        rn = self.rho(pn)
        J = np.zeros((self.n_state, self.n_state))
        # dp/dt = B/(rho V) * net - B dV/V ;  d(1/rho)/dp = -1/(rho B)
        Jp = (self.Bm / (rn * Vn))[:, None] * Dnet
        Jp[np.arange(nn), np.arange(nn)] -= net / (rn * Vn)
        J[:nn, :nn] = Jp
        J[nn, :nn] = Dm_o[self.e_lineB]
        J[nn + 1, :nn] = Dm_o[self.e_lineA]
        J[nn + 2, :nn] = Dm_g.sum(axis=0)
        J[nn + 3, :n] = self.kin * np.sin(phi)
        return J

    def stored_mass(self, t, y):
        """Fluid mass in all chambers and port volumes (for the storage check)."""
        _, V, _, _ = self.kinematics(t)
        n = self.n_p
        return float(np.sum(self.rho(y[:n]) * V) + np.sum(self.rho(y[n:n + 2]) * self.V_port))

    def y0(self):
        n = self.n_p
        return np.concatenate([np.full(n, self.p_supply), [self.p_supply, self.p_tank],
                               np.zeros(4)])


def run_b1_scipy(spec: dict, rtol: float = 1e-6, n_dense: int = 20000,
                 atol_p: float = 1.0, jac: str = "analytic",
                 atol_q_scale: float = 1.0) -> dict:
    """Integrate benchmark B1 and return the reported quantities.

    Returns a dict with keys Q_B_lpm, Q_A_lpm, Q_dr_lpm, M_kin_Nm, p_max_bar, wall_s
    (wall time of solve_ivp alone), n_steps, n_fev, n_jev, mass_balance_rel, plus the
    diagnostics storage_rel, n_lu, n_rhs_calls, rtol, jac.
    ``atol_q_scale`` multiplies the quadrature atol (for testing its influence only).
    """
    mdl = B1Model(spec)
    n = mdl.n_p
    t_end, T_rev = mdl.t_end, mdl.T_rev
    t0 = t_end - T_rev
    if t0 < 0:
        raise ValueError("t_end is shorter than one revolution")

    mass_rev = mdl.rho0 * mdl.V_g
    torque_time_rev = (mdl.p_supply - mdl.p_tank) * mdl.V_g / (2.0 * np.pi) * T_rev
    atol = np.concatenate([
        np.full(n + 2, atol_p),
        np.full(3, atol_q_scale * rtol * mass_rev),
        [atol_q_scale * rtol * torque_time_rev],
    ])

    if jac == "analytic":
        kw = dict(jac=mdl.jac)
    elif jac == "fd":
        kw = dict(vectorized=True)
    else:
        raise ValueError("jac must be 'analytic' or 'fd'")

    y0 = mdl.y0()
    tic = time.perf_counter()
    sol = solve_ivp(mdl.rhs, (0.0, t_end), y0, method="BDF", rtol=rtol, atol=atol,
                    dense_output=True, **kw)
    wall = time.perf_counter() - tic
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")

    y_end = sol.y[:, -1]
    y_t0 = sol.sol(t0)
    d = y_end - y_t0
    to_lpm = 60.0e3 / (mdl.rho0 * T_rev)      # kg per revolution -> mean L/min of m/rho0
    Q_B = d[n + 2] * to_lpm
    Q_A = d[n + 3] * to_lpm
    Q_dr = d[n + 4] * to_lpm
    M_kin = d[n + 5] / T_rev

    tt = np.linspace(t0, t_end, n_dense)
    p_dense = sol.sol(tt)[:n]
    in_win = sol.t >= t0
    p_max = max(float(np.max(p_dense)), float(np.max(sol.y[:n, in_win])))

    storage = mdl.stored_mass(t_end, y_end) - mdl.stored_mass(t0, y_t0)

    return {
        "Q_B_lpm": float(Q_B),
        "Q_A_lpm": float(Q_A),
        "Q_dr_lpm": float(Q_dr),
        "M_kin_Nm": float(M_kin),
        "p_max_bar": p_max / 1e5,
        "wall_s": wall,
        "n_steps": int(len(sol.t) - 1),
        "n_fev": int(sol.nfev),
        "n_jev": int(sol.njev),
        "mass_balance_rel": float((Q_B - Q_A - Q_dr) / Q_B),
        "storage_rel": float(storage / d[n + 2]),
        "n_lu": int(sol.nlu),
        "n_rhs_calls": int(mdl.n_calls),
        "rtol": rtol,
        "jac": jac,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default=None, help=f"B1 YAML file (default: {DEFAULT_SPEC})")
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--n-dense", type=int, default=20000)
    ap.add_argument("--jac", choices=["analytic", "fd"], default="analytic")
    args = ap.parse_args(argv)
    res = run_b1_scipy(load_spec(args.spec), rtol=args.rtol, n_dense=args.n_dense,
                       jac=args.jac)
    print(json.dumps(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
