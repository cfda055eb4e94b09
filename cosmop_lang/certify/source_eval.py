"""Certification against the source program: a trace judged by the semantics read from the AST.

`certify_source` takes the parsed modules (a file and its imports), the scene, the `--const`
overrides and a trace (a value per variable instance per instant) and checks every piece of the
program as written: each `spec` and `init` line at instant 0, each primitive instance
`action == P[e] -> body` and each `frame` at every step 0..K-1, and that every value lies in
its type (an enum's value is one of its members). It raises a `CertificationError` naming the
piece and the instant that fails. It shares no code with the compiler's expansion, lowering or
encoding: the rows come from `certify.source_semantics` over Python values.

`derive_plan` reads the plan of a certified trace on this side (step k+1 = the action at k and
the state at k+1) and `check_plan` compares it with the plan the compiler's side printed.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

from ..deep import deep
from ..errors import CertificationError
from ..ir import program as P
from ..scene.model import Scene
from .source_program import ACTION, ACTION_ENUM, Piece, SourceProgram, read_program
from .source_semantics import Interpreter

Key = tuple[str, tuple[str, ...]]

_REL = {
    "==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b,
}
_ARITH = {
    "neg": lambda a: -a, "add": lambda a, b: a + b, "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b, "div": lambda a, b: Fraction(a) / b, "min": min, "max": max,
    "abs": abs,
}


class ConcreteAlgebra:
    """The interpreter's operations on the values of one trace (enums as member indices)."""

    def __init__(self, values: dict[Key, list[Any]]) -> None:
        self.values = values

    def var(self, key: Key, k: int) -> Any:
        return self.values[key][k]

    def and_(self, xs: list[Any]) -> bool:
        return all(xs)

    def or_(self, xs: list[Any]) -> bool:
        return any(xs)

    def not_(self, x: Any) -> bool:
        return not x

    def implies(self, a: Any, b: Any) -> bool:
        return (not a) or bool(b)

    def iff(self, a: Any, b: Any) -> bool:
        return bool(a) == bool(b)

    def rel(self, op: str, a: Any, b: Any) -> bool:
        return _REL[op](a, b)

    def arith(self, op: str, args: list[Any]) -> Any:
        return _ARITH[op](*args)

    def ite(self, c: Any, a: Any, b: Any) -> Any:
        return a if c else b

    def until(self, phi: list[Any], psi: list[Any]) -> list[bool]:
        """φ U ψ at k by its definition, read through the first witness: if some i ≥ k has ψ
        with φ on [k, i), the first i ≥ k with ψ has too, so φ U ψ holds at k exactly when
        that i exists and no j in [k, i) lacks φ (linear in K instead of quadratic)."""
        K = len(psi) - 1
        out = [False] * (K + 1)
        first_psi = first_gap = None  # the first i >= k with ψ, and with ¬φ
        for k in range(K, -1, -1):
            if psi[k]:
                first_psi = k
            if not phi[k]:
                first_gap = k
            out[k] = first_psi is not None and (first_gap is None or first_psi <= first_gap)
        return out

    def since(self, phi: list[Any], psi: list[Any]) -> list[bool]:
        """φ S ψ at k: the same reading, mirrored (the last i ≤ k with ψ, φ on (i, k])."""
        out = [False] * len(psi)
        last_psi = last_gap = None
        for k in range(len(psi)):
            if psi[k]:
                last_psi = k
            if not phi[k]:
                last_gap = k
            out[k] = last_psi is not None and (last_gap is None or last_psi >= last_gap)
        return out


def trace_values(prog: SourceProgram, values: dict[Key, list[Any]], bound: int
                 ) -> dict[Key, list[Any]]:
    """The trace's values checked against the declared types; enums become member indices."""
    out: dict[Key, list[Any]] = {}
    for var in prog.vars.values():
        members = prog.enums.get(var.type)
        for index in var.instances:
            key = (var.name, index)
            label = var.name + (f"[{', '.join(index)}]" if index else "")
            row = values.get(key)
            if row is None or len(row) != bound + 1:
                raise CertificationError(
                    f"certification failed: the trace has no value of {label} at every instant "
                    f"0..{bound}")
            checked = []
            for k, v in enumerate(row):
                ok = True
                if var.type == "bool":
                    ok = isinstance(v, bool)
                elif var.type == "int":
                    ok = isinstance(v, int) and not isinstance(v, bool)
                elif var.type == "real":
                    ok = isinstance(v, (int, Fraction)) and not isinstance(v, bool)
                elif members is not None:
                    ok = isinstance(v, str) and v in members
                    v = members.index(v) if ok else v
                if not ok:
                    raise CertificationError(
                        f"certification failed: {label} at instant {k} is {v!r}, not a value "
                        f"of type {var.type}")
                checked.append(v)
            out[key] = checked
    return out


