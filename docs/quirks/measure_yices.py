"""Measure yices-smt2 (as the yices backend runs it), yices-smt2 --mcsat and z3 on problems
shaped like ours; the figures of docs/backends.md ("yices's runaway branch and bound").

    python docs/quirks/measure_yices.py [--per-source 150] [--limit 5] [--backend]

Problems (each compiled by cosmop-lang, bounds 0..4 unless said):
  core     random specs of the whole core (tests/strategies.py), QF_LIA or QF_LIRA
  frame    `frame φ` + `spec F p` over bool/int/real/enum/indexed variables
           (tests/test_templates.py); the int-only variant has no `r` and no division
  prim     primitives and frames over x, y, c, d (int), r (real), a Mode enum and flags
  systems  random small unbounded integer systems (3-8 variables, coefficients to ±20),
           QF_LIA: not our shape, a stress test for branch and bound
  mutants  docs/quirks/yices-lira-hang.smt2 with one or two constants changed, QF_LIRA
For each: the answer and time of `yices-smt2 --incremental --verbosity=3` (the verbosity only
prints; the rounds of branch and bound are counted from its stderr), `yices-smt2 --mcsat
--incremental` (without produce-unsat-assumptions, which mcsat refuses) and `z3 -in`, each
with `--limit` seconds; with `--backend`, also the yices backend itself (its rescue included).
"""

from __future__ import annotations

import argparse
import random
import re
import statistics
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from cosmop_lang.backends.yices_binary import yices_smt2_path
from cosmop_lang.compiler import compile_problem, load_program

PREAMBLE = "(set-option :produce-models true)\n(set-option :produce-unsat-assumptions true)\n"
ROUND = "(branch & bound:"


def z3_path() -> str:
    found = Path(sys.executable).parent / "z3"
    return str(found) if found.exists() else "z3"


def compiled(text: str, bound: int) -> tuple[str, str] | None:
    """(logic, script as the pipe session sends it) of a spec, or None if it does not compile."""
    try:
        problem = compile_problem(load_program(text), bound, max_terms=200_000).problem
    except Exception:  # noqa: BLE001 - a generated spec the compiler refuses is skipped
        return None
    script = (PREAMBLE + f"(set-logic {problem.logic})\n" + problem.declarations_text()
              + problem.body + "(check-sat)\n")
    return problem.logic, script


def our_shapes(per_source: int) -> Iterator[tuple[str, str, str]]:
    """(logic, source, script): `per_source` problems per (logic, source) of core/frame/prim."""
    import test_templates as templates
    from strategies import random_core_spec

    decls_int = templates.DECLS.replace("var r: real\n", "")
    prim_decls = ("var x: int\nvar y: int\nvar c: int\nvar d: int\nvar p: bool\nvar q: bool\n"
                  "enum Mode { Idle, Move, Grab }\nvar m: Mode\nset Objs = {s1, s2}\n"
                  "var f[Objs]: bool\nvar v[Objs]: int\n")

    def intify(text: str) -> str:
        return re.sub(r"\br\b", "d", text).replace(" / 2)", " + 1)")

    def primitives(rng: random.Random, real: bool) -> str:
        fix = (lambda t: t) if real else intify
        lines = [f"primitive P{i} := {fix(templates._formula(rng, 2))}"
                 for i in range(rng.randint(1, 3))]
        lines.append(f"primitive Go := -{rng.randint(1, 5)} <= next(x) - x <= {rng.randint(1, 5)}"
                     " & next(y) == y")
        if rng.random() < 0.6:
            lines.append(f"frame {fix(templates._formula(rng, 2))}")
        lines.append(f"init x == 0 & y == {rng.randint(-2, 2)}")
        lines.append(f"spec F(x >= {rng.randint(1, 6)} & {fix(templates._formula(rng, 1))})")
        return prim_decls + ("var r: real\n" if real else "") + "\n".join(lines) + "\n"

    wanted = {(logic, source) for logic in ("QF_LIA", "QF_LIRA")
              for source in ("core", "frame", "prim")}
    count = dict.fromkeys(wanted, 0)
    draw = random.Random(12345)
    seed = 0
    while any(n < per_source for n in count.values()) and seed < 200 * per_source:
        seed += 1
        rng, bound, kind = random.Random(seed), draw.randint(0, 4), seed % 5
        if kind in (0, 1):
            source, text = "core", random_core_spec(seed, draw.randint(2, 4)).text
        elif kind == 2:
            source, text = "frame", templates.DECLS + f"frame {templates._formula(rng, 3)}\nspec F p\n"
        elif kind == 3:
            source = "frame"
            text = decls_int + f"frame {intify(templates._formula(rng, 3))}\nspec F p\n"
        else:
            source, text = "prim", primitives(rng, draw.random() < 0.5)
        done = compiled(text, bound)
        if done is None or (done[0], source) not in wanted or count[(done[0], source)] >= per_source:
            continue
        count[(done[0], source)] += 1
        yield done[0], source, done[1]


