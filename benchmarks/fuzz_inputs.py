"""The inputs of `benchmarks.fuzz_cli`: one seeded generator per kind, and the calls each makes.

`make_input(seed, folder, context)` writes the files of input `seed` into `folder` and returns
an `Input`: its kind and its calls, each a `Call` (a `cosmopc` argv, or an `LspSession` for the
language server). Every input is a pure function of its seed (and of the good Clean Up plan in
`context`), so a failure is reproduced by its seed alone.

Kinds (`MIX` gives their shares):

- `valid`     a random well-typed spec (tests/strategies.py: the core, quantifiers, Booleans);
              check, compile, solve at a small bound (sometimes --bound auto, --format json,
              --verify all, the other backend), fmt in place (sometimes then fmt --check: it
              must find nothing to do, and fmt --diff); where `cosmopc verify` exists, verify
              with one `spec` line made a `property`
- `mutant`    one to three edits of such a spec or of the Clean Up task; the same calls
- `soup`      token soup and random bytes; check, compile, fmt
- `scene`     a mutated Clean Up scene; check --scene, and (35 %) plot --plan with the good plan
- `plan`      a mutated Clean Up plan; run --plan (a short --max-time), and (40 %) plot --plan
- `run`       the first steps of the good plan among 0-2 people, a short --max-time
- `lsp`       a document (valid, mutant or soup) edited in a language-server session: didOpen,
              didChange (whole and ranged), hover, definition, references, completion,
              symbols, rename (to good and bad names), prepareRename, code actions, the
              cosmop.solve command (small bounds, odd arguments), formatting (twice: the
              second must change nothing)
- `campaign`  a mutated campaign or sweep config of a tiny scene, run in-process (--workers 0)
"""

from __future__ import annotations

import json
import random
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
TESTS = ROOT / "tests"
CLEANUP = ROOT / "examples" / "cleanup"
#: the share of each kind of input (per 1000): cheap kinds often, the costly ones less
MIX = (("valid", 380), ("mutant", 260), ("soup", 110), ("scene", 45), ("plan", 40),
       ("run", 5), ("lsp", 150), ("campaign", 10))
#: the solver's own limit on every solve (a hard mutant answers unknown instead of running on)
SOLVER_TIMEOUT = "5"
#: the run's limit on every call (`--timeout` is from reading the input to the answer)
RUN_TIMEOUT = "10"

#: the tiny world of the campaign inputs: a robot crossing an empty 4 m room
TINY_SCENE = """\
[workspace]
x = 0
y = 0
l = 4000
[agent]
l = 400
[robot]
at = [-1200, 0, 0]
"""
TINY_TASK = """\
import cosmop
scene world
bound 2
spec last(900 <= x <= 1300 & -200 <= y <= 200)
"""


@dataclass
class LspSession:
    """What one document does in the language server: its first text and the operations that
    follow, each ("change", text) / ("edit", range, text) / (request method, position)."""

    name: str
    text: str
    operations: list[tuple[Any, ...]]


@dataclass
class Call:
    """One call of an input: a `cosmopc` argv (or an LSP session), and the files an error on
    exit 2 may name (`folder_errors`: any file in the input's folder)."""

    command: str
    argv: list[str] = field(default_factory=list)
    files: list[str] = field(default_factory=list)
    session: LspSession | None = None
    folder_errors: bool = False
    #: for `fmt --check` after `fmt`: the exit code the first call must have had for the
    #: check to apply (0: formatted), and the one the check must give (0: nothing to change)
    after: str | None = None


@dataclass
class Input:
    kind: str
    calls: list[Call]


def generators() -> tuple[Any, Any]:
    """tests/strategies.py and tests/test_fuzz.py (they need the test extras)."""
    if str(TESTS) not in sys.path:
        sys.path.insert(0, str(TESTS))
    import strategies
    import test_fuzz

    return strategies, test_fuzz


def kind_of(seed: int) -> str:
    roll = random.Random(seed).randrange(1000)
    total = 0
    for name, share in MIX:
        total += share
        if roll < total:
            return name
    return MIX[-1][0]


def make_input(seed: int, folder: Path, context: dict[str, Any], kind: str | None = None
               ) -> Input:
    """Write the files of input `seed` into `folder` and return its calls."""
    rng = random.Random(seed)
    rng.randrange(1000)  # (the roll of `kind_of`)
    kind = kind or kind_of(seed)
    return Input(kind, _MAKERS[kind](rng, folder, context))


# ---------------------------------------------------------------------------------------------
# specs


