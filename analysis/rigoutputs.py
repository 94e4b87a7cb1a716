"""The outputs of a rig (``analysis.rig.Rig``'s part that reads the spec's ``outputs:``,
``meters:``, ``losses:`` and ``ripple:``): which model quadrature or output each role is,
with its sign and the SI unit of its cycle mean, and the list of everything a periodic run
averages.

Roles (``outputs:``): ``Q_high`` (flow at the high-pressure port: into the unit for a motor,
out of it for a pump), ``Q_low``, ``Q_drain``, ``torque`` (motor: delivered, pump: taken),
``p_high_port``, ``p_low_port`` (the mean pressures at the unit's ports the efficiencies
use). ``losses: auto``: every quadrature whose name says gap, leak, loss, fric, drag, churn,
visc or dissip, and every declared output whose name says loss (a power), under the unit's
instance (``loss_scope``, default the first part of Q_high's name), each its own column
(elements of a vector summed).
"""
from __future__ import annotations

import re

from .rigderive import connection_sets, node_of
from .rigspec import LOSS_OUTPUT, LOSS_QUAD, _UNIT_OF_MEAN, _closest, _display

__all__ = ["RigOutputs"]


class RigOutputs:
    """Mixin of :class:`analysis.rig.Rig`: set up from the spec and the built model
    (``self.model``, ``self.spec``, ``self.names``, ``self.rho_name``, ``self.unit``,
    ``self.err``)."""

    def _source(self, src, item):
        """'[-]name' -> (name, sign, is_quad, SI unit of the mean)."""
        m = self.model
        if isinstance(src, dict):
            src = src.get("of")
        if not isinstance(src, str) or not src.strip():
            raise self.err("expected a quadrature or output name", item)
        src = src.strip()
        sign = 1.0
        if src.startswith("-"):
            sign, src = -1.0, src[1:].strip()
        if src in m.quad_names:
            u = m.quad_units[m.quad_names.index(src)]
            return src, sign, True, _UNIT_OF_MEAN.get(u, f"{u}/s")
        if src in m.value_names:
            return src, sign, False, m.value_units[m.value_names.index(src)]
        vec = [n for n in m.quad_names + m.value_names if n.startswith(src + "[")]
        hint = f"; it is a vector: name one element such as {vec[0]}" if vec else \
            _closest(src, m.quad_names + m.value_names)
        raise self.err(f"no quadrature or output {src!r} in the model" + hint, item)

    def _setup_outputs(self):
        s = self.spec.map
        outs = s.get("outputs") or {}
        if not isinstance(outs, dict):
            raise self.err("outputs: {name: quadrature or output}", "outputs")
        for r in ("Q_high", "torque"):
            if r not in outs:
                raise self.err(f"outputs: needs {r} (for the efficiencies)", "outputs")
        self.outputs = {}                # name -> (model name, sign, is_quad, SI unit)
        for k, v in outs.items():
            if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", str(k)):
                raise self.err(f"output name {k!r} must be an identifier", "outputs")
            self.outputs[k] = self._source(v, f"outputs.{k}")
        scope = s.get("loss_scope")
        if scope is None:
            q = self.outputs["Q_high"][0]
            scope = q.split(".")[0] + "." if "." in q else ""
        self.loss_scope = scope
        self._setup_losses(s.get("losses", "auto"))
        self._setup_ripple(s.get("ripple") or {})
        needs_rho = any(v[3] == "kg/s" for v in self.outputs.values()) or any(
            u == "kg/s" for L in self.losses.values() for (_, _, u) in L) or any(
            v[3] == "kg/s" for v in self.ripple.values())
        if needs_rho and self.rho_name not in self.names:
            raise self.err("mass flows need the density parameter rho: (default fluid.rho0, "
                           "not in the model)" + _closest(self.rho_name, self.names), "rho")
        self._setup_port_flows(s.get("meters") or {})
        names = [v[0] for v in self.outputs.values()]
        names += [a for L in self.port_flows.values() for (a, _) in L]
        names += [a for L in self.losses.values() for (a, _, _) in L]
        names += [v[0] for v in self.ripple.values()]
        self.averaged = list(dict.fromkeys(names))

    def _setup_port_flows(self, meters):
        """Flows that components at the unit's ports (a diagnosis candidate's leakage, or
        the line a user added for it) take past the unit's meters: a bench measures in the
        lines, so they count in the role of the port they sit on. ``meters:`` ({role: unit
        port}, e.g. {Q_high: B, Q_low: A, Q_drain: case}) says which port each flow role
        meters; a component outside the unit with a port on that port's connection set and
        an integral ``mass_PORT`` (mass taken at that port, given to the case: the effects
        library's convention) adds with the role's sign."""
        if not isinstance(meters, dict) or set(meters) - {"Q_high", "Q_low", "Q_drain"}:
            raise self.err("meters: {Q_high: PORT, Q_low: PORT, Q_drain: PORT} (the unit's "
                           "ports the flow outputs meter)", "meters")
        for role in meters:
            if role not in self.outputs:
                raise self.err(f"meters: no output {role}", "meters")
        self.port_flows = {k: [] for k in meters}
        c = self.model.flat.circuit
        unit = self.unit
        exposed = c.instance_ports.get(unit, {})
        sets = connection_sets(c)
        for role, uport in meters.items():
            node = node_of(sets, exposed.get(uport))
            for ref in sorted(node):
                comp, port = ref.rsplit(".", 1)
                q = f"{comp}.mass_{port}"
                if not comp.startswith(unit + ".") and q in self.model.quad_names:
                    self.port_flows[role].append((q, self.outputs[role][1]))

    def _auto_losses(self):
        """losses: auto - quadratures and declared outputs under the loss scope whose names
        say they are losses, one group per component variable (vector elements summed)."""
        m = self.model
        used = {v[0] for v in self.outputs.values()}
        scope = self.loss_scope
        groups: dict = {}
        for n in m.quad_names:
            base = re.sub(r"\[\d+\]$", "", n)
            if n in used or not base.startswith(scope) or not LOSS_QUAD.search(
                    base[len(scope):]):
                continue
            groups.setdefault(("q", base), []).append(n)
        outputs = {o.name for o in m.flat.outputs}
        covered = {b.rsplit(".", 1)[0] for (_, b) in groups}
        for n in m.value_names:
            base = re.sub(r"\[\d+\]$", "", n)
            last = base.rsplit(".", 1)[-1]
            comp = base.rsplit(".", 1)[0]
            if base not in outputs or n in used or not base.startswith(scope) or \
                    not LOSS_OUTPUT.search(last) or comp in covered:
                continue
            groups.setdefault(("v", base), []).append(n)
        return groups

    def _setup_losses(self, lo):
        self.losses = {}                 # name -> list of (model name, is_quad, SI unit), summed
        if lo in ("auto", True, None):
            for (_kind, base), members in self._auto_losses().items():
                src = [(name, q, u) for name, _, q, u in
                       (self._source(x, "losses") for x in members)]
                self.losses[self._loss_name(base, src[0][2])] = src
        elif lo in (False, "none"):
            pass
        elif isinstance(lo, dict):
            for k, v in lo.items():
                vs = v if isinstance(v, list) else [v]
                self.losses[str(k)] = [(a, q, u) for a, sgn, q, u in
                                       (self._source(x, f"losses.{k}") for x in vs)]
        else:
            raise self.err("losses: auto, none or {name: quadrature or output}", "losses")

    def _setup_ripple(self, rp):
        if not isinstance(rp, dict) or set(rp) - {"torque", "flow"}:
            raise self.err("ripple: {torque: OUTPUT, flow: OUTPUT}", "ripple")
        self.ripple = {}
        for k, v in rp.items():
            name, sign, q, u = self._source(v, f"ripple.{k}")
            if q:
                raise self.err(f"ripple.{k}: an instantaneous output, not a quadrature", "ripple")
            self.ripple[k] = (name, sign, q, u)

    def _loss_name(self, base, unit):
        f, du, _ = _display(unit)
        prefix = {"L/min": "Q_loss_", "N*m": "M_loss_", "kW": "P_loss_"}.get(du, "loss_")
        rest = base[len(self.loss_scope):]
        comp, var = (rest.rsplit(".", 1) + [""])[:2] if "." in rest else (rest, "")
        plain = {"Q_loss_": ("mass", "m", "Q"), "P_loss_": ("P_loss",)}.get(prefix, ())
        nm = prefix + comp.replace(".", "_") + ("" if var in plain or not var else "_" + var)
        nm = re.sub(r"[^A-Za-z0-9_]", "_", nm)
        k, i = nm, 2
        while k in self.losses:
            k, i = f"{nm}_{i}", i + 1
        return k

