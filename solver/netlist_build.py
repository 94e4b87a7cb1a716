"""The netlist builder: a parsed netlist and its overlays -> a flat :class:`Circuit`.

A netlist (or sub-netlist) is built as one scope, in this order (which is also the order of
its error checks): its keys, its plugins, its ``subcircuits:`` definitions, the overlays routed
to its parameters, components and settings, its netlist parameters, its media, its components
(a sub-netlist instance is built as a scope of its own, recursively, its components named
``instance.name``), its connections, closed and exposed ports, and at the top level the
simulation settings and plots.
"""
from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path
from typing import Any

import hydrospice.netlists
from hydrospice.ports.errors import NetlistError

from .circuit import Circuit, Mark
from .netlist_components import add_component
from .netlist_overlays import Ov, merge_ovs
from .netlist_scope import Scope, check_name, closest, describe
from .netlist_settings import top_settings
from .plugins import import_plugin
from .yamlmarks import imark, kmark, mark_of, marked, parse_yaml, read_yaml, vmark, without

#: keys of a netlist file (top level or used as a sub-netlist); ``map:`` is a rig's spec
#: written into its netlist (read by hydrospice.analysis.rigspec; the circuit ignores it)
TOP_KEYS = ("name", "description", "plugins", "parameters", "fluid", "media", "components",
            "subcircuits", "connections", "closed", "ports", "simulation", "plots", "map")
#: keys of an inline sub-netlist definition under ``subcircuits:``
SUBCIRCUIT_KEYS = ("description", "plugins", "parameters", "components", "subcircuits",
                   "connections", "closed", "ports")
#: names a component may not have (they are the first word of overlay paths)
RESERVED_NAMES = ("parameters", "simulation", "fluid", "media")
#: ``netlist: "hydrospice:NAME.yaml"`` names a netlist of the package ``hydrospice.netlists``
BUILTIN_PREFIX = "hydrospice:"


def builtin_dir() -> Path:
    """The folder of the netlists shipped with hydrospice (``hydrospice:NAME.yaml``)."""
    return Path(hydrospice.netlists.__file__).resolve().parent


def netlist_path(ref: str, base_dir: Path) -> Path:
    """The file a ``netlist:`` reference names: ``hydrospice:NAME.yaml``, ``~/...``, absolute,
    or relative to ``base_dir`` (the folder of the file that names it)."""
    if ref.startswith(BUILTIN_PREFIX):
        return builtin_dir() / ref[len(BUILTIN_PREFIX):]
    path = Path(os.path.expanduser(ref))
    return path if path.is_absolute() else base_dir / path


