"""How well the data pin the calibrated parameters down: the final population's spread and,
linearised at the optimum, the standard deviations and correlations from the residual
Jacobian (``identifiability``)."""
from __future__ import annotations

import numpy as np


def parameter_spread(problem, E, track, stages, stage_results, ti, pts):
    """Per parameter: final-population spread (std, min, max) of the stage that fitted it,
    and (``identifiability``) the linearised standard deviation from the residual Jacobian
    at the optimum, the correlations, and whether the data pin the parameter down."""
    params = problem.parameters
    theta = np.asarray(track["theta"], float)
    out = {"parameters": {}, "stages": []}
    for stage, sr in zip(stages, stage_results):
        pop = np.asarray(sr["jobs"][ti]["population"]["X"], float)
        for i in ([] if stage.refine_only else stage.free):
            ps = params[i]
            col = pop[:, i]
            out["parameters"][ps.name] = {
                "value": float(theta[i]), "population_std": float(col.std()),
                "population_min": float(col.min()), "population_max": float(col.max()),
                "stage": stage.name}
        if not problem.identifiability:
            continue
        out["stages"].append(_linearised(E, track["points"], theta, stage, params, pts, out))
    return out


def _linearised(E, points, theta, stage, params, pts, out):
    free = stage.free
    h = np.array([1e-3 * (params[i].upper - params[i].lower) for i in free])
    reqs = []
    for a, i in enumerate(free):
        for sgn in (1, -1):
            th = theta.copy()
            th[i] = np.clip(th[i] + sgn * h[a], params[i].lower, params[i].upper)
            reqs += [(th, k) for k in points]
    reqs += [(theta, k) for k in points]
    res = E.evaluate(reqs, effs=stage.effs)
    npnt = len(points)

    def resid(block):
        r = []
        for k, rr in zip(points, block):
            for e in stage.effs:
                exp = getattr(pts[k], e)
                if exp is not None:
                    r.append((rr[e] - exp) / exp)
        return np.array(r)

    r0 = resid(res[-npnt:])
    J = []
    for a, i in enumerate(free):
        rp = resid(res[2 * a * npnt:(2 * a + 1) * npnt])
        rm = resid(res[(2 * a + 1) * npnt:(2 * a + 2) * npnt])
        thp = min(theta[i] + h[a], params[i].upper)
        thm = max(theta[i] - h[a], params[i].lower)
        J.append((rp - rm) / (thp - thm))
    J = np.array(J).T                       # residuals x parameters
    N, k = J.shape
    rng = np.array([params[i].upper - params[i].lower for i in free])
    Js = J * rng                            # per unit of the bounds' span
    sv = np.linalg.svd(Js, compute_uv=False) if N else np.zeros(0)
    rank = int(np.sum(sv > 1e-8 * (sv[0] if len(sv) else 1)))
    rec = {"stage": stage.name, "residuals": N, "parameters": [params[i].name for i in free],
           "rms_residual": float(np.sqrt(np.mean(r0 ** 2))) if N else None,
           "singular_values": sv.tolist(), "rank": rank,
           "condition": float(sv[0] / sv[-1]) if len(sv) and sv[-1] > 0 else float("inf")}
    rec["jacobian"] = J.tolist()
    if N >= k and rank == k:
        # spread per unit of measurement noise: std(theta) = sigma * sqrt(diag((J'J)^-1))
        unit_cov = np.linalg.inv(J.T @ J)
        rec["std_per_unit_noise"] = np.sqrt(np.diag(unit_cov)).tolist()
    if N > k and rank == k:
        s2 = float(np.sum(r0 ** 2) / (N - k))
        cov = s2 * np.linalg.inv(J.T @ J)
        std = np.sqrt(np.diag(cov))
        corr = cov / np.outer(std, std)
        rec["correlation"] = corr.tolist()
        for a, i in enumerate(free):
            d = out["parameters"].setdefault(params[i].name, {})
            d["std"] = float(std[a])
            d["rel_std"] = float(std[a] / abs(theta[i])) if theta[i] else float("inf")
            d["identifiable"] = bool(d["rel_std"] < 0.1 and max(
                abs(corr[a, b]) for b in range(k) if b != a) < 0.99 if k > 1 else
                d["rel_std"] < 0.1)
    else:
        why = (f"{N} residuals for {k} parameters" if N <= k else
               f"the residuals depend on only {rank} combination(s) of the {k} parameters")
        rec["note"] = f"no linearised spread: {why}"
        for i in free:
            d = out["parameters"].setdefault(params[i].name, {})
            d["identifiable"] = False if rank < k else None
    return rec
