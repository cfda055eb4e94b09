"""Certification of a whole program: every constraint judged on a trace by the evaluator.

The evaluator (`certify.evaluate`) reads the semantics, never the encoding; this driver checks
that enum values are members, then asks it for each constraint at the instants it must hold.
Then the trace is judged again from the parsed source (`certify.source_eval`), which also
covers the expansion (definitions, quantifiers, scene fields, constants, primitives).
"""

from __future__ import annotations

from ..deep import deep
from ..errors import CertificationError
from ..ir.constraints import Program
from ..model.trace import Trace
from .evaluate import Evaluator


@deep
def certify(program: Program, trace: Trace) -> None:
    """Check every constraint on the trace with the semantic evaluator; raise if one fails."""
    table = program.table
    enum_index = {m: i for e in table.enums.values() for i, m in enumerate(e.members)}
    values = trace.numeric_values()
    for key, row in values.items():
        enum = table.vars[key[0]].type.enum_name
        if enum is not None:
            n = len(table.enums[enum].members)
            for k, v in enumerate(row):
                if not (isinstance(v, int) and 0 <= v < n):
                    raise CertificationError(
                        f"certification failed: {key[0]} at instant {k} is {v!r}, not a member")
    if trace.loop is None:
        evaluator = Evaluator(values, trace.bound, enum_index)
    else:  # a lasso: its past unrolled, its steps include the one from K back to the loop
        from .lasso import past_turns, unroll

        turns = past_turns([c.formula for c in program.constraints])
        long_values, last, after = unroll(values, trace.bound, trace.loop, turns)
        evaluator = Evaluator(long_values, last, enum_index, loop=after)
    steps = trace.bound + (1 if trace.loop is not None else 0)
    for c in program.constraints:
        truth = evaluator.truth(c.formula)
        instants = [0] if c.instants == "initial" else list(range(steps))
        for k in instants:
            if not truth[k]:
                raise CertificationError(
                    f"certification failed: the solver's model violates {c.name} "
                    f"({c.span.location() if c.span else program.source.name}) at instant {k}; "
                    "this is a bug in cosmop-lang, please report it with the input files",
                    c.span)
    certify_from_source(program, trace)


def certify_from_source(program: Program, trace: Trace) -> None:
    """Judge the trace by the semantics read from the parsed source (`certify.source_eval`),
    independently of the expansion and the encoding; raise if a piece fails."""
    from .source_eval import certify_source

    turns = None
    if trace.loop is not None:
        from .lasso import past_turns

        turns = past_turns([c.formula for c in program.constraints])
    certify_source(program.modules, program.scene, program.overrides, trace.values,
                   trace.bound, loop=trace.loop, turns=turns)
