"""One component (or medium) of a netlist: its type looked up, its parameters, start values and
medium resolved (as written, then overlaid), checked, and added through :meth:`Circuit.add`;
an error of the component class is reported where the offending value was written."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydrospice.components import lookup
from hydrospice.ports.errors import HydrospiceError, NetlistError

from .circuit import Circuit, Mark
from .netlist_scope import NAME, NUMBER, Scope, check_exponents, closest, describe
from .yamlmarks import kmark, one_line, vmark


@dataclass
class _Values:
    """A component's values as resolved, with (mark, note) of where each was written."""
    fluid_mark: Mark
    params: dict[str, Any] = field(default_factory=dict)
    pinfo: dict[str, tuple[Mark, str]] = field(default_factory=dict)
    start: dict[str, Any] | None = None
    sinfo: dict[str, tuple[Mark, str]] = field(default_factory=dict)
    fluid: str = "fluid"

    def set_start(self, scope: Scope, var: str, raw, mark: Mark, flat: str):
        v, origin, note = scope.resolve(raw, mark, flat, f"start.{var}")
        self.start[var] = v
        self.sinfo[var] = (origin, note)

    def set_param(self, scope: Scope, k: str, raw, mark: Mark, flat: str):
        v, origin, note = scope.resolve(raw, mark, flat, k)
        self.params[k] = v
        self.pinfo[k] = (origin, note)


def add_component(circuit: Circuit, scope: Scope, name: str, flat: str, spec, km: Mark,
                  ovs: list, medium: bool):
    """Resolve a component's (or medium's) values and add it -> (class, medium name, mark)."""
    tname, cls = _type(spec, km, ovs, flat, medium)
    decl = cls.parameters()
    vals = _Values(fluid_mark=km)
    _spec_values(vals, scope, spec, km, flat, tname, decl, medium)
    _overlay_values(vals, scope, ovs, name, flat, tname, decl, medium)
    _check_values(vals, flat, tname, decl)
    if flat in circuit.components:
        raise km.error(NetlistError, "duplicate component name (already used by a "
                                     "medium or component)", component=flat)
    try:
        circuit.add(flat, tname, start=vals.start, fluid=vals.fluid, mark=km, **vals.params)
    except HydrospiceError as e:
        raise _where(e, vals, km, flat) from None
    except Exception as e:   # a bug in the component class: still name where it was used
        raise km.error(NetlistError, f"component type {tname} failed to build "
                                     f"({type(e).__name__}: {one_line(e)})",
                       component=flat) from e
    return cls, vals.fluid, vals.fluid_mark


def _type(spec, km: Mark, ovs: list, flat: str, medium: bool):
    """The (possibly overlaid) type name and its class."""
    tname = spec.get("type")
    tmark = vmark(spec, "type", km)
    for ov in ovs:
        if ov.parts == ("type",):
            tname, tmark = ov.value, ov.value_mark
    if "type" not in spec and tname is None:
        raise km.error(NetlistError, "missing `type:` (a component type such as "
                                     "hydraulic.Orifice)", component=flat, item="type")
    if not isinstance(tname, str):
        raise tmark.error(NetlistError, f"type must be a component type name, got "
                                        f"{describe(tname)}", component=flat, item="type")
    try:
        cls = lookup(tname)
    except HydrospiceError as e:
        raise tmark.error(NetlistError, e.message, component=flat, item="type") from None
    is_medium = getattr(cls, "kind", "component") == "medium"
    if medium and not is_medium:
        raise tmark.error(NetlistError, f"{tname} is not a medium (fluid model)",
                          component=flat, item="type")
    if not medium and is_medium:
        raise tmark.error(NetlistError, f"{tname} is a medium: define it under fluid: or "
                                        "media: and refer to it with fluid: NAME",
                          component=flat, item="type")
    return tname, cls


