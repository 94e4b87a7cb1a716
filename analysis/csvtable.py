"""The CSV grammar of hydrospice's measurement files, written once: file lines and metadata,
header cells ``name [unit]``, units through pint, cell values (docs/measurements.md).

    # key: value                <- metadata: "# key: value" lines before the header
    point,n [rpm],p_B [bar]     <- the header: one cell per column, 'name' or 'name [unit]'
    c1,1000,150 bar             <- rows (a cell may carry its own unit)

Comma-separated; a header without commas but with ``;`` switches to ``;``. Lines starting
with ``#`` are comments, empty lines are skipped, and every row keeps its line number in the
file. A column's name is resolved through the reader's aliases and then without regard to
case. Used by ``analysis.measurements`` (operating points) and ``analysis.series`` (time
series over the shaft angle), which own their columns, their rows' rules and their errors
(a subclass of ``HydrospiceError``, passed as ``error``; messages are one line,
``file:line: column 'name [unit]': what``).
"""
from __future__ import annotations

import csv
import difflib
import math
import re
from dataclasses import dataclass
from pathlib import Path

from hydrospice.ports.errors import HydrospiceError
from hydrospice.ports.units import Q_, check_exponents, unit as pint_unit

#: a header cell: a name (identifier), optionally a unit in brackets
HEADER_CELL = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[(.*)\])?\s*$")
#: a metadata line before the header
METADATA_LINE = re.compile(r"^#\s*([A-Za-z_][\w.]*)\s*:\s*(.*?)\s*$")
#: a plain number (the fast path of a cell)
NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
NAN_WORDS = ("nan", "+nan", "-nan", "na", "n/a", "null", "none")


@dataclass
class Table:
    """A file's lines: metadata {key: (value text, line)}, the header cells (stripped,
    trailing empty cells dropped) and the rows (line, cells)."""
    file: str
    metadata: dict
    header_line: int
    header: list
    rows: list
    delimiter: str = ","


@dataclass(frozen=True)
class Column:
    """A header cell: the canonical name (the name as written when unknown), the cell as
    written, the unit text in brackets (None without) and the position."""
    name: str
    cell: str
    unit_text: str | None
    index: int
    known: bool


@dataclass(frozen=True)
class Unit:
    """A column's unit: ``to_si`` converts a number in it to the reader's unit ``target``
    (a factor; offset units such as degC through pint)."""
    text: str
    target: str
    scale: float | None

    def to_si(self, v: float) -> float:
        if self.scale is not None:
            return v * self.scale
        return float(Q_(v, pint_unit(self.text)).to(pint_unit(self.target)).magnitude)

    def from_si(self, v: float) -> float:
        if self.scale is not None:
            return v / self.scale
        return float(Q_(v, pint_unit(self.target)).to(pint_unit(self.text)).magnitude)


def read_table(path, error=HydrospiceError, what="file", display=None,
               expect="a header line") -> Table:
    """Read the lines of a CSV file: metadata before the header, the header, the rows with
    their line numbers. A missing or unreadable file, or one without a header, raises
    ``error``."""
    path = Path(path)
    file = display or str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise error(f"{what} not found", file=file) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"cannot read the {what}: {exc}", file=file) from None
    meta, header, rows, delim = {}, None, [], ","
    for i, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if not s:
            continue
        if s.startswith("#"):
            m = METADATA_LINE.match(s)
            if header is None and m:
                meta[m.group(1)] = (m.group(2), i)
            continue
        if header is None:
            delim = ";" if (";" in s and "," not in s) else ","
        cells = next(csv.reader([raw], delimiter=delim, skipinitialspace=True))
        if header is None:
            header = (i, cells)
        else:
            rows.append((i, cells))
    if header is None:
        raise error(f"no header line ({expect})", file=file)
    cells = [c.strip() for c in header[1]]
    while cells and cells[-1] == "":
        cells.pop()
    return Table(file, meta, header[0], cells, rows, delim)


def resolve(name: str, known, aliases: dict) -> str | None:
    """The canonical column of a header name: itself, an alias, then either without regard
    to case; None for an unknown name."""
    if name in known:
        return name
    if name in aliases:
        return aliases[name]
    low = name.lower()
    for k in known:
        if k.lower() == low:
            return k
    for a, k in aliases.items():
        if a.lower() == low:
            return k
    return None


def suggest(name: str, known, aliases: dict, n=3, cutoff=0.6) -> list:
    """The known names (and aliases) closest to an unknown one."""
    return difflib.get_close_matches(name, list(known) + list(aliases), n=n, cutoff=cutoff)


