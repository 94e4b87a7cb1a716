"""Netlist scopes: one netlist or sub-netlist instance, its ``$name`` parameters, and the checks
of names and plain values shared by the netlist loader's modules (``solver.netlist``)."""
from __future__ import annotations

import difflib
import re
from pathlib import Path
from typing import Any, Iterable

from hydrospice.ports.errors import NetlistError

from .circuit import Mark
from .yamlmarks import imark

NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_REF = re.compile(r"^\$([A-Za-z_][A-Za-z0-9_]*)$")
# pint evaluates exponents exactly: "9^9^9" or "9**(99*99*99)" would compute for hours.
_EXPONENT = re.compile(r"(\*\*|\^)")
_SAFE_EXPONENT = re.compile(r"\s*\(?\s*[-+]?\s*\d{1,3}(\.\d*)?(\s*/\s*\d{1,3})?\s*\)?")

#: deepest list nesting of a parameter value (recursive YAML aliases end here)
MAX_VALUE_DEPTH = 64


# ====================================================================== names and values
def closest(name, candidates: Iterable, what: str = "") -> str:
    """`` (did you mean a, b?)``, or the known names, or that there are none."""
    cands = [str(c) for c in candidates]
    close = difflib.get_close_matches(str(name), cands, n=3, cutoff=0.5)
    if close:
        return f" (did you mean {', '.join(close)}?)"
    if not cands:
        return f" (there are no {what or 'names'} here)"
    shown = ", ".join(cands[:12]) + (", ..." if len(cands) > 12 else "")
    return f" (known: {shown})"


def describe(v) -> str:
    """What a value is, for messages: "a mapping", "a list of 2 items", "int 3"."""
    if isinstance(v, dict):
        return "a mapping"
    if isinstance(v, list):
        return f"a list of {len(v)} item{'s' if len(v) != 1 else ''}"
    if v is None:
        return "nothing (null)"
    return f"{type(v).__name__} {v!r}"


def check_exponents(s: str, mark: Mark, component, item):
    """Refuse exponents that pint would take hours to evaluate."""
    for m in _EXPONENT.finditer(s):
        rest = s[m.end():]
        e = _SAFE_EXPONENT.match(rest)
        if not e or _EXPONENT.match(rest[e.end():].lstrip()):
            raise mark.error(NetlistError, f"cannot read {s!r} as a quantity: exponents must be "
                                           "plain numbers of at most 3 digits",
                             component=component, item=item)


def check_name(name, mark: Mark, what: str, component=None):
    if not isinstance(name, str) or not NAME.match(name):
        raise mark.error(NetlistError, f"{what} name must be an identifier (letters, digits, _; "
                                       f"no dots), got {describe(name)}", component=component)


# ====================================================================== scopes
class Scope:
    """One netlist or sub-netlist instance: its file, name prefix and parameters."""

    def __init__(self, file: str, base_dir: Path, prefix: str, chain: list):
        self.file = file
        self.base_dir = base_dir
        self.prefix = prefix
        self.chain = chain               # [(subcircuits MDict, file)], innermost last
        self.params: dict[str, tuple[Any, Mark]] = {}
        self._done: dict[str, tuple[Any, Mark]] = {}
        self._busy: list[str] = []

    def who(self, name=None):
        """Flat name of a local name (the instance itself when None)."""
        if name is None:
            return self.prefix[:-1] if self.prefix else None
        return self.prefix + name

    def param(self, name: str, use: Mark, component, item):
        """The value of netlist parameter ``name`` and where it was written."""
        if name in self._done:
            return self._done[name]
        if name in self._busy:
            cyc = " -> ".join(f"${n}" for n in self._busy[self._busy.index(name):] + [name])
            raise use.error(NetlistError, f"parameter cycle {cyc}", component=component, item=item)
        raw, mark = self.params[name]
        if raw is None:
            hint = "in the instance's parameters:" if self.prefix else \
                "with an overlay or --set parameters." + name + "=..."
            raise mark.error(NetlistError, f"netlist parameter {name} has no value; give it "
                                           f"{hint}", component=component, item=item)
        self._busy.append(name)
        try:
            v, origin, _ = self.resolve(raw, mark, component, item)
        finally:
            self._busy.pop()
        self._done[name] = (v, origin)
        return v, origin

    def resolve(self, value, mark: Mark, component, item, depth=0):
        """Substitute ``$name`` references -> (value, mark of where it was written, note)."""
        if depth > MAX_VALUE_DEPTH:
            raise mark.error(NetlistError, "value nested too deeply", component=component,
                             item=item)
        if isinstance(value, str):
            if "$" in value:
                return self._reference(value, mark, component, item)
            return value, mark, ""
        if isinstance(value, list):
            out = []
            for i, el in enumerate(value):
                v, _, _ = self.resolve(el, imark(value, i, mark), component, item, depth + 1)
                out.append(v)
            return out, mark, ""
        return value, mark, ""

    def _reference(self, value: str, mark: Mark, component, item):
        m = _REF.match(value.strip())
        if not m:
            raise mark.error(NetlistError, f"bad parameter reference {value!r}: a reference "
                                           "is a whole value such as $D_pi",
                             component=component, item=item)
        name = m.group(1)
        if name not in self.params:
            raise mark.error(NetlistError, f"unknown netlist parameter ${name}"
                             + closest(name, self.params, "netlist parameters"),
                             component=component, item=item)
        v, origin = self.param(name, mark, component, item)
        note = f" (value of ${name}, used at {mark.file}:{mark.line})" \
            if origin is not mark else ""
        return v, origin, note
