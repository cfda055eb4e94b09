"""Bugs injected at run time into the compiler's side must end in exit 4, never a wrong answer.

Each test patches one stage (the expansion: a quantifier that drops an element, a definition
whose arguments are swapped; the lowering: S at instant 0, X at K; the step invariants: boxes
one unit too tight) and runs `cosmopc solve` in-process on a spec whose answer the bug changes.
A wrong sat trace must be stopped by certification from the source, a wrong unsat answer by the
unsat check (`--verify all`, and the default rule, which checks these small specs).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang.passes import expand
from cosmop_lang.temporal import lower, reach


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "spec.cltl"
    path.write_text(text, encoding="utf-8")
    return path


def _drop_last_element(monkeypatch: pytest.MonkeyPatch) -> None:
    """`exists j in S:` skips the set's last element (the bug of the issue's experiment)."""
    def quantifier(self, node, env):
        if node.op == "exists":
            from cosmop_lang.checks.symbols import resolve_set

            def shorter(table, ref):
                info = resolve_set(table, ref)
                return type(info)(info.name, info.elements[:-1], info.span, info.records)

            monkeypatch.setattr(expand, "resolve_set", shorter)
            try:
                return _QUANTIFIER(self, node, env)
            finally:
                monkeypatch.setattr(expand, "resolve_set", _RESOLVE)
        return _QUANTIFIER(self, node, env)

    monkeypatch.setitem(expand._HANDLERS, "exists", quantifier)


_QUANTIFIER = expand.Expander._quantifier
_RESOLVE = expand.resolve_set

ITEMS = """\
set Items = {a, b}
var f[Items]: bool
var p: bool
"""


def test_a_quantifier_dropping_an_element_is_stopped_by_certification(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _write(tmp_path, ITEMS + "spec !(exists j in Items: f[j] & p) & f[b] & p\n")
    assert run_cli("solve", spec, "--bound", "0").exit_code == 1  # unsat, correctly
    _drop_last_element(monkeypatch)
    result = run_cli("solve", spec, "--bound", "0")
    assert result.exit_code == 4
    assert "certification failed: the solver's model violates spec 1" in result.stderr
    assert "judged from the source program" in result.stderr


def test_a_quantifier_dropping_an_element_is_stopped_by_the_unsat_check(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _write(tmp_path, ITEMS + "spec (exists j in Items: f[j] & !f[a])\n")
    assert run_cli("solve", spec, "--bound", "0").exit_code == 0
    _drop_last_element(monkeypatch)
    result = run_cli("solve", spec, "--bound", "0", "--verify", "all")
    assert result.exit_code == 4
    assert "unsat check failed: yices answered unsat within bound 0, but z3 answered sat" \
        in result.stderr
    assert "its model passes certification from the source, so the unsat answer is wrong" \
        in result.stderr
    # --verify sat does not check the unsat answer: the wrong answer goes through (exit 1)
    assert run_cli("solve", spec, "--bound", "0", "--verify", "sat").exit_code == 1


def _swap_arguments(monkeypatch: pytest.MonkeyPatch) -> None:
    """A call of a two-parameter definition binds its arguments the wrong way round."""
    original = expand.Expander._call

    def call(self, node, env):
        d = self.table.defs.get(node.attr)
        if d is not None and d.params and len(d.params) == 2:
            node = type(node)(node.op, node.args[::-1], node.attr, node.span)
        return original(self, node, env)

    monkeypatch.setitem(expand._HANDLERS, "call", call)


SUB = """\
var c: int
var d: int
def diff(a, b) := a - b
"""


def test_swapped_definition_arguments_are_stopped_by_certification(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _write(tmp_path, SUB + "spec diff(c, d) == 1\n")
    _swap_arguments(monkeypatch)
    result = run_cli("solve", spec, "--bound", "0")
    assert result.exit_code == 4
    assert "violates spec 1" in result.stderr and "judged from the source" in result.stderr


def test_swapped_definition_arguments_are_stopped_by_the_unsat_check(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _write(tmp_path, SUB + "spec diff(c, d) == 1 & c == 5 & d == 4\n")
    _swap_arguments(monkeypatch)
    result = run_cli("solve", spec, "--bound", "0")  # the default rule checks this small spec
    assert result.exit_code == 4
    assert "answered sat on the plain encoding" in result.stderr


def test_since_wrong_at_instant_0_is_stopped_by_the_unsat_check(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _write(tmp_path, "var p: bool\nvar q: bool\nspec (p S q) & q\n")
    assert run_cli("solve", spec, "--bound", "1").exit_code == 0
    original = lower.Lowering._past

    def past(self, n):
        out = original(self, n)
        return [self.b.false] + out[1:] if n.op == "S" else out

    monkeypatch.setitem(lower._RULES, "S", past)
    assert run_cli("solve", spec, "--bound", "1", "--verify", "sat").exit_code == 1  # wrong
    result = run_cli("solve", spec, "--bound", "1", "-f", "json")
    assert result.exit_code == 4
    assert "unsat check failed: yices answered unsat within bound 1, but z3 answered sat" \
        in result.stderr


def test_strong_next_true_at_the_last_instant_is_stopped_by_certification(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _write(tmp_path, "var p: bool\nspec last(X p)\n")
    original = lower.Lowering._next

    def strong_is_weak(self, n):
        out = original(self, n)
        return out[:-1] + [self.b.true]

    monkeypatch.setitem(lower._RULES, "X", strong_is_weak)
    result = run_cli("solve", spec, "--bound", "2")
    assert result.exit_code == 4
    assert "certification failed" in result.stderr


COUNTER = """\
var c: int
init c == 0
primitive Inc := next(c) == c + 1
primitive Stay := next(c) == c
spec F(c == 2)
"""


def test_step_invariant_boxes_too_tight_are_named_by_the_unsat_check(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    spec = _write(tmp_path, COUNTER)
    assert run_cli("solve", spec, "--bound", "3").exit_code == 0
    original = reach._bounds

    def tight(sym, sort, iv, known):
        lo, hi = iv
        if sort != "Bool" and hi is not None:
            hi = hi - 1
        return original(sym, sort, (lo, hi), known)

    monkeypatch.setattr(reach, "_bounds", tight)
    assert run_cli("solve", spec, "--bound", "3", "--verify", "sat").exit_code == 1  # wrong
    result = run_cli("solve", spec, "--bound", "3")
    assert result.exit_code == 4
    assert "the step invariants (temporal.reach) are wrong: yices answered unsat within " \
        "bound 3 with them and sat without them" in result.stderr