def header_columns(table: Table, known, aliases: dict, error=HydrospiceError) -> list:
    """The header's columns (``Column``). A cell that is not 'name' or 'name [unit]', or a
    column given twice, raises ``error`` at the header line; unknown names are returned with
    ``known=False`` (the reader warns or refuses)."""
    cols, seen = [], {}
    for j, cell in enumerate(table.header):
        m = HEADER_CELL.match(cell)
        if not m:
            raise error(f"column {cell!r}: expected 'name' or 'name [unit]'", file=table.file,
                        line=table.header_line)
        canon = resolve(m.group(1), known, aliases)
        name = canon or m.group(1)
        if name in seen:
            raise error(f"column {name!r} appears twice (cells {seen[name] + 1} and {j + 1}): a "
                        "quantity given twice is ambiguous", file=table.file,
                        line=table.header_line)
        seen[name] = j
        cols.append(Column(name, cell, m.group(2), j, canon is not None))
    return cols


def _pint_text(u: str) -> str:
    u = u.strip()
    if u in ("1", "-", ""):
        return "dimensionless"
    return "percent" if u == "%" else u


def make_unit(text: str, target: str) -> Unit:
    """The conversion from the unit ``text`` (as a header writes it) to ``target``."""
    u, t = _pint_text(text), _pint_text(target)
    to = pint_unit(t)
    zero = float(Q_(0.0, pint_unit(u)).to(to).magnitude)
    scale = float(Q_(1.0, pint_unit(u)).to(to).magnitude) if zero == 0.0 else None
    return Unit(u, t, scale)


def column_unit(col: Column, target: str, default: str, what: str, error=HydrospiceError,
                file=None, line=None) -> Unit:
    """The unit of a numeric column (its bracket, else ``default``), checked against the
    dimension of ``target``, the unit values are converted to. Raises ``error``."""
    u = _pint_text(col.unit_text if (col.unit_text or "").strip() else default)
    try:
        q = Q_(1.0, pint_unit(u))
    except Exception as exc:   # pint raises many kinds
        raise error(f"column {col.cell!r}: unknown unit {u!r} ({type(exc).__name__})",
                    file=file, line=line) from None
    exp = pint_unit(_pint_text(target))
    if not q.is_compatible_with(exp):
        raise error(f"column {col.cell!r}: unit {u!r} has dimension {q.dimensionality}, "
                    f"expected {target} ({Q_(1, exp).dimensionality}) for {what}",
                    file=file, line=line)
    return make_unit(u, target)


def text_column(col: Column, error=HydrospiceError, file=None, line=None):
    """A text column: a unit is an error."""
    if (col.unit_text or "").strip():
        raise error(f"column {col.cell!r}: a text column has no unit", file=file, line=line)


def cell_value(text: str, u: Unit):
    """A numeric cell: (value in the column's target unit, None) or (None, what is wrong).
    A cell may carry its own unit ('150 bar'), checked against the column's dimension."""
    s = text.strip()
    if s == "":
        return None, "missing value"
    if NUMBER.match(s):
        v = float(s)
    elif s.lower() in NAN_WORDS:
        return None, f"NaN ({s!r})"
    elif s.lower().lstrip("+-") in ("inf", "infinity"):
        return None, f"not finite ({s!r})"
    else:
        try:
            check_exponents(s)
            q = Q_(s)
        except Exception:    # pint raises many kinds
            return None, f"not a number ({s!r})"
        if hasattr(q, "units"):
            exp = pint_unit(u.target)
            if not q.is_compatible_with(exp):
                return None, (f"unit error: {s!r} has dimension {q.dimensionality}, expected "
                              f"{u.target} ({Q_(1, exp).dimensionality})")
            return float(q.to(exp).magnitude), None
        v = float(q)
    if not math.isfinite(v):
        return None, f"not finite ({s!r})"
    return u.to_si(v), None


def header_units(cells, known, aliases: dict, units: dict) -> list:
    """(name, Unit or None) per header cell of a file to write: ``units`` maps the numeric
    columns to (target unit, default unit); text columns have None."""
    out = []
    for c in cells:
        m = HEADER_CELL.match(c)
        if not m:
            raise ValueError(f"header cell {c!r}: expected 'name' or 'name [unit]'")
        name = resolve(m.group(1), known, aliases) or m.group(1)
        if units.get(name) is None:
            out.append((name, None))
            continue
        target, default = units[name]
        out.append((name, make_unit(m.group(2) if (m.group(2) or "").strip() else default,
                                    target)))
    return out
