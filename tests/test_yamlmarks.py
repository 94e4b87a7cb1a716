"""The one YAML-with-marks loader (solver/yamlmarks.py): marks, errors, and its bounds against
hostile input (nested anchors, deep nesting, recursive aliases) for every file it reads."""
from __future__ import annotations

import time
from pathlib import Path

import pytest

from hydrospice.calibration import ProblemError, load_problem
from hydrospice.ports.errors import HydrospiceError, NetlistError
from hydrospice.solver import yamlmarks
from hydrospice.solver.netlist import load_netlist, load_netlist_text
from hydrospice.solver.yamlmarks import MDict, MList, read_yaml


def _laughs(indent: str = "  ", levels: int = 9) -> list[str]:
    """Anchors of 9 aliases of the previous one: 9**levels values in ~80 bytes a line."""
    lines = [f'{indent}l0: &l0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"{indent}l{i}: &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]")
    return lines


HOSTILE = "\n".join(["parameters:", *_laughs(), "components:",
                     "  t: {type: hydraulic.Tank, p: $l8}", "  u: {type: hydraulic.Tank, p: *l8}",
                     "plots: *l8"]) + "\n"


def test_marks_on_keys_values_and_items():
    d = read_yaml("a: 1\nb:\n  - x\n  - {c: 2}\n", file="f.yaml")
    assert isinstance(d, MDict) and isinstance(d["b"], MList)
    assert (d.mark.file, d.mark.line, d.mark.column) == ("f.yaml", 1, 1)
    assert (d.kmarks["b"].line, d.kmarks["b"].column) == (2, 1)
    assert (d.vmarks["a"].line, d.vmarks["a"].column) == (1, 4)
    assert [(m.line, m.column) for m in d["b"].marks] == [(3, 5), (4, 5)]
    assert d["b"][1].kmarks["c"].line == 4
    assert read_yaml("") is None and read_yaml("# nothing\n") is None


def test_errors_are_one_line_of_the_callers_class(tmp_path):
    with pytest.raises(ProblemError) as ei:
        read_yaml("a: 1\na: 2\n", file="p.yaml", error=ProblemError)
    assert str(ei.value) == ("p.yaml:2:1: duplicate key 'a' (first written at line 1); YAML "
                             "keeps only one of them")
    with pytest.raises(NetlistError, match=r"^x\.yaml:3:\d+: YAML syntax error"):
        read_yaml("a:\n  b: 1\n c: 2\n", file="x.yaml")
    with pytest.raises(NetlistError, match="a mapping key must be a plain scalar"):
        read_yaml("? [a]\n: 1\n")
    with pytest.raises(HydrospiceError, match=r"missing\.yaml: map spec file not found"):
        read_yaml(tmp_path / "missing.yaml", what="map spec")
    (tmp_path / "ok.yaml").write_text("k: v\n")
    d = read_yaml(tmp_path / "ok.yaml")
    assert d == {"k": "v"} and d.mark.file == str(tmp_path / "ok.yaml")


def test_merge_keys_and_shared_anchors():
    d = read_yaml("base: &b {x: 1, y: 2}\nuse: {<<: *b, y: 3}\nlist: &l [1, 2]\nagain: *l\n")
    assert d["use"] == {"x": 1, "y": 3}
    assert d["again"] is d["list"]


def test_nested_anchors_are_bounded_everywhere(tmp_path):
    assert len(HOSTILE.encode()) < 1000
    t0 = time.perf_counter()
    with pytest.raises(NetlistError) as ei:
        load_netlist_text(HOSTILE, file="lol.yaml")
    assert time.perf_counter() - t0 < 5
    assert str(ei.value).startswith("lol.yaml:") and "aliases expand to more than" in str(ei.value)
    # an overlay, a --set value, a calibration problem: the same bound
    net = tmp_path / "n.yaml"
    net.write_text("components:\n  t: {type: hydraulic.Tank}\n")
    ov = tmp_path / "ov.yaml"
    ov.write_text("\n".join(["x:", *_laughs(), "t.p: *l8"]) + "\n")
    with pytest.raises(NetlistError, match=r"ov\.yaml:\d+:\d+: YAML aliases expand"):
        load_netlist(net, overlays=[ov])
    bomb = "[&l0 [1, 1, 1, 1, 1, 1, 1, 1, 1]" + "".join(
        f", &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]" for i in range(1, 9)) + "]"
    with pytest.raises(NetlistError, match=r"^--set: t\.p: "):   # kept as text: not a quantity
        load_netlist(net, overrides={"t.p": bomb})
    prob = tmp_path / "p.yaml"
    prob.write_text("\n".join(["name: lol", "x:", *_laughs(), "rig: *l8"]) + "\n")
    with pytest.raises(ProblemError, match=r"p\.yaml:\d+:\d+: YAML aliases expand"):
        load_problem(prob)


def test_only_values_added_by_aliases_count(monkeypatch):
    monkeypatch.setattr(yamlmarks, "MAX_ALIAS_EXPANSION", 1000)
    assert len(read_yaml("a: [" + ", ".join(["1"] * 5000) + "]\n")["a"]) == 5000
    text = "a: &a [" + ", ".join(["1"] * 200) + "]\nb: [*a, *a, *a, *a]\n"
    assert len(read_yaml(text)["b"]) == 4
    with pytest.raises(NetlistError, match="aliases expand"):
        read_yaml(text.replace("*a]", "*a, *a, *a]"))


@pytest.mark.parametrize("text", [
    "a: " + "[" * 150 + "]" * 150 + "\n",                            # short: the C composer
    "a: " + "[" * 150 + "]" * 150 + "\n" + "# -\n" * 1600,           # long: events first
    "a: " + "[" * 30000 + "]" * 30000 + "\n",                        # would crash libyaml
], ids=["short", "long", "very-deep"])
def test_deep_nesting_is_an_error_not_a_crash(text):
    with pytest.raises(NetlistError, match=r"^deep\.yaml:1:\d+: YAML nested too deeply"):
        read_yaml(text, file="deep.yaml")


def test_nesting_through_aliases_is_bounded():
    lines = ["a0: &a0 " + "[" * 20 + "1" + "]" * 20]
    for i in range(1, 8):
        lines.append(f"a{i}: &a{i} " + "[" * 20 + f"*a{i - 1}" + "]" * 20)
    with pytest.raises(NetlistError, match="nested too deeply"):
        read_yaml("\n".join(lines) + "\n")
    assert read_yaml("\n".join(lines[:4]) + "\n")["a3"]


def test_recursive_aliases():
    with pytest.raises(NetlistError, match=r"^<string>:1:4: recursive YAML alias"):
        read_yaml("a: &x [1, *x]\n")
    d = read_yaml("a: &x [1, *x]\n", allow_recursion=True)     # the netlist names the user
    assert d["a"][1] is d["a"]
    with pytest.raises(NetlistError) as ei:
        load_netlist_text("parameters: {a: &x [*x]}\ncomponents: {c: {type: hydraulic.Tank, "
                          "p: $a}}\n", file="net.yaml")
    assert "c.p" in str(ei.value)


def test_shipped_files_load_unchanged():
    root = Path(__file__).resolve().parents[1] / "netlists"
    for f in sorted(root.glob("*.yaml")):
        d = read_yaml(f)
        assert isinstance(d, MDict), f