class Builder:
    """Builds one circuit; ``ovs``: the overlays and overrides, in the order given."""

    def __init__(self, ovs: list[Ov]):
        self.ovs = merge_ovs(ovs)
        self.circuit: Circuit | None = None
        self.docs: dict[str, Any] = {}               # real path -> parsed sub-netlist file
        self.stack: list[tuple] = []                 # the instances being built (cycles)
        self.stack_labels: list[str] = []
        self.media: dict[str, Mark] = {}             # medium name -> where defined
        self.media_ovs: dict[str, list] = {}         # medium name -> [(rest parts, Ov)]
        self.fluid_uses: list[tuple[str, str, Mark]] = []

    # ------------------------------------------------------------------ entry
    def build(self, text: str, file: str, base_dir: Path) -> Circuit:
        doc = parse_yaml(text, file, allow_recursion=True)
        stem = Path(file).stem
        self.circuit = Circuit(name=stem if file != "<string>" and stem else "circuit",
                               file=file)
        self.stack.append(("file", os.path.realpath(file)))
        self.stack_labels.append(file)
        self.circuit.ports = self._scope(doc, file, base_dir, "", {}, self.ovs, top=True,
                                         kind="file")
        for name, ovs in self.media_ovs.items():
            _, ov = ovs[0]
            raise ov.err(f"no medium named {name!r}" +
                         closest(name, self.media, "media"))
        for comp, medium, mark in self.fluid_uses:
            if medium not in self.media and medium != "fluid":
                raise mark.error(NetlistError, f"unknown medium {medium!r}"
                                 + closest(medium, ["fluid", *self.media], "media"),
                                 component=comp, item="fluid")
        return self.circuit

    # ------------------------------------------------------------------ a (sub-)netlist
    def _scope(self, doc, file, base_dir: Path, prefix: str, inst_params: dict, ovs: list,
               *, top: bool, kind: str, chain: list | None = None, inst_mark: Mark | None = None,
               label: str | None = None) -> dict[str, str]:
        """Build one netlist (``kind`` "file") or inline sub-netlist ("subckt") whose
        components are named ``prefix + name`` -> its exposed ports."""
        inst = prefix[:-1] if prefix else None
        doc = self._document(doc, file, kind, inst, inst_mark)
        self._plugins(doc, base_dir)          # plugins first: they register component types
        chain = list(chain or [])
        subs = doc.get("subcircuits")
        if subs is not None:
            self._check_subcircuits(subs, vmark(doc, "subcircuits", doc.mark), inst)
            chain.append((subs, file))
        scope = Scope(file, base_dir, prefix, chain)
        comps = doc.get("components")
        comps_mark = vmark(doc, "components", doc.mark)
        if comps is None:
            comps = {}
        if not isinstance(comps, dict):
            raise comps_mark.error(NetlistError, f"components: must be a mapping of name: "
                                                 f"{{type: ..., parameters}}, got "
                                                 f"{describe(comps)}", component=inst)
        p_ovs, sim_ovs, comp_ovs = self._route(ovs, comps, top, inst)
        self._parameters(doc, scope, inst_params, p_ovs, inst, label or file)
        self._media(doc, scope)    # media are global: the first definition of a name wins
        table = self._components(scope, comps, comps_mark, comp_ovs, inst)
        self._connections(doc, scope, table, inst)
        self._closed(doc, scope, table, inst)
        exposed = self._exposed(doc, scope, table, inst)
        if top:
            top_settings(self.circuit, doc, scope, sim_ovs)
        return exposed

    def _document(self, doc, file, kind: str, inst, inst_mark: Mark | None):
        """The netlist mapping (an empty file is an empty netlist), its keys checked."""
        if doc is None:
            doc = marked(mark=Mark(file, 1, 1))
        if not isinstance(doc, dict):
            what = "a netlist" if kind == "file" else "sub-netlist definition"
            raise mark_of(doc, inst_mark or Mark(file, 1, 1)).error(
                NetlistError, f"{what} must be a mapping of keys such as components:, "
                              f"connections:, got {describe(doc)}", component=inst)
        allowed = TOP_KEYS if kind == "file" else SUBCIRCUIT_KEYS
        for k in doc:
            if not isinstance(k, str) or k not in allowed:
                what = "top-level key" if kind == "file" else "key of a sub-netlist definition"
                raise kmark(doc, k, doc.mark).error(
                    NetlistError, f"unknown {what} {k!r}" + closest(k, allowed), component=inst)
        return doc

    def _route(self, ovs: list, comps: dict, top: bool, inst):
        """This scope's overlays -> (netlist parameters, simulation, {component: overlays});
        the media's go to ``self.media_ovs``."""
        p_ovs, sim_ovs, comp_ovs = [], [], {}
        for ov in ovs:
            head = ov.parts[0]
            if head == "parameters":
                if len(ov.parts) != 2:
                    raise ov.err("expected parameters.NAME")
                p_ovs.append(ov)
            elif head == "simulation":
                if not top:
                    raise ov.err("simulation settings belong to the top-level netlist")
                if len(ov.parts) != 2:
                    raise ov.err("expected simulation.KEY")
                sim_ovs.append(ov)
            elif head in ("fluid", "media") and top:
                rest = ov.parts[1:] if head == "fluid" else ov.parts[2:]
                mname = "fluid" if head == "fluid" else (ov.parts[1] if len(ov.parts) > 1 else "")
                if len(rest) != 1:
                    raise ov.err("expected fluid.PARAM or media.NAME.PARAM")
                self.media_ovs.setdefault(mname, []).append((rest, ov))
            elif head in comps:
                if len(ov.parts) < 2:
                    raise ov.err(f"{head} is a component: expected {head}.PARAM")
                comp_ovs.setdefault(head, []).append(replace(ov, parts=ov.parts[1:]))
            else:
                names = [*comps, "parameters"] + (["simulation", "fluid", "media"] if top else [])
                scope_txt = f" in sub-netlist {inst}" if inst else ""
                raise ov.err(f"no component {head!r}{scope_txt}" + closest(head, names))
        return p_ovs, sim_ovs, comp_ovs

    def _parameters(self, doc, scope: Scope, inst_params: dict, p_ovs: list, inst, label):
        """Netlist parameters: defaults, then the instance's values, then overlays."""
        params = doc.get("parameters")
        pmark = vmark(doc, "parameters", doc.mark)
        if params is not None:
            if not isinstance(params, dict):
                raise pmark.error(NetlistError, f"parameters: must be a mapping of name: value, "
                                                f"got {describe(params)}", component=inst)
            for k, v in params.items():
                km = kmark(params, k, pmark)
                check_name(k, km, "netlist parameter", inst)
                if isinstance(v, dict):
                    raise vmark(params, k, km).error(
                        NetlistError, "a netlist parameter is a number, a quantity string or a "
                                      "list, not a mapping", component=inst, item=k)
                scope.params[k] = (v, vmark(params, k, km))
        for k, (v, vm, km) in inst_params.items():
            if k not in scope.params:
                raise km.error(NetlistError, f"unknown parameter of sub-netlist {label}"
                               + closest(k, scope.params, "netlist parameters"),
                               component=inst, item=k)
            scope.params[k] = (v, vm)
        for ov in p_ovs:
            k = ov.parts[1]
            if k not in scope.params:
                raise ov.err(f"no netlist parameter {k!r}" +
                             closest(k, scope.params, "netlist parameters"))
            scope.params[k] = (ov.value, ov.value_mark)

    def _components(self, scope: Scope, comps: dict, comps_mark: Mark, comp_ovs: dict, inst):
        """Add the components -> {local name: ("comp", class | "sub", exposed ports, mark)}."""
        table: dict[str, tuple] = {}
        pending_connect: list = []
        for name, spec in comps.items():
            km = kmark(comps, name, comps_mark)
            check_name(name, km, "component", inst)
            if name in RESERVED_NAMES:
                raise km.error(NetlistError, f"{name!r} is a reserved name (overlay paths start "
                                             f"with {', '.join(RESERVED_NAMES)}); rename the "
                                             "component", component=scope.who(name))
            if isinstance(spec, dict) and "connect" in spec:
                # `connect: {port: other.port}` inside a component: its connections on the
                # same line (a library effect added to a unit is one line)
                pending_connect.append((name, spec["connect"], vmark(spec, "connect", km)))
                spec = without(spec, "connect")
            table[name] = self._component(scope, name, spec, km, vmark(comps, name, km),
                                          comp_ovs.get(name, []))
        for name, cs, cm in pending_connect:
            self._connect_key(scope, table, name, cs, cm)
        return table

    def _connect_key(self, scope: Scope, table: dict, name: str, cs, cm: Mark):
        if not isinstance(cs, dict) or not cs:
            raise cm.error(NetlistError, "connect: maps this component's ports to port "
                                         "references, e.g. {flange: unit.shaft}",
                           component=scope.who(name), item="connect")
        for port, refs in cs.items():
            pm = kmark(cs, port, cm)
            rlist = refs if isinstance(refs, list) else [refs]
            flat = [self._port(scope, table, f"{name}.{port}", pm)]
            for j, ref in enumerate(rlist):
                rm = imark(refs, j, pm) if isinstance(refs, list) else vmark(cs, port, pm)
                flat.append(self._port(scope, table, ref, rm))
            self.circuit.connect(*flat, mark=pm)

    def _connections(self, doc, scope: Scope, table: dict, inst):
        conns = doc.get("connections")
        cmark = vmark(doc, "connections", doc.mark)
        if conns is None:
            return
        if not isinstance(conns, list):
            raise cmark.error(NetlistError, "connections: must be a list of lists of port "
                                            "references such as [supply.a, orifice.a]",
                              component=inst)
        for i, entry in enumerate(conns):
            em = imark(conns, i, cmark)
            if not isinstance(entry, list) or len(entry) < 2:
                raise em.error(NetlistError, "a connection is a list of at least 2 port "
                                             "references such as [supply.a, orifice.a], got "
                                             + describe(entry), component=inst)
            flat = []
            for j, ref in enumerate(entry):
                rm = imark(entry, j, em)
                fr = self._port(scope, table, ref, rm)
                if fr in flat:
                    raise rm.error(NetlistError, f"port {ref} listed twice in one connection",
                                   component=inst)
                flat.append(fr)
            self.circuit.connect(*flat, mark=em)

    def _closed(self, doc, scope: Scope, table: dict, inst):
        closed = doc.get("closed")
        clmark = vmark(doc, "closed", doc.mark)
        if closed is None:
            return
        if isinstance(closed, str):
            closed = [closed]
        if not isinstance(closed, list):
            raise clmark.error(NetlistError, "closed: must be a list of port references",
                               component=inst)
        for i, ref in enumerate(closed):
            rm = imark(closed, i, clmark)
            self.circuit.close(self._port(scope, table, ref, rm), mark=rm)

    def _exposed(self, doc, scope: Scope, table: dict, inst) -> dict[str, str]:
        exposed: dict[str, str] = {}
        ports = doc.get("ports")
        ptmark = vmark(doc, "ports", doc.mark)
        if ports is None:
            return exposed
        if not isinstance(ports, dict):
            raise ptmark.error(NetlistError, "ports: must be a mapping of exposed name: "
                                             "internal port (A: portA.a)", component=inst)
        for k, ref in ports.items():
            km = kmark(ports, k, ptmark)
            check_name(k, km, "exposed port", inst)
            exposed[k] = self._port(scope, table, ref, vmark(ports, k, km))
        return exposed

    # ------------------------------------------------------------------ pieces
    def _port(self, scope: Scope, table: dict, ref, mark: Mark) -> str:
        """A local port reference "comp.port" -> flat port name."""
        inst = scope.who()
        if isinstance(ref, str):
            ref = ref.strip()
        if not isinstance(ref, str) or "." not in ref or ref.startswith(".") or \
                ref.endswith("."):
            raise mark.error(NetlistError, f"a port reference is a string component.port, got "
                                           f"{describe(ref)}", component=inst)
        comp, port = ref.split(".", 1)
        if comp not in table:
            raise mark.error(NetlistError, f"unknown component {comp!r} in port reference "
                                           f"{ref!r}" + closest(comp, table, "components"),
                             component=inst)
        kind, what, _ = table[comp]
        flat = scope.who(comp)
        if kind == "comp":
            ports = what.ports()
            if port not in ports:
                raise mark.error(NetlistError, f"unknown port of {what.type_name}"
                                 + closest(port, ports, "ports"), component=flat, item=port)
            return f"{flat}.{port}"
        if port not in what:
            raise mark.error(NetlistError, "not an exposed port of the sub-netlist (list it "
                                           "under the sub-netlist's ports:)"
                             + closest(port, what, "exposed ports"), component=flat, item=port)
        return what[port]

    def _plugins(self, doc, base_dir: Path):
        plugins = doc.get("plugins")
        if plugins is None:
            return
        pm = vmark(doc, "plugins", doc.mark)
        if isinstance(plugins, str):
            plugins = [plugins]
        if not isinstance(plugins, list):
            raise pm.error(NetlistError, "plugins: must be a list of Python file paths",
                           item="plugins")
        for i, p in enumerate(plugins):
            m = imark(plugins, i, pm)
            if not isinstance(p, str) or not p.strip():
                raise m.error(NetlistError, f"a plugin is a Python file path, got {describe(p)}",
                              item="plugins")
            path = Path(os.path.expanduser(p.strip()))
            if not path.is_absolute():
                path = base_dir / path
            import_plugin(path, os.path.normpath(str(path)), m)

    def _check_subcircuits(self, subs, mark: Mark, inst):
        if not isinstance(subs, dict):
            raise mark.error(NetlistError, "subcircuits: must be a mapping of name: "
                                           "{components: ..., ports: ...}", component=inst)
        for k in subs:
            check_name(k, kmark(subs, k, mark), "subcircuit", inst)

    def _media(self, doc, scope: Scope):
        entries = []
        if "fluid" in doc:
            entries.append(("fluid", doc["fluid"], kmark(doc, "fluid", doc.mark),
                            vmark(doc, "fluid", doc.mark)))
        media = doc.get("media")
        if media is not None:
            mm = vmark(doc, "media", doc.mark)
            if not isinstance(media, dict):
                raise mm.error(NetlistError, "media: must be a mapping of name: {type: ..., "
                                             "parameters}", component=scope.who())
            for k, spec in media.items():
                km = kmark(media, k, mm)
                check_name(k, km, "medium")
                if k == "fluid":
                    raise km.error(NetlistError, "the default medium is defined under the "
                                                 "top-level key fluid:, not under media:",
                                   component=k)
                entries.append((k, spec, km, vmark(media, k, km)))
        for name, spec, km, vm in entries:
            if name in self.media:
                continue        # defined by the parent (or an earlier sub-netlist): ignored
            if isinstance(spec, str):
                spec = {"type": spec}
            if not isinstance(spec, dict):
                raise vm.error(NetlistError, f"a medium is a mapping {{type: ..., parameters}} "
                                             f"or a type name, got {describe(spec)}",
                               component=name)
            if name in self.circuit.components:
                raise km.error(NetlistError, "medium name already used by a component",
                               component=name)
            self.media[name] = km
            ovs = [replace(ov, parts=rest) for rest, ov in self.media_ovs.pop(name, [])]
            add_component(self.circuit, scope, name, name, spec, km, ovs, medium=True)

    def _component(self, scope: Scope, name: str, spec, km: Mark, vm: Mark, ovs: list):
        flat = scope.who(name)
        if not isinstance(spec, dict):
            raise vm.error(NetlistError, f"a component is a mapping {{type: ..., parameters}}, "
                                         f"got {describe(spec)}", component=flat)
        tname = spec.get("type")
        for ov in ovs:
            if ov.parts == ("type",) and (_is_sub(tname) or _is_sub(ov.value)):
                raise ov.err("the type of a sub-netlist instance cannot be overlaid")
        if _is_sub(tname):
            return ("sub", self._instance(scope, name, spec, km, ovs, tname), km)
        cls, fluid, fluid_mark = add_component(self.circuit, scope, name, flat, spec, km, ovs,
                                               medium=False)
        self.fluid_uses.append((flat, fluid, fluid_mark))
        return ("comp", cls, km)

    # ------------------------------------------------------------------ sub-netlist instances
    def _instance(self, scope: Scope, name: str, spec, km: Mark, ovs: list, tname: str):
        """Build a sub-netlist instance (``type: subcircuit`` with ``netlist: FILE`` or
        ``type: subckt:NAME``) -> its exposed ports."""
        flat = scope.who(name)
        allowed = ("type", "netlist", "parameters") if tname == "subcircuit" else \
            ("type", "parameters")
        for k in spec:
            if k not in allowed:
                raise kmark(spec, k, km).error(
                    NetlistError, f"unknown key {k!r} of a {tname} instance"
                    + closest(k, allowed), component=flat)
        if tname == "subcircuit":
            doc, key, label, child = self._netlist_file(scope, spec, km, flat)
        else:
            doc, key, label, child = self._subckt(scope, tname, vmark(spec, "type", km), flat)
        inst_params, child_ovs = self._instance_values(scope, spec, km, ovs, flat)
        child_file, child_dir, child_chain, kind = child
        self.stack.append(key)
        self.stack_labels.append(label)
        try:
            exposed = self._scope(doc, child_file, child_dir, flat + ".", inst_params,
                                  child_ovs, top=False, kind=kind, chain=child_chain,
                                  inst_mark=km, label=label)
            # the instance's interface, for tools that walk the flat circuit (a rig's unit)
            self.circuit.instance_ports[flat] = dict(exposed)
            return exposed
        finally:
            self.stack.pop()
            self.stack_labels.pop()

    def _check_cycle(self, key: tuple, label: str, mark: Mark, flat: str, item: str):
        if key in self.stack:
            raise mark.error(NetlistError, "include cycle: " + " -> ".join(
                self.stack_labels[self.stack.index(key):] + [label]), component=flat, item=item)

    def _netlist_file(self, scope: Scope, spec, km: Mark, flat: str):
        """``netlist: FILE`` -> (doc, stack key, label, (file, folder, chain, kind))."""
        nl = spec.get("netlist")
        nm = vmark(spec, "netlist", km)
        if not isinstance(nl, str) or not nl.strip():
            raise nm.error(NetlistError, "a subcircuit instance needs netlist: FILE.yaml "
                                         f"(relative to {scope.file}), got {describe(nl)}",
                           component=flat, item="netlist")
        path = netlist_path(nl.strip(), scope.base_dir)
        display = os.path.normpath(str(path))
        real = os.path.realpath(path)
        self._check_cycle(("file", real), display, nm, flat, "netlist")
        if real not in self.docs:
            self.docs[real] = read_yaml(path, display, what="sub-netlist", mark=nm,
                                        allow_recursion=True, component=flat, item="netlist")
        return self.docs[real], ("file", real), display, (display, path.parent, [], "file")

    def _subckt(self, scope: Scope, tname: str, tmark: Mark, flat: str):
        """``type: subckt:NAME`` -> the innermost definition of NAME in the scope's chain."""
        sname = tname[len("subckt:"):]
        found = next(((defs, dfile) for defs, dfile in reversed(scope.chain) if sname in defs),
                     None)
        if found is None:
            known = sorted({k for defs, _ in scope.chain for k in defs})
            raise tmark.error(NetlistError, f"no subcircuit {sname!r} under subcircuits:"
                              + closest(sname, known, "subcircuits"),
                              component=flat, item="type")
        defs, dfile = found
        key = ("subckt", dfile, id(defs), sname)
        label = f"subckt:{sname}"
        self._check_cycle(key, label, tmark, flat, "type")
        idx = next(i for i, (d, _) in enumerate(scope.chain) if d is defs)
        return defs[sname], key, label, (dfile, scope.base_dir, scope.chain[:idx + 1], "subckt")

    def _instance_values(self, scope: Scope, spec, km: Mark, ovs: list, flat: str):
        """The instance's ``parameters:`` and parameter overlays, resolved in the parent's
        scope -> ({name: (value, origin, key mark)}, the overlays for inside the instance)."""
        inst_params: dict[str, tuple] = {}
        ip = spec.get("parameters")
        ipm = vmark(spec, "parameters", km)
        if ip is not None:
            if not isinstance(ip, dict):
                raise ipm.error(NetlistError, "parameters: of an instance must be a mapping of "
                                              "name: value", component=flat, item="parameters")
            for k, v in ip.items():
                pk = kmark(ip, k, ipm)
                check_name(k, pk, "parameter", flat)
                val, origin, _ = scope.resolve(v, vmark(ip, k, pk), flat, k)
                inst_params[k] = (val, origin, pk)
        child_ovs = []
        for ov in ovs:
            rest = ov.parts
            if len(rest) == 1 or (len(rest) == 2 and rest[0] == "parameters"):
                k = rest[-1]
                val, origin, _ = scope.resolve(ov.value, ov.value_mark, flat, k)
                inst_params[k] = (val, origin, ov.key_mark)
            else:
                child_ovs.append(ov)
        return inst_params, child_ovs


def _is_sub(t) -> bool:
    """Is ``t`` the type of a sub-netlist instance?"""
    return isinstance(t, str) and (t == "subcircuit" or t.startswith("subckt:"))
