"""YAML with marks: the one loader of netlists, overlays, map specs and calibration problems.

``read_yaml(source, file=...)`` reads YAML text (a ``str``) or a file (a :class:`~pathlib.Path`
or any ``os.PathLike``) with PyYAML's safe constructors and returns plain scalars, and
mappings and sequences that remember where each part was written (1-based file, line, column
as a :class:`~hydrospice.solver.circuit.Mark`):

* :class:`MDict` -- ``d.mark`` (the mapping), ``d.kmarks[key]`` and ``d.vmarks[key]`` (each key
  and its value); :class:`MList` -- ``lst.mark`` and ``lst.marks[i]`` (each item). Read them
  with :func:`kmark`, :func:`vmark`, :func:`imark` and :func:`mark_of`, which fall back to a
  default for objects built in Python (plain dicts and lists);
* duplicate keys are an error (plain PyYAML keeps the last one silently); mapping keys must be
  scalars; YAML merge keys ``<<: *anchor`` are expanded, explicit keys winning;
* hostile input is bounded: at most :data:`MAX_NESTING` levels of nesting (also through
  aliases), and aliases may add at most :data:`MAX_ALIAS_EXPANSION` values to what is written
  (an 800-byte file of nested anchors would otherwise stand for 10**9 values); an anchor used
  inside its own value (a recursive alias) is an error unless the caller bounds the recursion
  itself (``allow_recursion=True``: the netlist builder names the parameter that uses it).

Every problem is one exception of the caller's class (``error=``, a
:class:`~hydrospice.ports.errors.HydrospiceError`) whose text is one line
``file:line:col: what``; no other exception escapes.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import yaml

from hydrospice.ports.errors import NetlistError

from .circuit import Mark

__all__ = ["MDict", "MList", "marked", "without", "strip_marks", "read_yaml", "parse_yaml",
           "read_text", "kmark", "vmark", "imark", "mark_of", "one_line", "MAX_NESTING",
           "MAX_ALIAS_EXPANSION"]

#: deepest nesting of mappings and sequences accepted (through aliases too)
MAX_NESTING = 100
#: most values that aliases may add to the values written in the text
MAX_ALIAS_EXPANSION = 100_000
# libyaml composes nodes recursively in C (a segfault past ~20000 levels on an 8 MB stack).
# Each nesting level needs one of the characters counted by _nesting_bound, so below this count
# the text cannot nest deeper than the C stack allows; above it the depth is measured first
# with the (iterative) event parser.
_C_COMPOSER_MAX_NESTING = 1500


# ====================================================================== marked containers
class MDict(dict):
    """A YAML mapping that remembers where each key and value was written."""
    mark: Mark
    kmarks: dict
    vmarks: dict


class MList(list):
    """A YAML sequence that remembers where each item was written."""
    mark: Mark
    marks: list


def marked(items=(), mark: Mark | None = None, kmarks: dict | None = None,
           vmarks: dict | None = None) -> MDict:
    """An :class:`MDict` of ``items`` built in Python, with the marks given (or none)."""
    d = MDict(items)
    d.mark = mark
    d.kmarks = dict(kmarks or {})
    d.vmarks = dict(vmarks or {})
    return d


def without(d: dict, key) -> MDict:
    """A copy of a marked mapping without ``key`` (marks kept)."""
    return marked(((k, v) for k, v in d.items() if k != key), getattr(d, "mark", None),
                  {k: m for k, m in getattr(d, "kmarks", {}).items() if k != key},
                  {k: m for k, m in getattr(d, "vmarks", {}).items() if k != key})


def strip_marks(obj):
    """The same data as plain dicts and lists (for values whose marks would mislead)."""
    if isinstance(obj, dict):
        return {k: strip_marks(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [strip_marks(v) for v in obj]
    return obj


def kmark(d, key, default: Mark) -> Mark:
    """Where ``key`` of mapping ``d`` was written (``default`` when unknown)."""
    return getattr(d, "kmarks", {}).get(key, default)


def vmark(d, key, default: Mark) -> Mark:
    """Where the value of ``key`` of mapping ``d`` was written."""
    return getattr(d, "vmarks", {}).get(key, default)


def imark(lst, i, default: Mark) -> Mark:
    """Where item ``i`` of sequence ``lst`` was written."""
    marks = getattr(lst, "marks", None)
    return marks[i] if marks is not None and i < len(marks) else default


def mark_of(obj, default: Mark) -> Mark:
    """Where a mapping or sequence begins."""
    return getattr(obj, "mark", None) or default


def one_line(exc: BaseException) -> str:
    """The first line of an exception's text (its class name when it has none)."""
    s = str(exc).strip()
    return s.splitlines()[0] if s else type(exc).__name__