@deep
def certify_source(modules: list[P.Module], scene: Scene | None, consts: dict[str, Any] | None,
                   values: dict[Key, list[Any]], bound: int, loop: int | None = None,
                   turns: int | None = None) -> SourceProgram:
    """Check every piece of the program on the trace; raise a CertificationError if one fails.

    `values` maps (variable, index) to its values at 0..bound (enums as member names). With
    `loop` the trace is a lasso (its last state followed by state `loop`), judged with its loop
    unrolled `turns` more times for the past (`certify.lasso`)."""
    prog = read_program(modules, scene, consts)
    numeric = trace_values(prog, values, bound)
    failed = first_violation(prog, numeric, bound, loop, turns or 1)
    if failed is not None:
        piece, k = failed
        where = piece.span.location() if piece.span is not None else "?"
        raise CertificationError(
            f"certification failed: the solver's model violates {piece.label} ({where}) "
            f"at instant {k}, judged from the source program; this is a bug in "
            "cosmop-lang, please report it with the input files", piece.span)
    return prog


def first_violation(prog: SourceProgram, numeric: dict[Key, list[Any]], bound: int,
                    loop: int | None = None, turns: int = 1) -> tuple[Piece, int] | None:
    """The first piece (in program order) and instant the trace violates; None if none.

    `numeric` holds the values with enums as member indices (see `trace_values`); with `loop`
    the trace is a lasso, whose steps include the one from `bound` back to `loop`."""
    steps = bound
    if loop is None:
        interp = Interpreter(prog, bound, ConcreteAlgebra(numeric))
    else:
        from .lasso import unroll

        numeric, last, after = unroll(numeric, bound, loop, turns)
        interp = Interpreter(prog, last, ConcreteAlgebra(numeric), loop=after)
        steps = bound + 1
    actions = numeric.get((ACTION, ()))
    for piece in prog.pieces:
        env: dict[str, Any] = {}
        if piece.instance is not None:
            bindings = piece.instance.primitive.bindings
            env = {b.name: e for b, e in zip(bindings, piece.instance.elements)}
        rows = interp.formula(piece.formula, env).rows
        if piece.instants == "initial":
            instants = [0]
        elif piece.instance is not None:
            assert actions is not None
            index = prog.enums[ACTION_ENUM].index(piece.instance.member)
            instants = [k for k in range(steps) if actions[k] == index]
        else:
            instants = list(range(steps))
        for k in instants:
            if not rows[k]:
                return piece, k
    return None


def derive_plan(prog: SourceProgram, values: dict[Key, list[Any]], bound: int,
                loop: int | None = None) -> list[dict[str, Any]] | None:
    """The plan of a trace, read on the certifier's side; None without primitives.

    Step k+1 is the action at k (primitive and elements) with the pose (x, y, heading) and the
    objects (bx, by, carried) at k+1, as docs/language.md describes it. On a lasso (`loop`)
    there is one step more, from state `bound` to state `loop`."""
    if ACTION not in prog.vars:
        return None
    pose_keys = [(n, ()) for n in ("x", "y", "heading")]
    has_pose = all(n in prog.vars and not prog.vars[n].instances[0] for n in ("x", "y", "heading"))
    fields = {"bx": "x", "by": "y", "carried": "carried"}
    plan = []
    succ = list(range(1, bound + 1)) + ([loop] if loop is not None else [])
    for k, after in enumerate(succ):
        inst = prog.instances[values[(ACTION, ())][k]]
        objects: dict[str, dict[str, Any]] = {}
        for name, field in fields.items():
            var = prog.vars.get(name)
            if var is None:
                continue
            for index in var.instances:
                if len(index) == 1:
                    objects.setdefault(index[0], {})[field] = values[(name, index)][after]
        plan.append({
            "step": k + 1,
            "primitive": inst.primitive.name,
            "args": [e.name for e in inst.elements],
            "pose": [values[key][after] for key in pose_keys] if has_pose else None,
            "objects": objects,
        })
    return plan


def _exact(value: Any) -> Any:
    """A plan value as an exact number (JSON floats, decimal and fraction strings alike)."""
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, (int, Fraction)):
        return Fraction(value)
    if isinstance(value, float):
        return Fraction(repr(value))
    if isinstance(value, str):
        try:
            return Fraction(value)
        except ValueError:
            return value
    if isinstance(value, list):
        return [_exact(v) for v in value]
    if isinstance(value, dict):
        return {k: _exact(v) for k, v in value.items()}
    return value


def check_plan(derived: list[dict[str, Any]] | None, printed: list[dict[str, Any]] | None
               ) -> None:
    """The plan the compiler's side prints must be the one read here from the trace."""
    if derived is None and printed is None:
        return
    if derived is None or printed is None or len(derived) != len(printed):
        raise CertificationError(
            "certification failed: the plan printed does not match the plan of the certified "
            "trace (a different number of steps); this is a bug in cosmop-lang")
    for mine, theirs in zip(derived, printed):
        if _exact(mine) != _exact(theirs):
            raise CertificationError(
                f"certification failed: step {mine['step']} of the plan printed does not match "
                f"the certified trace ({theirs!r} printed, {mine!r} in the trace); this is a "
                "bug in cosmop-lang")