def systems(n: int) -> Iterator[tuple[str, str, str]]:
    rng = random.Random(7)

    def num(v: int) -> str:
        return str(v) if v >= 0 else f"(- {-v})"

    for _ in range(n):
        nv = rng.randint(3, 8)
        lines = [f"(declare-fun x{j} () Int)" for j in range(nv)]
        for relations in (["="] * rng.randint(1, 4), [rng.choice(["<=", ">=", "<", ">"])
                                                      for _ in range(rng.randint(1, 6))]):
            for rel in relations:
                terms = " ".join(f"(* {num(rng.randint(-20, 20))} x{j})"
                                 for j in rng.sample(range(nv), rng.randint(2, nv)))
                lines.append(f"(assert ({rel} (+ {terms}) {num(rng.randint(-50, 50))}))")
        yield "QF_LIA", "systems", PREAMBLE + "(set-logic QF_LIA)\n" + "\n".join(lines) + "\n(check-sat)\n"


def mutants(n: int) -> Iterator[tuple[str, str, str]]:
    text = (ROOT / "docs" / "quirks" / "yices-lira-hang.smt2").read_text(encoding="utf-8")
    head, body = text.split("(define-fun", 1)
    body = "(define-fun" + body
    literals = list(re.finditer(r"(?<![\w@.!])(\d+)(\.0)?(?![\w@])", body))
    rng = random.Random(1)
    for _ in range(n):
        mutant = body
        for m in sorted(rng.sample(literals, rng.randint(1, 2)), key=lambda m: -m.start()):
            value = abs(int(m.group(1)) + rng.choice([-2, -1, 1, 2, 3]))
            mutant = mutant[: m.start()] + str(value) + (m.group(2) or "") + mutant[m.end():]
        yield "QF_LIRA", "mutants", head + mutant


def run(argv: list[str], script: str, limit: float) -> tuple[str, float, int]:
    """(answer or 'timeout', seconds, rounds of branch and bound printed)."""
    start = time.monotonic()
    try:
        done = subprocess.run(argv, input=script, capture_output=True, text=True,
                              timeout=limit, check=False)
        out, err = done.stdout, done.stderr
        answer = out.split()[0] if out.strip() else "<nothing>"
        if "error" in out:
            answer = "error"
    except subprocess.TimeoutExpired as exc:
        answer = "timeout"
        err = exc.stderr or ""
        err = err.decode(errors="replace") if isinstance(err, bytes) else err
    return answer, time.monotonic() - start, err.count(ROUND)


def through_backend(script: str, limit: float) -> tuple[str, float, str]:
    from cosmop_lang.backends import get_backend

    logic = re.search(r"\(set-logic (\w+)\)", script).group(1)  # type: ignore[union-attr]
    declarations = re.findall(r"\(declare-fun (\S+) \(\) (\w+)\)", script)
    body = "".join(line + "\n" for line in script.splitlines()
                   if line.startswith(("(define-fun", "(assert")))
    start = time.monotonic()
    with get_backend("yices").open(logic) as session:
        session.add(declarations, body)
        result = session.check((), limit)
        if result.status == "sat":
            session.values(declarations)
    return result.status, time.monotonic() - start, result.winner


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--per-source", type=int, default=150)
    parser.add_argument("--systems", type=int, default=500)
    parser.add_argument("--mutants", type=int, default=300)
    parser.add_argument("--limit", type=float, default=5.0)
    parser.add_argument("--backend", action="store_true", help="also time the yices backend")
    args = parser.parse_args()
    yices = yices_smt2_path() or "yices-smt2"
    solvers = {
        "yices": [yices, "--incremental", "--verbosity=3"],
        "mcsat": [yices, "--mcsat", "--incremental"],
        "z3": [z3_path(), "-in"],
    }
    rows: dict[tuple[str, str], list[dict[str, object]]] = {}
    problems = [*our_shapes(args.per_source), *systems(args.systems), *mutants(args.mutants)]
    for logic, source, script in problems:
        row: dict[str, object] = {}
        for name, argv in solvers.items():
            text = script.replace(PREAMBLE, PREAMBLE.split("\n")[0] + "\n") if name == "mcsat" \
                else script
            row[name], row[name + "_s"], rounds = run(argv, text, args.limit)
            if name == "yices":
                row["rounds"] = rounds
        if args.backend:
            row["backend"], row["backend_s"], row["winner"] = through_backend(script, args.limit)
        rows.setdefault((logic, source), []).append(row)
    names = [*solvers, *(["backend"] if args.backend else [])]
    for (logic, source), group in sorted(rows.items()):
        print(f"{logic} {source}: {len(group)} problems")
        for name in names:
            answers = [r[name] for r in group]
            times = sorted(float(r[name + "_s"]) for r in group if r[name] in ("sat", "unsat"))
            line = (f"  {name:7} sat {answers.count('sat'):3}  unsat {answers.count('unsat'):3}  "
                    f"no answer {len(answers) - len(times):3}")
            if times:
                line += (f"  | median {statistics.median(times) * 1000:6.1f} ms, "
                         f"max {times[-1] * 1000:7.1f} ms, sum {sum(times):6.2f} s")
            if name == "backend":
                line += f"  | answered by z3: {sum(r['winner'] == 'z3' for r in group)}"
            print(line)
        answered = [int(str(r["rounds"])) for r in group if r["yices"] in ("sat", "unsat")]
        if answered:
            print(f"  rounds of branch and bound in the checks yices answered: max {max(answered)}")
        definite = [{r[n] for n in names} & {"sat", "unsat"} for r in group]
        print(f"  disagreements: {sum(len(d) > 1 for d in definite)}")


if __name__ == "__main__":
    main()
