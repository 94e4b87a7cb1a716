"""Generate plain Python/numpy source from a CasADi SX function.

Used to give reference integrators (scipy's ``solve_ivp``) *the same equations* as the
compiled CasADi path, evaluated as a numpy right-hand side, so benchmarks compare solvers
and not models. The generated function takes the same inputs as the SX function (dense 1-D
arrays) and returns dense numpy arrays; it walks CasADi's instruction list (one Python
statement per SX operation).
"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

_UN = {
    ca.OP_NEG: "-{0}", ca.OP_EXP: "_m.exp({0})", ca.OP_LOG: "_m.log({0})",
    ca.OP_SQRT: "_m.sqrt({0})", ca.OP_SQ: "({0}*{0})", ca.OP_TWICE: "(2.0*{0})",
    ca.OP_SIN: "_m.sin({0})", ca.OP_COS: "_m.cos({0})", ca.OP_TAN: "_m.tan({0})",
    ca.OP_ASIN: "_m.asin({0})", ca.OP_ACOS: "_m.acos({0})", ca.OP_ATAN: "_m.atan({0})",
    ca.OP_FLOOR: "_m.floor({0})", ca.OP_CEIL: "_m.ceil({0})", ca.OP_FABS: "abs({0})",
    ca.OP_SIGN: "(({0}>0)-({0}<0))", ca.OP_NOT: "float(not {0})", ca.OP_INV: "(1.0/{0})",
    ca.OP_SINH: "_m.sinh({0})", ca.OP_COSH: "_m.cosh({0})", ca.OP_TANH: "_m.tanh({0})",
    ca.OP_ASINH: "_m.asinh({0})", ca.OP_ACOSH: "_m.acosh({0})", ca.OP_ATANH: "_m.atanh({0})",
    ca.OP_ERF: "_m.erf({0})", ca.OP_LOG1P: "_m.log1p({0})", ca.OP_EXPM1: "_m.expm1({0})",
    ca.OP_ASSIGN: "{0}",
}
_BIN = {
    ca.OP_ADD: "({0}+{1})", ca.OP_SUB: "({0}-{1})", ca.OP_MUL: "({0}*{1})",
    ca.OP_DIV: "({0}/{1})", ca.OP_POW: "({0}**{1})", ca.OP_CONSTPOW: "({0}**{1})",
    ca.OP_LT: "float({0}<{1})", ca.OP_LE: "float({0}<={1})", ca.OP_EQ: "float({0}=={1})",
    ca.OP_NE: "float({0}!={1})", ca.OP_AND: "float(bool({0}) and bool({1}))",
    ca.OP_OR: "float(bool({0}) or bool({1}))", ca.OP_FMIN: "min({0},{1})",
    ca.OP_FMAX: "max({0},{1})", ca.OP_FMOD: "_m.fmod({0},{1})",
    ca.OP_ATAN2: "_m.atan2({0},{1})", ca.OP_COPYSIGN: "_m.copysign({0},{1})",
    ca.OP_IF_ELSE_ZERO: "({1} if {0} else 0.0)", ca.OP_HYPOT: "_m.hypot({0},{1})",
}


def to_python(f: ca.Function, name: str = "f"):
    """Return (callable, source) for an SX Function with dense vector inputs/outputs."""
    lines = [f"def {name}(*args):"]
    for i in range(f.n_in()):
        lines.append(f"    a{i} = args[{i}]")
    outs = []
    for i in range(f.n_out()):
        lines.append(f"    o{i} = _np.zeros({f.sparsity_out(i).nnz()})")
        outs.append(f"o{i}")
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        ins = f.instruction_input(k)
        out = f.instruction_output(k)
        if op == ca.OP_INPUT:
            lines.append(f"    w{out[0]} = float(a{ins[0]}[{ins[1]}])")
        elif op == ca.OP_OUTPUT:
            lines.append(f"    o{out[0]}[{out[1]}] = w{ins[0]}")
        elif op == ca.OP_CONST:
            lines.append(f"    w{out[0]} = {float(f.instruction_constant(k))!r}")
        elif op in _UN:
            lines.append(f"    w{out[0]} = " + _UN[op].format(f"w{ins[0]}"))
        elif op in _BIN:
            lines.append(f"    w{out[0]} = " + _BIN[op].format(f"w{ins[0]}", f"w{ins[1]}"))
        else:
            raise NotImplementedError(f"SX operation {op} in {f.name()}")
    lines.append(f"    return {', '.join(outs)}" + ("," if len(outs) == 1 else ""))
    src = "\n".join(lines).replace("inf", "float('inf')") + "\n"
    ns = {"_m": math, "_np": np}
    exec(compile(src, f"<codegen {name}>", "exec"), ns)
    return ns[name], src
