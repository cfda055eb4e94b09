"""Checking an unsat answer on an independent path: the plain encoding, a second solver.

`check_unsat` re-decides "no trace within bound K" with the certifier's own encoding of the
source program (`certify.source_smt`: direct unrolling, no templates, no step invariants, its
own printer), solved through an ordinary backend session by the fastest installed backend other
than the one that answered. Its answer is one of `checked:NAME` (unsat again), `timeout` (no
answer within the time given) or `no second solver`; a sat answer is a disagreement, raised as a
`CertificationError` (exit 4) that names both answers, after the model found has been judged by
`certify.source_eval` (so the message says whether the program really has a trace).
"""

from __future__ import annotations

from collections.abc import Iterable
from fractions import Fraction
from typing import Any

from ..errors import CertificationError
from ..ir import program as P
from ..scene.model import Scene
from .source_program import SourceProgram, read_program
from .source_smt import EncodingTooLarge, PlainEncoding, encode_program, symbol

#: the second solvers, fastest first (docs/benchmarks.md: yices, then z3, then cvc5)
PREFERENCE = ("yices", "z3", "cvc5")


def solver_family(name: str) -> str:
    """The solver behind a backend name: `pysmt:z3` and `smtlib:z3 -in` are both z3."""
    name = name.strip()
    for prefix in ("pysmt:", "smtlib:"):
        name = name.removeprefix(prefix)
    word = name.split()[0] if name.split() else name
    word = word.rsplit("/", 1)[-1]
    if word.startswith("yices"):
        return "yices"
    return word


def second_solver(exclude: Iterable[str]) -> str | None:
    """The fastest installed backend whose solver is none of `exclude` (None if there is none)."""
    from ..backends.registry import get_backend

    excluded = {solver_family(n) for n in exclude if n}
    for name in PREFERENCE:
        if name in excluded:
            continue
        try:
            if get_backend(name).is_installed():
                return name
        except Exception:  # noqa: BLE001, S112 - a broken backend is simply not a candidate
            continue
    return None


def encoding_size(prog: SourceProgram, bound: int) -> int:
    """The size measure of the default rule: variable instances times instants, times pieces.

    Computed from the program as written, before anything is encoded (docs/benchmarks.md)."""
    instances = sum(len(v.instances) for v in prog.vars.values())
    return instances * (bound + 1) * max(1, len(prog.pieces))


def check_unsat(modules: list[P.Module], scene: Scene | None, consts: dict[str, Any] | None,
                bound: int, exclude: Iterable[str], timeout: float | None = None,
                answered_by: str = "", turns: int | None = None) -> str:
    """Re-decide an unsat answer for bound `bound` independently (see the module docstring).

    With `turns` (infinite semantics) the answer is "no lasso": each loop index 0..bound is
    one plain problem (its loop written out `turns` more times), and every one must be unsat."""
    exclude = list(exclude)
    checker = second_solver(exclude)
    if checker is None:
        return "no second solver"
    prog = read_program(modules, scene, consts)
    loops: list[int | None] = [None] if turns is None else list(range(bound + 1))
    status = f"checked:{checker}"
    for loop in loops:
        try:
            encoding = encode_program(prog, bound, loop, turns or 1)
        except EncodingTooLarge:
            return "skipped"  # only with --verify all on a long bound: see source_smt.MAX_SHARED
        status = solve_plain(prog, encoding, bound, checker, timeout,
                             answered_by or ", ".join(exclude), loop, turns)
        if status != f"checked:{checker}":
            return status
    return status


def plain_answer(prog: SourceProgram, encoding: PlainEncoding, bound: int, checker: str,
                 timeout: float | None) -> tuple[str, dict[tuple[str, tuple[str, ...]], list[Any]]]:
    """The status of the plain encoding on backend `checker`, with the trace of a sat model."""
    from ..backends.registry import get_backend

    with get_backend(checker).open(encoding.logic) as session:
        session.add(encoding.declarations, encoding.body)  # type: ignore[arg-type]
        result = session.check((), timeout)
        if result.status != "sat":
            return result.status, {}
        model = session.values(encoding.declarations)  # type: ignore[arg-type]
    return "sat", _trace_values(prog, model, bound)


def solve_plain(prog: SourceProgram, encoding: PlainEncoding, bound: int, checker: str,
                timeout: float | None, answered_by: str, loop: int | None = None,
                turns: int | None = None) -> str:
    status, values = plain_answer(prog, encoding, bound, checker, timeout)
    if status == "unsat":
        return f"checked:{checker}"
    if status != "sat":
        return "timeout"
    from .source_eval import certify_source

    try:
        certify_source(prog.modules, prog.scene, prog.overrides, values, bound, loop=loop,
                       turns=turns)
    except CertificationError as e:
        verdict = f"its model fails certification ({e}), so the plain encoding is at fault"
    else:
        verdict = "its model passes certification from the source, so the unsat answer is wrong"
    lasso = f" (a lasso back to state {loop})" if loop is not None else ""
    raise CertificationError(
        f"unsat check failed: {answered_by} answered unsat within bound {bound}, but {checker} "
        f"answered sat{lasso} on the plain encoding of the source program; {verdict}. This is a bug in "
        "cosmop-lang, please report it with the input files")


def _trace_values(prog: SourceProgram, model: dict[str, Any], bound: int
                  ) -> dict[tuple[str, tuple[str, ...]], list[Any]]:
    """A model of the plain encoding as a trace (enums by member name)."""
    values = {}
    for var in prog.vars.values():
        members = prog.enums.get(var.type)
        for index in var.instances:
            row = []
            for k in range(bound + 1):
                v = model[symbol((var.name, index), k)]
                if var.type == "bool":
                    v = bool(v)
                elif var.type == "int":
                    v = int(v)
                elif var.type == "real":
                    v = Fraction(v)
                elif members is not None:
                    v = members[int(v)] if 0 <= int(v) < len(members) else int(v)
                row.append(v)
            values[(var.name, index)] = row
    return values