_UNARY_WINDOWED = re.compile(r"\((F|G|O|H|eventually|always|once|historically) ")
_BINARY_WINDOWED = re.compile(r"\) (U|R|S|T|until|release|since) \(")


def with_windows(text: str, rng: random.Random) -> str:
    """Some temporal operators of `text` given a time window `[a,b]` (a <= b, small)."""
    def window() -> str:
        a = rng.randint(0, 3)
        return f"[{a},{a + rng.randint(0, 3)}]"

    text = _UNARY_WINDOWED.sub(lambda m: f"({m[1]}{window()} " if rng.random() < 0.5
                               else m[0], text)
    return _BINARY_WINDOWED.sub(lambda m: f") {m[1]}{window()} (" if rng.random() < 0.5
                                else m[0], text)


def random_spec_text(rng: random.Random, windows: bool = False) -> str:
    """A spec meant to type-check: the core, quantifiers or Booleans, sometimes with a bound;
    with `windows` (a grammar that has them), sometimes with time windows."""
    strategies, _ = generators()
    roll = rng.random()
    if roll < 0.6:
        text = strategies.random_core_spec(rng.randrange(2**32), rng.randint(1, 4)).text
    elif roll < 0.85:
        text = strategies.random_quantifier_spec(rng.randrange(2**32), rng.randint(1, 4))
    else:
        text = strategies.random_bool_spec(rng.randrange(2**32), rng.randint(1, 5)).text
    if windows and rng.random() < 0.4:
        text = with_windows(text, rng)
    if rng.random() < 0.3:
        text += f"bound {rng.randint(0, 5)}\n"
    return text


def _verify_call(rng: random.Random, folder: Path, data: bytes, extra: list[str],
                 files: list[str], k: str) -> Call:
    """`verify` of the spec with one of its `spec` lines made a `property` (same formula, so
    well-typed): on a branch where the command exists."""
    lines = data.split(b"\n")
    specs = [i for i, line in enumerate(lines) if line.startswith(b"spec ")]
    if specs:
        i = rng.choice(specs)
        lines[i] = b"property fz := " + lines[i][len(b"spec "):]
    path = folder / "verify.cltl"
    path.write_bytes(b"\n".join(lines))
    options = ["-k", k] if rng.random() < 0.8 else ["-k", "auto", "--max-bound", k]
    return Call("verify", ["verify", str(path), *options, *extra, "--timeout", SOLVER_TIMEOUT],
                [str(path), *files[1:]])


def _spec_calls(rng: random.Random, folder: Path, data: bytes, scene: str | None,
                solve: bool, context: dict[str, Any]) -> list[Call]:
    spec = folder / "input.cltl"
    spec.write_bytes(data)
    copy_path = folder / "fmt.cltl"
    copy_path.write_bytes(data)
    files = [str(spec)] + ([scene] if scene else [])
    extra = ["--scene", scene] if scene else []
    k = str(rng.randint(0, 4))
    calls = [Call("check", ["check", str(spec), *extra, "--timeout", RUN_TIMEOUT], files),
             Call("compile", ["compile", str(spec), "-k", k, *extra, "--timeout", RUN_TIMEOUT,
                              *(["-o", str(folder / "out.smt2")] if rng.random() < 0.3 else [])],
                  files)]
    if solve:
        options = ["-k", k]
        roll = rng.random()
        if roll < 0.15:
            options = ["-k", "auto", "--max-bound", str(rng.randint(0, 4))]
        elif roll < 0.25:
            options += ["--format", "json"]
        elif roll < 0.33:
            options += ["--verify", "all"]
        elif roll < 0.40:
            options += ["--backend", rng.choice(("z3", "yices"))]
        if scene and rng.random() < 0.5:
            options += ["--plan-out", str(folder / "plan-out.json")]
        calls.append(Call("solve", ["solve", str(spec), *options, *extra, "--timeout",
                                    SOLVER_TIMEOUT], files))
    if solve and "verify" in context.get("commands", ()):
        calls.append(_verify_call(rng, folder, data, extra, files, k))
    calls.append(Call("fmt", ["fmt", str(copy_path)], [str(copy_path)]))
    if rng.random() < 0.3:  # (formatting parses three times: the costliest call of a spec)
        calls.append(Call("fmt", ["fmt", "--check", str(copy_path)], [str(copy_path)],
                          after="0"))
    if rng.random() < 0.1:
        calls.append(Call("fmt", ["fmt", "--diff", str(spec)], [str(spec)]))
    return calls


