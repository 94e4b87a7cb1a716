"""A rig spec derived from the built circuit, for a rig netlist that has none.

The derivation walks the circuit's structure, never its names: the unit is the sub-netlist
instance that holds the one chamber set (``bentaxis.ChamberSet`` or
``VariableChamberSet``); its exposed ports ``A``, ``B``, ``case`` and ``shaft`` (the interface
every bent-axis unit file declares, ``ports:``) are followed to their connection sets:

* the flows: the component behind each hydraulic port of the unit must be a flow meter (an
  integral ``mass`` of the mass passed from its port ``a`` to ``b``): ``Q_high`` is the mass
  into the unit at B, ``Q_low`` the mass out of it at A, ``Q_drain`` out of the case port,
  each with the sign its orientation gives;
* the port pressures: the pressure of those meters' ports (``p_high_port`` at B,
  ``p_low_port`` at A);
* the pressures of the point: from each port's connection set through two-port elements
  (ports ``a`` and ``b``: lines, orifices, hoses, meters) to a pressure source
  (``hydraulic.PressureSource``) whose parameter ``p`` is set - B's as ``p_high``, A's as
  ``p_low`` (mode motor; a pump point runs the same rig with A high: ``Rig.quadrant``);
* the speed and the torque: the speed source (``mechanical.SpeedSource``) on the shaft's
  connection set: its ``w0`` and the torque through its port there (> 0: delivered by a
  motor);
* the displacement: the chamber set's ``beta`` when it is a parameter, else the plate's
  ``beta0`` (a variable unit), law sin, its netlist value as the maximum.

What cannot be found is reported in one line naming what was looked for and where; a rig
that does not have this layout gets a spec written by hand (``analysis.rigspec``).
"""
from __future__ import annotations

from .rigspec import MapError

__all__ = ["derive_map", "case_source", "connection_sets", "node_of"]

CHAMBER_TYPES = ("bentaxis.ChamberSet", "bentaxis.VariableChamberSet")
SOURCE_TYPES = ("hydraulic.PressureSource",)
SPEED_TYPES = ("mechanical.SpeedSource",)


def connection_sets(circuit) -> list[set]:
    """The circuit's connection sets: its connections merged where they share a port (a
    ``connect:`` key and a ``connections:`` line on the same port are one node)."""
    merged: list[set] = []
    for cn in circuit.connections:
        s = set(cn.ports)
        for m in [m for m in merged if m & s]:
            s |= m
            merged.remove(m)
        merged.append(s)
    return merged


def node_of(sets, ref) -> set:
    """The connection set holding port ``ref`` (just the port when it is unconnected)."""
    return next((s for s in sets if ref in s), {ref})


class _Walk:
    def __init__(self, circuit, model, file):
        self.c, self.m, self.file = circuit, model, file
        self.types = {n: s.instance.type_name for n, s in circuit.components.items()}
        self.sets = connection_sets(circuit)

    def err(self, msg):
        stem = self.file.rsplit("/", 1)[-1].rsplit(".", 1)[0]
        return MapError(f"no map spec for this rig, and it cannot be derived from the circuit "
                        f"({msg}): add a map: block or a file {stem}_map.yaml beside it "
                        "(netlist: ..., map: {speed: ..., p_high: ..., outputs: {Q_high: ..., "
                        "torque: ...}}); see hydrospice.analysis.rigspec", file=self.file)

    def node(self, ref):
        return node_of(self.sets, ref)

    def unit(self):
        ch = [n for n, t in self.types.items() if t in CHAMBER_TYPES]
        if len(ch) != 1:
            raise self.err(f"expected one bent-axis chamber set, found {ch or 'none'}")
        unit = ch[0].rsplit(".", 1)[0] if "." in ch[0] else ""
        ports = (getattr(self.c, "instance_ports", None) or {}).get(unit)
        if not unit or not ports:
            raise self.err(f"the chamber set {ch[0]} is not inside a unit sub-netlist with "
                           "exposed ports")
        missing = [p for p in ("A", "B", "case", "shaft") if p not in ports]
        if missing:
            raise self.err(f"the unit {unit} exposes no port {', '.join(missing)}")
        return unit, ch[0], ports

    def meter(self, inner, into_unit, what):
        """'[-]comp.mass' of the meter behind a unit port: the mass INTO the unit there
        (``into_unit``) or out of it."""
        comp, port = inner.rsplit(".", 1)
        q = f"{comp}.mass"
        if q not in self.m.quad_names or port not in ("a", "b"):
            raise self.err(f"{what}: the unit's port is {inner}, not a flow meter's port a or b "
                           "with an integral mass")
        enters = port == "a"              # mass passed a -> b: into the unit when a is outside
        return q if enters == into_unit else f"-{q}"

    def source_behind(self, inner, unit, what):
        seen, frontier = {unit.split(".")[0]}, [self.node(inner)]
        while frontier:
            node = frontier.pop()
            for ref in sorted(node):
                comp, port = ref.rsplit(".", 1)
                if comp.startswith(unit + ".") or comp in seen:
                    continue
                seen.add(comp)
                if self.types.get(comp) in SOURCE_TYPES:
                    return f"{comp}.p"
                ports = self.c.components[comp].instance.ports() if comp in self.c.components \
                    else {}
                if set(ports) == {"a", "b"}:
                    frontier.append(self.node(f"{comp}.{'b' if port == 'a' else 'a'}"))
        raise self.err(f"no pressure source found behind the unit's port {what}")

    def speed_source(self, inner, unit):
        for ref in sorted(self.node(inner)):
            comp = ref.rsplit(".", 1)[0]
            if self.types.get(comp) in SPEED_TYPES and not comp.startswith(unit + "."):
                return comp, ref
        raise self.err("no speed source (mechanical.SpeedSource) on the unit's shaft")


def derive_map(circuit, model, file="<rig>") -> dict:
    """The ``map:`` section of a rig spec for the built rig (see the module docstring)."""
    w = _Walk(circuit, model, file)
    unit, chambers, ports = w.unit()
    dyno, flange = w.speed_source(ports["shaft"], unit)
    names = set(model.param_names)
    outputs = {"Q_high": w.meter(ports["B"], True, "B"),
               "Q_low": w.meter(ports["A"], False, "A"),
               "Q_drain": w.meter(ports["case"], False, "case"),
               "torque": f"{flange}.tau"}
    for role, port in (("p_high_port", "B"), ("p_low_port", "A")):
        if f"{ports[port]}.p" in model.value_names:
            outputs[role] = f"{ports[port]}.p"
    spec = {"mode": "motor", "speed": f"{dyno}.w0",
            "p_high": w.source_behind(ports["B"], unit, "B"),
            "p_low": w.source_behind(ports["A"], unit, "A"),
            "outputs": outputs, "meters": {"Q_high": "B", "Q_low": "A", "Q_drain": "case"},
            "losses": "auto"}
    if f"{chambers}.beta" in names:
        spec["displacement"] = {"param": f"{chambers}.beta", "law": "sin"}
    else:
        plates = [n for n in names if n.startswith(unit + ".") and n.endswith(".beta0")]
        if len(plates) == 1:
            spec["displacement"] = {"param": plates[0], "law": "sin"}
    return spec


def case_source(circuit, model) -> str | None:
    """The parameter of the pressure source behind the unit's case port, or None."""
    try:
        w = _Walk(circuit, model, "<rig>")
        unit, _, ports = w.unit()
        return w.source_behind(ports["case"], unit, "case")
    except MapError:
        return None
