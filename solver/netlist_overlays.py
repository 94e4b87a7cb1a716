"""Parameter overlays (YAML files of ``dotted.path: value``) and ``--set`` overrides, read into
:class:`Ov` records that the netlist builder routes to the scope each path names."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hydrospice.ports.errors import HydrospiceError, NetlistError

from .circuit import Mark
from .netlist_scope import describe
from .yamlmarks import kmark, mark_of, parse_yaml, read_yaml, strip_marks, vmark


@dataclass
class Ov:
    """One parameter overlay / override: dotted path (relative to the current scope)."""
    parts: tuple
    value: Any
    key_mark: Mark
    value_mark: Mark
    full: str

    def err(self, message, component=None, item=None):
        return self.key_mark.error(NetlistError, message, component=component or self.full,
                                   item=item)


def flatten_ov(prefix: str, value, key_mark: Mark, value_mark: Mark, out: list):
    """``{a: {b: 1}}`` is the same overlay as ``{a.b: 1}``."""
    if isinstance(value, dict):
        if not value:
            raise key_mark.error(NetlistError, "empty mapping: nothing to set", component=prefix)
        for k, v in value.items():
            km = kmark(value, k, key_mark)
            if not isinstance(k, str):
                raise km.error(NetlistError, f"overlay keys must be dotted names, got "
                                             f"{describe(k)}")
            flatten_ov(f"{prefix}.{k}" if prefix else k, v, km, vmark(value, k, value_mark), out)
        return
    parts = tuple(prefix.split("."))
    if not prefix or any(not p for p in parts):
        raise key_mark.error(NetlistError, f"bad overlay path {prefix!r}: expected dotted names "
                                           "such as unit.pistons.D_pi or simulation.t_end")
    out.append(Ov(parts, value, key_mark, value_mark, prefix))


def read_overlay(path) -> list[Ov]:
    """The overlays of one YAML file."""
    display = str(path)
    doc = read_yaml(Path(path), display, what="overlay")
    out: list[Ov] = []
    if doc is None:
        return out
    if not isinstance(doc, dict):
        raise mark_of(doc, Mark(display, 1, 1)).error(
            NetlistError, f"an overlay must be a mapping of dotted.path: value, got "
                          f"{describe(doc)}")
    for k, v in doc.items():
        km = kmark(doc, k, doc.mark)
        if not isinstance(k, str):
            raise km.error(NetlistError, f"overlay keys must be dotted names, got {describe(k)}")
        flatten_ov(k, v, km, vmark(doc, k, km), out)
    return out


def dict_overrides(overrides) -> list[Ov]:
    """The overlays of a ``{dotted.path: value}`` dict (``--set``)."""
    out: list[Ov] = []
    if not overrides:
        return out
    if not isinstance(overrides, dict):
        raise NetlistError(f"overrides must be a mapping of dotted.path to value, got "
                           f"{describe(overrides)}", file="--set")
    for k, v in overrides.items():
        mark = Mark("--set")
        if not isinstance(k, str):
            raise mark.error(NetlistError, f"override keys must be dotted names, got "
                                           f"{describe(k)}")
        if isinstance(v, str) and v.strip():   # "--set k=v": v is a YAML value, as in a file
            try:
                v = strip_marks(parse_yaml(v, "--set"))
            except HydrospiceError:
                pass
        flatten_ov(k.strip(), v, mark, mark, out)
    return out


def merge_ovs(ovs: list[Ov]) -> list[Ov]:
    """Later overlays win over earlier ones for the same path."""
    by_path: dict[tuple, Ov] = {}
    for ov in ovs:
        by_path.pop(ov.parts, None)
        by_path[ov.parts] = ov
    return list(by_path.values())