def _valid(rng: random.Random, folder: Path, context: dict[str, Any]) -> list[Call]:
    text = random_spec_text(rng, context.get("windows", False))
    return _spec_calls(rng, folder, text.encode(), None, True, context)


def _mutant(rng: random.Random, folder: Path, context: dict[str, Any]) -> list[Call]:
    _, tf = generators()
    if rng.random() < 0.15:
        text = (CLEANUP / "task.cltl").read_text(encoding="utf-8")
    else:
        text = random_spec_text(rng, context.get("windows", False))
    text = tf.mutate_text(text, rng)
    data = text.encode("utf-8", "surrogatepass")
    scene = str(CLEANUP / "scene.toml") if b"scene" in data else None
    return _spec_calls(rng, folder, data, scene, True, context)


def _soup(rng: random.Random, folder: Path, context: dict[str, Any]) -> list[Call]:
    _, tf = generators()
    if rng.random() < 0.3:
        data = tf.random_bytes(rng)
    else:
        data = tf.token_soup(rng).encode("utf-8", "surrogatepass")
    return _spec_calls(rng, folder, data, None, False, context)


# ---------------------------------------------------------------------------------------------
# scenes, plans, runs


def _scene(rng: random.Random, folder: Path, context: dict[str, Any]) -> list[Call]:
    _, tf = generators()
    task = str(CLEANUP / "task.cltl")
    ext, data = tf.random_scene_file(rng)
    scene = folder / f"scene{ext}"
    scene.write_bytes(data)
    plan = folder / "plan.json"
    plan.write_text(json.dumps(context["plan"]))
    files = [task, str(scene), str(plan)]
    calls = [Call("check", ["check", task, "--scene", str(scene)], files)]
    if rng.random() < 0.35:  # (a scene that loads is drawn: ~1 s, the costliest call here)
        calls.append(Call("plot", ["plot", task, "--scene", str(scene), "--plan", str(plan),
                                   "-o", str(folder / rng.choice(("out.png", "out.svg")))],
                          files))
    return calls


def _plan(rng: random.Random, folder: Path, context: dict[str, Any]) -> list[Call]:
    _, tf = generators()
    task, scene = str(CLEANUP / "task.cltl"), str(CLEANUP / "scene.toml")
    plan = folder / "plan.json"
    plan.write_bytes(tf.random_plan_file(rng, context["plan"]))
    files = [task, scene, str(plan)]
    calls = [Call("run", ["run", task, "--scene", scene, "--plan", str(plan), "--humans",
                          str(rng.choice((0, 0, 1, 2))), "--seed", str(rng.randrange(1000)),
                          "--max-time", str(rng.choice((1, 2, 5))), "--timeout", SOLVER_TIMEOUT,
                          "--log", str(folder / "log.json")], files)]
    if rng.random() < 0.4:
        calls.append(Call("plot", ["plot", task, "--scene", scene, "--plan", str(plan), "-o",
                                   str(folder / "out.svg")], files))
    return calls


def _run(rng: random.Random, folder: Path, context: dict[str, Any]) -> list[Call]:
    task, scene = str(CLEANUP / "task.cltl"), str(CLEANUP / "scene.toml")
    good = context["plan"]
    first = dict(good, plan=good["plan"][: rng.randint(1, 4)])
    plan = folder / "plan.json"
    plan.write_text(json.dumps(first))
    extra = []
    if rng.random() < 0.2:
        extra = ["--plot", str(folder / "run.png")]
    elif rng.random() < 0.2:
        extra = ["--format", "json"]
    return [Call("run", ["run", task, "--scene", scene, "--plan", str(plan), "--humans",
                         str(rng.randint(0, 2)), "--seed", str(rng.randrange(10**6)),
                         "--people", rng.choice(("reactive", "careless")), "--max-time",
                         str(rng.choice((1, 3, 10))), "--timeout", SOLVER_TIMEOUT, *extra],
                 [task, scene, str(plan)])]


# ---------------------------------------------------------------------------------------------
# the language server

_LSP_REQUESTS = ("textDocument/hover", "textDocument/definition", "textDocument/references",
                 "textDocument/completion", "textDocument/documentSymbol",
                 "textDocument/formatting", "textDocument/rename",
                 "textDocument/prepareRename", "textDocument/codeAction")
#: new names for a rename: good ones, taken ones, reserved words, not names at all
_NEW_NAMES = ("renamed", "p", "c", "F", "U", "spec", "", "1a", "a b", "π", "x" * 300)


