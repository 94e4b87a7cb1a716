"""YAML netlists -> a flat :class:`~hydrospice.solver.circuit.Circuit`.

``load_netlist(path, overlays=(), overrides=None)`` reads a netlist file (format reference:
``docs/netlist.md``), imports its plugins, flattens its sub-netlists (a component ``pistons``
of instance ``unit`` becomes ``unit.pistons``), applies parameter overlays and ``--set``
overrides, and adds every component through :meth:`Circuit.add` (type lookup, unit
conversion, bounds). ``load_netlist_text(text)`` does the same from a string (tests).

Every user error is a :class:`NetlistError` naming file, line and column (1-based, from the
YAML node marks of the offending key or value), the component and the parameter or port,
and what was expected. No other exception escapes: unexpected ones are wrapped too.

The loader's parts, one module each: ``yamlmarks`` (YAML with marks and its bounds),
``netlist_overlays`` (overlay files and ``--set``), ``plugins`` (user component files),
``netlist_scope`` (``$parameter`` references and value checks), ``netlist_components`` (one
component's values -> ``Circuit.add``), ``netlist_settings`` (simulation settings and plots)
and ``netlist_build`` (scopes, sub-netlist instances, connections).
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable

import hydrospice.library  # noqa: F401  (registers every component type)
from hydrospice.ports.errors import HydrospiceError, NetlistError

from .circuit import Circuit
from .netlist_build import (BUILTIN_PREFIX, RESERVED_NAMES, SUBCIRCUIT_KEYS, TOP_KEYS,
                            Builder, builtin_dir, netlist_path)
from .netlist_overlays import dict_overrides, read_overlay
from .netlist_settings import SIMULATION_CHOICES
from .plugins import PLUGINS as _PLUGINS
from .plugins import import_plugin
from .yamlmarks import one_line, read_text

__all__ = ["load_netlist", "load_netlist_text", "TOP_KEYS", "SUBCIRCUIT_KEYS",
           "RESERVED_NAMES", "SIMULATION_CHOICES", "BUILTIN_PREFIX", "builtin_dir",
           "netlist_path", "import_plugin"]


def _guard(file: str, fn):
    try:
        return fn()
    except NetlistError:
        raise
    except HydrospiceError as e:
        raise NetlistError(e.message, file=e.file or file, line=e.line, column=e.column,
                           component=e.component, item=e.item) from None
    except RecursionError:
        raise NetlistError("netlist nested too deeply (or a recursive YAML alias)",
                           file=file) from None
    except Exception as e:
        raise NetlistError(f"unexpected error while loading the netlist ({type(e).__name__}: "
                           f"{one_line(e)})", file=file) from e


def _overlays(overlays, overrides) -> list:
    return [ov for o in (overlays or ()) for ov in read_overlay(o)] + dict_overrides(overrides)


def load_netlist(path, overlays: Iterable = (), overrides: dict[str, object] | None = None
                 ) -> Circuit:
    """Read a YAML netlist file into a flat :class:`Circuit`.

    ``overlays``: YAML files of ``{dotted.path: value}`` applied in order before building;
    ``overrides``: the same as a dict (``--set k=v`` from the CLI; string values are read as
    YAML values, so ``"150 bar"``, ``"true"`` and ``"[1, 2]"`` mean what they would in a file).
    Raises :class:`NetlistError` for every problem.
    """
    file = str(path)

    def run():
        p = Path(path)
        text = read_text(p, file, None, "netlist")
        return Builder(_overlays(overlays, overrides)).build(text, file, p.parent)

    return _guard(file, run)


def load_netlist_text(text: str, file: str = "<string>", *, overlays: Iterable = (),
                      overrides: dict[str, object] | None = None) -> Circuit:
    """Like :func:`load_netlist` from a string; ``file`` names it in messages and relative
    paths (plugins, sub-netlists) are taken from its folder (the working directory for
    ``"<string>"``)."""
    file = str(file)

    def run():
        if not isinstance(text, str):
            raise NetlistError(f"netlist text must be a string, got {type(text).__name__}",
                               file=file)
        base = Path(file).parent if file != "<string>" else Path(".")
        return Builder(_overlays(overlays, overrides)).build(text, file, base)

    return _guard(file, run)