# ====================================================================== loader classes
def _ymark(file, m) -> Mark:
    return Mark(file, m.line + 1, m.column + 1)


class _YamlLoader(yaml.SafeLoader):
    hs_file: str = "<string>"
    hs_error: type = NetlistError


_CBase = getattr(yaml, "CSafeLoader", None)
if _CBase is not None:
    class _CYamlLoader(_CBase):
        """libyaml's parser (10x faster) with the same constructors."""
        hs_file: str = "<string>"
        hs_error: type = NetlistError
else:  # pragma: no cover
    _CYamlLoader = None


def _construct_map(loader, node):
    d = marked(mark=_ymark(loader.hs_file, node.start_mark))
    yield d
    merges = []
    for kn, vn in node.value:
        if kn.tag == "tag:yaml.org,2002:merge":
            merges.append(vn)
            continue
        key = loader.construct_object(kn, deep=True)
        km = _ymark(loader.hs_file, kn.start_mark)
        try:
            hash(key)
        except TypeError:
            raise km.error(loader.hs_error, "a mapping key must be a plain scalar (a name), "
                                            "not a list or mapping") from None
        if key in d:
            first = d.kmarks[key]
            raise km.error(loader.hs_error, f"duplicate key {key!r} (first written at line "
                                            f"{first.line}); YAML keeps only one of them")
        d[key] = loader.construct_object(vn)
        d.kmarks[key] = km
        d.vmarks[key] = _ymark(loader.hs_file, vn.start_mark)
    for vn in merges:        # YAML merge keys `<<: *anchor`: explicit keys win
        sources = vn.value if isinstance(vn, yaml.SequenceNode) else [vn]
        for sn in sources:
            if not isinstance(sn, yaml.MappingNode):
                raise _ymark(loader.hs_file, sn.start_mark).error(
                    loader.hs_error, "a merge key `<<` expects a mapping or a list of mappings")
            sub = loader.construct_object(sn, deep=True)
            for k, v in sub.items():
                if k not in d:
                    d[k] = v
                    d.kmarks[k] = sub.kmarks[k]
                    d.vmarks[k] = sub.vmarks[k]


def _construct_seq(loader, node):
    lst = MList()
    lst.mark = _ymark(loader.hs_file, node.start_mark)
    lst.marks = []
    yield lst
    for n in node.value:
        lst.append(loader.construct_object(n))
        lst.marks.append(_ymark(loader.hs_file, n.start_mark))


for _L in (_YamlLoader, _CYamlLoader):
    if _L is not None:
        _L.add_constructor("tag:yaml.org,2002:map", _construct_map)
        _L.add_constructor("tag:yaml.org,2002:seq", _construct_seq)


# ====================================================================== bounds
def _nesting_bound(text: str) -> int:
    """An upper bound of the nesting depth of ``text``."""
    return sum(text.count(c) for c in "[{-?:\n")


def _check_nesting(text: str, file: str, error: type, cls: type):
    """Nesting depth of the text from the parser's events (iterative: any depth is safe)."""
    parser = cls(text)
    try:
        depth = 0
        while parser.check_event():
            ev = parser.get_event()
            if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_NESTING:
                    raise _ymark(file, ev.start_mark).error(
                        error, f"YAML nested too deeply (more than {MAX_NESTING} levels)")
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
    finally:
        parser.dispose()


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return node.value


def _check_graph(root, file: str, error: type, allow_recursion: bool):
    """Bound the node graph as the constructed data will be walked: nesting depth and number
    of values with every alias expanded (anchors are shared: each node is measured once)."""
    scalar = yaml.ScalarNode
    if root.__class__ is scalar:
        return
    size: dict[int, int] = {}      # collection node -> values in it, aliases expanded
    height: dict[int, int] = {}
    open_: set[int] = set()        # nodes whose children are being measured (the DFS path)
    written = 1                    # values as written (an alias counts once)
    first_big = None
    todo = [(root, False)]
    while todo:
        node, closing = todo.pop()
        key = id(node)
        if not closing:
            if key not in size and key not in open_:
                open_.add(key)
                todo.append((node, True))
                todo.extend((c, False) for c in reversed(_children(node))
                            if c.__class__ is not scalar and id(c) not in size)
            continue
        open_.discard(key)
        kids = _children(node)
        written += len(kids)
        s, h = 1, 0
        for c in kids:
            if c.__class__ is scalar:
                s += 1
            elif id(c) in size:
                s += size[id(c)]
                h = max(h, height[id(c)])
            elif not allow_recursion:       # an ancestor: a recursive alias
                raise _ymark(file, node.start_mark).error(
                    error, "recursive YAML alias: an anchor is used inside its own value")
            else:
                s += 1
        size[key], height[key] = s, h + 1
        if h + 1 > MAX_NESTING:
            raise _ymark(file, node.start_mark).error(
                error, f"YAML nested too deeply (more than {MAX_NESTING} levels)")
        if first_big is None and s > MAX_ALIAS_EXPANSION:
            first_big = node
    if size[id(root)] - written > MAX_ALIAS_EXPANSION:
        raise _ymark(file, first_big.start_mark).error(
            error, f"YAML aliases expand to more than {MAX_ALIAS_EXPANSION} values (anchors "
                   "used inside anchors); write the values out or use fewer aliases")