def _lsp(rng: random.Random, folder: Path, context: dict[str, Any]) -> list[Call]:
    _, tf = generators()
    roll = rng.random()
    if roll < 0.5:
        text = random_spec_text(rng, context.get("windows", False))
    elif roll < 0.85:
        text = tf.mutate_text(random_spec_text(rng, context.get("windows", False)), rng)
    else:
        text = tf.token_soup(rng)
    operations: list[tuple[Any, ...]] = []
    for _ in range(rng.randint(2, 7)):
        what = rng.random()
        if what < 0.15:
            operations.append(("change", tf.mutate_text(text, rng)))
        elif what < 0.3:
            line, char = rng.randint(0, 12), rng.randint(0, 40)
            end = (line + rng.choice((0, 0, 1)), char + rng.randint(0, 8))
            operations.append(("edit", (line, char, *end),
                               rng.choice(("", " ", "\n", "F ", "p", "(", ")", "&", "x",
                                           tf.token_soup(rng, 4)))))
        elif what < 0.33:
            operations.append(("workspace/executeCommand", rng.choice(
                ([], [0], ["doc"], [None, 1], [rng.randint(0, 3)]))))
        else:
            method = rng.choice(_LSP_REQUESTS)
            extra = rng.choice(_NEW_NAMES) if method == "textDocument/rename" else None
            operations.append((method, _somewhere(rng, text), extra))
    operations.append(("textDocument/formatting", (0, 0), None))
    return [Call("lsp", session=LspSession(f"doc{rng.randrange(10**9)}.cltl", text, operations))]


def _somewhere(rng: random.Random, text: str) -> tuple[int, int]:
    """A position for a request: mostly on a name of the text, else anywhere (even past it)."""
    import re

    names = [m.start() for m in re.finditer(r"[A-Za-z_][A-Za-z0-9_]*", text)]
    if names and rng.random() < 0.7:
        at = rng.choice(names) + rng.randint(0, 2)
        line = text.count("\n", 0, at)
        column = at - (text.rfind("\n", 0, at) + 1)
        return line, len(text[at - column:at].encode("utf-16-le")) // 2
    return rng.randint(0, 12), rng.randint(0, 50)


# ---------------------------------------------------------------------------------------------
# campaigns and sweeps


def _campaign_base(rng: random.Random) -> tuple[str, dict[str, Any]]:
    scene: dict[str, Any] = {"name": "crossing", "task": "task.cltl", "scene": "scene.toml"}
    if rng.random() < 0.7:
        campaign = {"seeds": rng.choice(("1", "1-2", [3])), "humans": rng.choice(([0], [1])),
                    "behaviours": [rng.choice(("mixed", "straight", "random", "crossing",
                                               "parked"))],
                    "max_time": rng.choice((5, 20)), "replan": rng.random() < 0.5,
                    "timeout": 5}
        data: dict[str, Any] = {"campaign": campaign, "scenes": [scene]}
        if rng.random() < 0.5:
            data["limits"] = [{"name": "slow", "v_max": 300}]
        return "campaign", data
    return "sweep", {"sweep": {"backends": [rng.choice(("z3", "yices"))],
                               "bounds": rng.choice((["task"], [1, 2], ["auto"])),
                               "repeats": 1},
                     "scenes": [scene]}


def _campaign(rng: random.Random, folder: Path, context: dict[str, Any]) -> list[Call]:
    _, tf = generators()
    (folder / "scene.toml").write_text(TINY_SCENE)
    (folder / "task.cltl").write_text(TINY_TASK)
    command, data = _campaign_base(rng)
    roll = rng.random()
    if roll < 0.55:
        data = tf.mutate_data(data, rng)
        text = tf.toml_text(data)
    elif roll < 0.85:
        text = tf.mutate_text(tf.toml_text(data), rng)
    else:
        text = tf.toml_text(data)  # as it is: it runs
    config = folder / "grid.toml"
    config.write_text(text, encoding="utf-8", errors="surrogatepass")
    out = folder / "grid.results.jsonl"
    argv = [command, str(config), "--workers", "0", "--out", str(out)]
    if rng.random() < 0.15:
        out.write_text('{"task": "torn', encoding="utf-8")  # a torn line to resume from
        argv.append("--resume")
    if command == "campaign" and rng.random() < 0.15:
        argv += ["--seeds", rng.choice(("1", "2-1", "x", "1,,2", "0-0"))]
    return [Call(command, argv, [str(config)], folder_errors=True)]


_MAKERS = {"valid": _valid, "mutant": _mutant, "soup": _soup, "scene": _scene, "plan": _plan,
           "run": _run, "lsp": _lsp, "campaign": _campaign}