def _spec_values(vals: _Values, scope: Scope, spec, km: Mark, flat: str, tname: str, decl,
                 medium: bool):
    """The values written in the component's entry."""
    for k, raw in spec.items():
        kmk, vmk = kmark(spec, k, km), vmark(spec, k, km)
        if k == "type":
            continue
        if not isinstance(k, str):
            raise kmk.error(NetlistError, f"parameter names are strings, got {describe(k)}",
                            component=flat)
        if k == "start" and not medium:
            if not isinstance(raw, dict):
                raise vmk.error(NetlistError, "start: must be a mapping of variable: value "
                                              "(e.g. {p: 1 bar})", component=flat,
                                item="start")
            vals.start = {}
            for sk, sv in raw.items():
                skm = kmark(raw, sk, vmk)
                if not isinstance(sk, str):
                    raise skm.error(NetlistError, "start: keys are variable names",
                                    component=flat, item="start")
                vals.set_start(scope, sk, sv, vmark(raw, sk, skm), flat)
        elif k == "fluid" and not medium:
            if not isinstance(raw, str) or not NAME.match(raw):
                raise vmk.error(NetlistError, f"fluid: names a medium (fluid or a name under "
                                              f"media:), got {describe(raw)}",
                                component=flat, item="fluid")
            vals.fluid, vals.fluid_mark = raw, vmk
        else:
            if k not in decl:
                raise kmk.error(NetlistError, f"unknown parameter of {tname}"
                                + closest(k, decl, "parameters"), component=flat, item=k)
            vals.set_param(scope, k, raw, vmk, flat)


def _overlay_values(vals: _Values, scope: Scope, ovs: list, name: str, flat: str, tname: str,
                    decl, medium: bool):
    """The overlays of this component (``NAME.PARAM``, ``NAME.start.VAR``, ``NAME.fluid``)."""
    for ov in ovs:
        rest = ov.parts
        if rest == ("type",):
            continue
        if rest[0] == "start" and not medium:
            if len(rest) < 2:
                raise ov.err("expected NAME.start.VARIABLE")
            vals.start = dict(vals.start or {})
            vals.set_start(scope, ".".join(rest[1:]), ov.value, ov.value_mark, flat)
        elif rest == ("fluid",) and not medium:
            if not isinstance(ov.value, str) or not NAME.match(ov.value):
                raise ov.value_mark.error(NetlistError, f"fluid: names a medium, got "
                                                        f"{describe(ov.value)}",
                                          component=flat, item="fluid")
            vals.fluid, vals.fluid_mark = ov.value, ov.value_mark
        elif len(rest) == 1:
            k = rest[0]
            if k not in decl:
                raise ov.err(f"unknown parameter of {tname}" +
                             closest(k, decl, "parameters"), component=flat, item=k)
            vals.set_param(scope, k, ov.value, ov.value_mark, flat)
        else:
            raise ov.err(f"{flat} is a {tname}: expected {name}.PARAMETER, not "
                         f"{name}.{'.'.join(rest)}", component=flat)


def _check_values(vals: _Values, flat: str, tname: str, decl):
    params = vals.params
    for k, v in list(params.items()):
        p = decl[k]
        # structural integers: a number PyYAML kept as text ("1e1", "7") is a number too
        if p.structural and isinstance(p.default, int) and not isinstance(p.default, bool) \
                and isinstance(v, str) and NUMBER.match(v.strip()):
            params[k] = float(v)
        if not p.structural:
            for el in (v if isinstance(v, list) else [v]):
                if isinstance(el, str):
                    check_exponents(el, vals.pinfo[k][0], flat, k)
        if k in ("name", "type_name", "mark"):
            raise vals.pinfo[k][0].error(NetlistError, f"parameter {k!r} of {tname} cannot be "
                                                       "set from a netlist (the name is reserved "
                                                       "by Circuit.add)", component=flat, item=k)
    for sk, sv in (vals.start or {}).items():
        for el in (sv if isinstance(sv, list) else [sv]):
            if isinstance(el, str):
                check_exponents(el, vals.sinfo[sk][0], flat, f"start.{sk}")


def _where(e: HydrospiceError, vals: _Values, km: Mark, flat: str) -> NetlistError:
    """An error of Circuit.add or the component class, at the value it names."""
    item = e.item
    mark, note = km, ""
    if item in vals.pinfo:
        mark, note = vals.pinfo[item]
    elif isinstance(item, str) and item.startswith("start.") and item[6:] in vals.sinfo:
        mark, note = vals.sinfo[item[6:]]
    elif e.file and e.line is not None and e.file != km.file:
        mark = Mark(e.file, e.line, e.column)
    return NetlistError(e.message + note, file=mark.file, line=mark.line, column=mark.column,
                        component=e.component or flat, item=item)