# ====================================================================== entry points
def parse_yaml(text: str, file: str = "<string>", *, error: type = NetlistError,
               allow_recursion: bool = False):
    """YAML text -> MDict / MList / scalars (``None`` for an empty document); every problem
    as ``error`` with the file, line and column where known."""
    file = str(file)
    if not isinstance(text, str):
        raise error(f"YAML text must be a string, got {type(text).__name__}", file=file)
    loader = None
    try:
        cls = _CYamlLoader or _YamlLoader
        if _nesting_bound(text) >= _C_COMPOSER_MAX_NESTING:
            _check_nesting(text, file, error, cls)
        loader = cls(text)
        loader.hs_file, loader.hs_error = file, error
        node = loader.get_single_node()
        if node is None:
            return None
        _check_graph(node, file, error, allow_recursion)
        return loader.construct_document(node)
    except yaml.MarkedYAMLError as e:
        m = e.problem_mark or e.context_mark
        what = e.problem or "invalid YAML"
        if e.context:
            what = f"{e.context}: {what}"
        raise error(f"YAML syntax error: {what}", file=file,
                    line=m.line + 1 if m else None,
                    column=m.column + 1 if m else None) from None
    except yaml.reader.ReaderError as e:
        line = col = None
        if isinstance(e.position, int):
            line = text[:e.position].count("\n") + 1
            col = e.position - (text.rfind("\n", 0, e.position) + 1) + 1
        ch = e.character
        ch = f"#x{ch:04x}" if isinstance(ch, int) else repr(ch)
        raise error(f"YAML syntax error: character {ch} not allowed ({e.reason})",
                    file=file, line=line, column=col) from None
    except yaml.YAMLError as e:
        raise error(f"YAML syntax error: {one_line(e)}", file=file) from None
    except RecursionError:
        raise error("YAML nested too deeply", file=file) from None
    except UnicodeError as e:
        raise error(f"the text is not valid Unicode ({one_line(e)})", file=file) from None
    finally:
        if loader is not None:
            loader.dispose()


def read_text(path: Path, display: str, mark: Mark | None, what: str, *,
              error: type = NetlistError, **where) -> str:
    """The UTF-8 text of a file; a missing or unreadable file is ``error`` at ``mark`` (where
    the file was named) or at the file itself. ``where``: component= and item= of the error."""
    at = mark or Mark(display)
    if not path.exists():
        raise at.error(error, f"{what} file not found: {display}", **where)
    if not path.is_file():
        raise at.error(error, f"{what} {display} is not a regular file", **where)
    try:
        return path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise error(f"{what} file is not UTF-8 text ({one_line(e)})", file=display) from None
    except OSError as e:
        raise at.error(error, f"cannot read {what} file {display}: "
                              f"{e.strerror or one_line(e)}", **where) from None


def read_yaml(source, file: str | None = None, *, error: type = NetlistError,
              what: str = "YAML", mark: Mark | None = None, allow_recursion: bool = False,
              **where) -> Any:
    """YAML with marks from ``source``: a ``str`` is YAML text, a :class:`~pathlib.Path` (any
    ``os.PathLike``) a file to read. ``file`` names it in messages (default: the path, or
    ``"<string>"`` for text); ``error``: the exception class of every problem; ``what``,
    ``mark`` and ``where`` (component=, item=): how a missing file is reported ("map spec file
    not found: x.yaml", at the mark where it was named). Returns MDict / MList / scalars, or
    ``None`` for an empty document."""
    if isinstance(source, os.PathLike):
        path = Path(source)
        file = str(path) if file is None else str(file)
        text = read_text(path, file, mark, what, error=error, **where)
    elif isinstance(source, str):
        text, file = source, "<string>" if file is None else str(file)
    else:
        raise error(f"YAML source must be text or a file path, got {type(source).__name__}",
                    file=None if file is None else str(file))
    return parse_yaml(text, file, error=error, allow_recursion=allow_recursion)

