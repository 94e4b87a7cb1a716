"""The top-level netlist's own settings: ``name:``, ``description:``, ``simulation:`` (with the
``simulation.KEY`` overlays) and ``plots:``, checked and written into the circuit."""
from __future__ import annotations

from hydrospice.ports.errors import HydrospiceError, NetlistError
from hydrospice.ports.units import parse_quantity

from .circuit import SIMULATION_DEFAULTS, SIMULATION_UNITS, Circuit, Mark
from .netlist_scope import NUMBER, Scope, check_exponents, closest, describe
from .yamlmarks import imark, kmark, vmark

#: allowed values of the string simulation settings
SIMULATION_CHOICES = {"solver": ("auto", "idas", "cvodes"), "init": ("fixed", "steady")}


def top_settings(circuit: Circuit, doc, scope: Scope, sim_ovs: list):
    """Name, description, simulation settings and plots of the top-level netlist."""
    if "name" in doc:
        nm = vmark(doc, "name", doc.mark)
        if not isinstance(doc["name"], str) or not doc["name"].strip():
            raise nm.error(NetlistError, f"name: must be a string, got "
                                         f"{describe(doc['name'])}", item="name")
        circuit.name = doc["name"].strip()
    if "description" in doc and not isinstance(doc["description"], (str, type(None))):
        raise vmark(doc, "description", doc.mark).error(
            NetlistError, "description: must be a string", item="description")
    _simulation(circuit, doc, scope, sim_ovs)
    _plots(circuit, doc)


def _simulation(circuit: Circuit, doc, scope: Scope, sim_ovs: list):
    sim = doc.get("simulation")
    sm = vmark(doc, "simulation", doc.mark)
    entries: dict[str, tuple] = {}
    if sim is not None:
        if not isinstance(sim, dict):
            raise sm.error(NetlistError, "simulation: must be a mapping such as "
                                         "{t_end: 0.3 s, rtol: 1e-6}", component="simulation")
        for k, v in sim.items():
            km = kmark(sim, k, sm)
            if k not in SIMULATION_DEFAULTS:
                raise km.error(NetlistError, "unknown simulation setting"
                               + closest(k, SIMULATION_DEFAULTS), component="simulation",
                               item=str(k))
            entries[k] = (v, vmark(sim, k, km))
    for ov in sim_ovs:
        k = ov.parts[1]
        if k not in SIMULATION_DEFAULTS:
            raise ov.err("unknown simulation setting" + closest(k, SIMULATION_DEFAULTS),
                         component="simulation", item=k)
        entries[k] = (ov.value, ov.value_mark)
    marks = {}
    for k, (raw, mark) in entries.items():
        v, origin, note = scope.resolve(raw, mark, "simulation", k)
        circuit.simulation[k] = sim_value(k, v, origin, note)
        marks[k] = origin
    if circuit.simulation["t_end"] <= circuit.simulation["t_start"]:
        m = marks.get("t_end") or marks.get("t_start") or sm
        raise m.error(NetlistError, f"t_end ({circuit.simulation['t_end']:g} s) must be after "
                                    f"t_start ({circuit.simulation['t_start']:g} s)",
                      component="simulation", item="t_end")


def _plots(circuit: Circuit, doc):
    plots = doc.get("plots")
    plm = vmark(doc, "plots", doc.mark)
    if plots is None:
        return
    if isinstance(plots, str):
        plots = [plots]
    if not isinstance(plots, list):
        raise plm.error(NetlistError, "plots: must be a list of variable names such as "
                                      "vol.p", item="plots")
    names = list(circuit.components)
    for i, p in enumerate(plots):
        m = imark(plots, i, plm)
        if not isinstance(p, str) or not p.strip():
            raise m.error(NetlistError, f"a plot is a variable name such as vol.p, got "
                                        f"{describe(p)}", item="plots")
        p = p.strip()
        if not any(p.startswith(n + ".") for n in names):
            head = p.rsplit(".", 1)[0] if "." in p else p
            raise m.error(NetlistError, f"plot {p!r} names no component"
                          + closest(head, names, "components"), item="plots")
        circuit.plots.append(p)


def sim_value(key: str, raw, mark: Mark, note: str):
    """One simulation setting, checked against the kind of its default."""
    default = SIMULATION_DEFAULTS[key]

    def bad(msg):
        return mark.error(NetlistError, msg + note, component="simulation", item=key)

    if isinstance(default, bool):
        if not isinstance(raw, bool):
            raise bad(f"expected true or false, got {describe(raw)}")
        return raw
    if isinstance(default, int):
        return _sim_int(key, raw, bad)
    if isinstance(default, float):
        return _sim_float(key, raw, mark, bad)
    if isinstance(default, str):
        choices = SIMULATION_CHOICES.get(key)
        if not isinstance(raw, str) or (choices and raw not in choices):
            want = f"one of {', '.join(choices)}" if choices else "a string"
            raise bad(f"expected {want}, got {describe(raw)}")
        return raw
    return raw


def _sim_int(key: str, raw, bad) -> int:
    v = raw
    if isinstance(v, str) and NUMBER.match(v.strip()):
        v = float(v)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or \
            (isinstance(v, float) and not v.is_integer()):
        raise bad(f"expected an integer, got {describe(raw)}")
    v = int(v)
    if key == "n_out" and v < 2:
        raise bad(f"expected at least 2 output points, got {v}")
    if v < 0:
        raise bad(f"expected a non-negative integer, got {v}")
    return v


def _sim_float(key: str, raw, mark: Mark, bad) -> float:
    if isinstance(raw, str):
        check_exponents(raw, mark, "simulation", key)
    try:
        v = parse_quantity(raw, SIMULATION_UNITS.get(key, "1"))
    except HydrospiceError as e:
        raise bad(e.message) from None
    if key in ("rtol", "atol") and v <= 0:
        raise bad(f"expected a positive tolerance, got {v:g}")
    if key in ("max_step", "t_end") and v < 0:
        raise bad(f"expected a non-negative time, got {v:g} s")
    return v
