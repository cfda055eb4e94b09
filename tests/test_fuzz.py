"""Fuzzing the CLI: no input makes `cosmopc` crash, hang, print a traceback or exit 4.

Targets: random bytes, random token soup, and mutations (characters and tokens deleted,
inserted, swapped, duplicated) of the bundled examples and of random well-typed specs, fed to
`check`, `compile --bound 2` and `solve --bound 2`; random scene files through `load_scene` and
`check --scene`; random plan files through `plot --plan`. Each run must end with an exit code of
the table (check 0/2, compile 0/2/3, solve 0-3, plot 0/2), a `FILE:LINE:COL: error:` or
`FILE: error:` first line (inside the file it names) whenever it exits 2, within a time limit.

Runs are in-process (typer's CliRunner) with a SIGALRM watchdog per call; a few go through a real
subprocess. Every input comes from `random.Random(seed)` with fixed seeds (0, 1, 2, ...), so CI
sees the same inputs on every run whatever else is selected (Hypothesis is not used here: its draws
also depend on the constants of the modules imported so far). The default run tries the `CI` number
of inputs each target gives `examples_for`; COSMOP_FUZZ_EXAMPLES=N sets that number; `pytest -m
fuzz` runs the long profile (ten times as many, or N); COSMOP_FUZZ_SEED=S starts the seeds at S for
fresh inputs. A failure names its seed. The figures (inputs, calls and exit codes per target) are
printed at the end of the session and, with COSMOP_FUZZ_FIGURES=PATH, written there as JSON.

Bugs the fuzzers found are pinned by the tests at the end (a known bug not fixed yet: a strict
xfail there, tolerated by its exact signature only in the fuzz target, counted as "known" in the
figures; there is none at present).
"""

from __future__ import annotations

import copy
import json
import math
import os
import random
import re
import signal
import string
from collections import Counter, defaultdict
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from conftest import run_cosmopc
from strategies import random_core_spec

ROOT = Path(__file__).resolve().parent.parent
CLEANUP_TASK = ROOT / "examples" / "cleanup" / "task.cltl"
CLEANUP_SCENE = ROOT / "examples" / "cleanup" / "scene.toml"
STDLIB = ROOT / "stdlib"

#: exit codes each command may end with (the table of issue 2)
EXIT_CODES = {"check": {0, 2}, "compile": {0, 2, 3}, "solve": {0, 1, 2, 3}, "plot": {0, 2}}
LOCATED = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): error: \S")
WHOLE_FILE = re.compile(r"^(?P<file>.+?): error: \S")
#: seconds one in-process call may take before it counts as a hang
CALL_TIMEOUT = 60.0
#: per-call solver timeout: a hard mutant answers unknown (exit 3) instead of running on
SOLVER_TIMEOUT = "5"


def examples_for(ci: int) -> list[Any]:
    """The `examples` parameter of a fuzz target: `ci` inputs by default, 10x under -m fuzz."""
    env = os.environ.get("COSMOP_FUZZ_EXAMPLES")
    default = int(env) if env else ci
    long = int(env) if env else 10 * ci
    return [pytest.param(default, id="ci"), pytest.param(long, id="long", marks=pytest.mark.fuzz)]


def fuzz_seeds(n: int) -> range:
    """The seeds of one target: COSMOP_FUZZ_SEED (default 0) and the n - 1 after it."""
    base = int(os.environ.get("COSMOP_FUZZ_SEED", "0"))
    return range(base, base + n)


def for_each_seed(n: int, body: Callable[[int], None]) -> None:
    """Run `body(seed)` for every seed; a failure names its seed, so it can be replayed."""
    for seed in fuzz_seeds(n):
        try:
            body(seed)
        except Exception as e:
            raise AssertionError(f"failed at seed {seed} (replay: the generator with "
                                 f"random.Random({seed})): {e}") from e


# ---------------------------------------------------------------------------------------------
# figures


class Figures:
    """Inputs, CLI calls and exit codes per target; printed in the terminal summary."""

    def __init__(self) -> None:
        self.inputs: Counter[str] = Counter()
        self.calls: Counter[str] = Counter()
        self.exits: defaultdict[str, Counter[str]] = defaultdict(Counter)
        self.known: Counter[str] = Counter()

    def pytest_terminal_summary(self, terminalreporter: Any) -> None:
        if not self.inputs:
            return
        terminalreporter.section("cosmop fuzz figures")
        for target in sorted(self.inputs):
            exits = ", ".join(f"{k}: {v}" for k, v in sorted(self.exits[target].items()))
            known = f"; known bugs hit: {self.known[target]}" if self.known[target] else ""
            terminalreporter.write_line(
                f"{target:<24} {self.inputs[target]:>6} inputs {self.calls[target]:>6} calls"
                f"  (exit {exits}){known}")
        total_in, total_calls = sum(self.inputs.values()), sum(self.calls.values())
        terminalreporter.write_line(f"{'total':<24} {total_in:>6} inputs {total_calls:>6} calls")
        path = os.environ.get("COSMOP_FUZZ_FIGURES")
        if path:
            Path(path).write_text(json.dumps({
                t: {"inputs": self.inputs[t], "calls": self.calls[t],
                    "exits": dict(self.exits[t]), "known_bugs": self.known[t]}
                for t in sorted(self.inputs)}, indent=1) + "\n", encoding="utf-8")


FIGURES = Figures()


@pytest.fixture(scope="module", autouse=True)
def _print_figures(request: pytest.FixtureRequest) -> None:
    manager = request.config.pluginmanager
    if not manager.has_plugin("cosmop-fuzz-figures"):
        manager.register(FIGURES, "cosmop-fuzz-figures")


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One folder for the inputs of the module, rewritten by every input."""
    return tmp_path_factory.mktemp("fuzz")


# ---------------------------------------------------------------------------------------------
# running and judging one call


@dataclass
class Call:
    args: list[str]
    exit_code: int
    stdout: str
    stderr: str


class CallTimedOut(BaseException):
    """Raised by the watchdog in the main thread; not an Exception, so nothing swallows it."""


def _on_alarm(signum: int, frame: Any) -> None:
    raise CallTimedOut


def run_in_process(target: str, *args: str | Path, limit: float = CALL_TIMEOUT) -> Call:
    """`cosmopc ARGS` through typer's CliRunner, killed (as a failure) after `limit` seconds."""
    from typer.testing import CliRunner

    from cosmop_lang.cli import app

    argv = [str(a) for a in args]
    FIGURES.calls[target] += 1
    previous = signal.signal(signal.SIGALRM, _on_alarm)
    signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        result = CliRunner().invoke(app, argv, catch_exceptions=True)
    except CallTimedOut:
        raise AssertionError(f"`cosmopc {' '.join(argv)}` did not end within {limit} s "
                             "(a hang)") from None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise AssertionError(f"`cosmopc {' '.join(argv)}` raised {result.exception!r}") \
            from result.exception
    call = Call(argv, result.exit_code, result.stdout, result.stderr)
    FIGURES.exits[target][str(call.exit_code)] += 1
    return call


def _read_text(path: Path) -> str | None:
    try:
        text = path.read_bytes().decode("utf-8")
    except (OSError, UnicodeDecodeError):
        return None
    return text.removeprefix("\ufeff")


def assert_well_behaved(call: Call, command: str, files: list[Path]) -> None:
    """The contract of every run: table exit code, no traceback, a located first error line.

    `files` are the paths the call was given; an error may also name a stdlib file.
    """
    shown = f"`cosmopc {' '.join(call.args)}` -> exit {call.exit_code}\n{call.stderr[-2000:]}"
    assert "Traceback" not in call.stderr and "Traceback" not in call.stdout, shown
    assert call.exit_code in EXIT_CODES[command], shown
    if call.exit_code != 2:
        return
    first = call.stderr.splitlines()[0] if call.stderr else ""
    located = LOCATED.match(first)
    match = located or WHOLE_FILE.match(first)
    assert match, f"exit 2 without `FILE:LINE:COL: error:` or `FILE: error:`: {shown}"
    named = Path(match["file"])
    allowed = {str(f) for f in files}
    assert str(named) in allowed or named.resolve().parent == STDLIB.resolve(), \
        f"the error names {named}, not one of the inputs {sorted(allowed)}: {shown}"
    if located:
        text = _read_text(named)
        assert text is not None, f"a located error in an unreadable file: {shown}"
        lines = re.split(r"\r\n|\r|\n", text)  # LF, CRLF and lone CR end lines, as in editors
        line, col = int(located["line"]), int(located["col"])
        assert 1 <= line <= len(lines), f"line {line} outside the file ({len(lines)}): {shown}"
        assert 1 <= col <= len(lines[line - 1]) + 1, f"column {col} outside line {line}: {shown}"


def run_spec_commands(target: str, spec: Path, scene: Path | None = None) -> list[Call]:
    """check, compile --bound 2 and solve --bound 2 on one spec; each judged by the contract."""
    extra = ["--scene", str(scene)] if scene is not None else []
    files = [spec] + ([scene] if scene is not None else [])
    commands = {
        "check": ["check", spec, *extra],
        "compile": ["compile", spec, "--bound", "2", *extra],
        "solve": ["solve", spec, "--bound", "2", "--timeout", SOLVER_TIMEOUT, *extra],
    }
    calls = []
    for command, args in commands.items():
        call = run_in_process(target, *args)
        assert_well_behaved(call, command, files)
        calls.append(call)
    return calls


# ---------------------------------------------------------------------------------------------
# generators: random bytes, token soup and mutations, each from one seeded `random.Random`

_KEYWORD_TEXT = (
    "X wX Y Z F G O H U W R M S T not and or implies iff eventually always once historically "
    "until since release true false last next prev wnext wprev min max abs ite forall exists "
    "in var const set enum def spec bound bool int real import scene primitive frame init"
)
KEYWORDS = tuple(_KEYWORD_TEXT.split())
OPERATORS = ("!", "&", "|", "->", "<->", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*", "/",
             ":=", "=", ":", ",", ".", ";", "(", ")", "[", "]", "{", "}", "//", "/*", "*/", '"',
             "'", "@", "#", "$", "%", "^", "~", "`", "?", "\\")
NAMES = ("p", "q", "c", "r", "m", "x", "y", "b", "b1", "b2", "d1", "world", "Objects", "Mode",
         "Idle", "cosmop", "carried", "bx", "GoTo", "Push", "action", "objects", "agent", "l",
         "at", "_", "Xp", "wXq", "é", "π", "名前")
NUMBERS = ("0", "1", "2", "3", "007", "2.5", "0.0", "1.", ".5", "1e3", "-1",
           "99999999999999999999999999999999", "1" + "0" * 400, "0.000000000000000000001",
           "1" + "0" * 4300)
TOKENS = (*KEYWORDS, *OPERATORS, *NAMES, *NUMBERS)
SEPARATORS = (" ", " ", " ", "\n", "", "\t", "\r\n", " /* c */ ", " // c\n", "\u00a0", "\x0c")
ODD_CHARS = "\x00\x01\x7f\ufeff\u200b\u2028\U0001f600\ud7ff\uffff"
TOKEN_RE = re.compile(r"\s+|//[^\n]*|/\*.*?\*/|[A-Za-z_][A-Za-z0-9_]*|[0-9]+(?:\.[0-9]+)?"
                      r"|<->|->|==|!=|<=|>=|:=|.", re.DOTALL)
SPEC_PREFIXES = ("", "var p: bool\nvar c: int\nspec ",
                 ("enum Mode { Idle, Move }\nvar m: Mode\nset Objects = {a, b}\n"
                  "var v[Objects]: int\nspec "),
                 "var p: bool\ndef f(a) := a & p\nbound 3\nspec ", "import cosmop\nscene world\n")


def token_soup(rng: random.Random, max_tokens: int = 40) -> str:
    """A statement-ish prefix, then random tokens joined by random separators."""
    parts = [rng.choice(SPEC_PREFIXES)]
    for _ in range(rng.randint(0, max_tokens)):
        parts.append(rng.choice(TOKENS))
        parts.append(rng.choice(SEPARATORS))
    return "".join(parts)


def _random_char(rng: random.Random) -> str:
    pool = rng.choice((string.printable, "(){}[]<>-=!&|:,.", ODD_CHARS, string.digits))
    return rng.choice(pool)


def mutate_text(text: str, rng: random.Random, max_ops: int = 3) -> str:
    """1..max_ops character or token edits: delete, insert, replace, swap, duplicate."""
    for _ in range(rng.randint(1, max_ops)):
        text = rng.choice(_MUTATIONS)(text, rng)
    return text


def _char_delete(text: str, rng: random.Random) -> str:
    if not text:
        return text
    i = rng.randrange(len(text))
    return text[:i] + text[i + rng.randint(1, 3):]


def _char_insert(text: str, rng: random.Random) -> str:
    i = rng.randint(0, len(text))
    return text[:i] + _random_char(rng) + text[i:]


def _char_replace(text: str, rng: random.Random) -> str:
    if not text:
        return _random_char(rng)
    i = rng.randrange(len(text))
    return text[:i] + _random_char(rng) + text[i + 1:]


def _char_swap(text: str, rng: random.Random) -> str:
    if len(text) < 2:
        return text
    i = rng.randrange(len(text) - 1)
    return text[:i] + text[i + 1] + text[i] + text[i + 2:]


def _char_duplicate(text: str, rng: random.Random) -> str:
    if not text:
        return text
    i = rng.randrange(len(text))
    j = min(len(text), i + rng.randint(1, 20))
    return text[:j] + text[i:j] + text[j:]


def _tokens(text: str) -> list[str]:
    return TOKEN_RE.findall(text)


def _solid(tokens: list[str]) -> list[int]:
    return [i for i, t in enumerate(tokens) if t.strip()]


def _token_delete(text: str, rng: random.Random) -> str:
    tokens = _tokens(text)
    solid = _solid(tokens)
    if solid:
        del tokens[rng.choice(solid)]
    return "".join(tokens)


def _token_insert(text: str, rng: random.Random) -> str:
    tokens = _tokens(text)
    own = [t for t in tokens if t.strip()]
    new = rng.choice(own) if own and rng.random() < 0.5 else rng.choice(TOKENS)
    tokens.insert(rng.randint(0, len(tokens)), rng.choice(("", " ")) + new + " ")
    return "".join(tokens)


def _token_replace(text: str, rng: random.Random) -> str:
    tokens = _tokens(text)
    solid = _solid(tokens)
    if solid:
        tokens[rng.choice(solid)] = rng.choice(TOKENS)
    return "".join(tokens)


def _token_swap(text: str, rng: random.Random) -> str:
    tokens = _tokens(text)
    solid = _solid(tokens)
    if len(solid) >= 2:
        if rng.random() < 0.5:
            k = rng.randrange(len(solid) - 1)
            i, j = solid[k], solid[k + 1]
        else:
            i, j = rng.sample(solid, 2)
        tokens[i], tokens[j] = tokens[j], tokens[i]
    return "".join(tokens)


def _token_duplicate(text: str, rng: random.Random) -> str:
    tokens = _tokens(text)
    solid = _solid(tokens)
    if solid:
        i = rng.choice(solid)
        j = min(len(tokens), i + rng.randint(1, 6))
        tokens[j:j] = tokens[i:j]
    return "".join(tokens)


def _line_delete(text: str, rng: random.Random) -> str:
    lines = text.split("\n")
    del lines[rng.randrange(len(lines))]
    return "\n".join(lines)


_MUTATIONS: tuple[Callable[[str, random.Random], str], ...] = (
    _char_delete, _char_insert, _char_replace, _char_swap, _char_duplicate,
    _token_delete, _token_insert, _token_replace, _token_swap, _token_duplicate, _line_delete,
)



def random_bytes(rng: random.Random) -> bytes:
    """Raw bytes, random Unicode text (surrogates included) as UTF-8, or a prefix and bytes."""
    kind = rng.randrange(3)
    if kind == 0:
        return rng.randbytes(rng.randint(0, 300))
    if kind == 1:
        chars = (chr(rng.randint(0, 0x7F) if rng.random() < 0.7 else rng.randint(0, 0x10FFFF))
                 for _ in range(rng.randint(0, 200)))
        return "".join(chars).encode("utf-8", "surrogatepass")
    return rng.choice((b"spec ", b"var p: bool\nspec ", b"")) + rng.randbytes(rng.randint(0, 60))


# ---------------------------------------------------------------------------------------------
# the bundled examples


@pytest.fixture(scope="module")
def rooms_example(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """`cosmopc example rooms` (9 rooms): its task and scene."""
    folder = tmp_path_factory.mktemp("rooms")
    call = run_in_process("setup", "example", "rooms", "-o", folder)
    assert call.exit_code == 0, call.stderr
    return folder / "task.cltl", folder / "scene.toml"


def _spec_target(target: str, work: Path, text: str | bytes, scene: Path | None = None,
                 name: str = "input.cltl") -> None:
    FIGURES.inputs[target] += 1
    spec = work / name
    if isinstance(text, str):
        spec.write_bytes(text.encode("utf-8", errors="surrogatepass"))
    else:
        spec.write_bytes(text)
    run_spec_commands(target, spec, scene)


# ---------------------------------------------------------------------------------------------
# spec fuzz targets


@pytest.mark.parametrize("n", examples_for(120))
def test_random_bytes_are_rejected_cleanly(n: int, work: Path) -> None:
    for_each_seed(n, lambda seed: _spec_target("random bytes", work,
                                               random_bytes(random.Random(seed))))


@pytest.mark.parametrize("n", examples_for(150))
def test_random_token_soup_is_rejected_or_accepted_cleanly(n: int, work: Path) -> None:
    for_each_seed(n, lambda seed: _spec_target("token soup", work,
                                               token_soup(random.Random(seed))))


@pytest.mark.parametrize("n", examples_for(100))
def test_mutations_of_the_cleanup_task(n: int, work: Path) -> None:
    original = CLEANUP_TASK.read_text(encoding="utf-8")

    def run(seed: int) -> None:
        text = mutate_text(original, random.Random(seed))
        _spec_target("mutated cleanup task", work, text, CLEANUP_SCENE)

    for_each_seed(n, run)


@pytest.mark.parametrize("n", examples_for(80))
def test_mutations_of_the_rooms_task(n: int, work: Path,
                                     rooms_example: tuple[Path, Path]) -> None:
    task, scene = rooms_example
    original = task.read_text(encoding="utf-8")

    def run(seed: int) -> None:
        text = mutate_text(original, random.Random(seed))
        _spec_target("mutated rooms task", work, text, scene)

    for_each_seed(n, run)


@pytest.mark.parametrize("n", examples_for(100))
def test_mutations_of_random_well_typed_specs(n: int, work: Path) -> None:
    """Specs of tests/strategies.py (every operator, type and declaration), then mutated."""

    def run(seed: int) -> None:
        rng = random.Random(seed)
        spec = random_core_spec(rng.randrange(2**32), rng.randint(2, 3))
        _spec_target("mutated random specs", work, mutate_text(spec.with_bound(2), rng))

    for_each_seed(n, run)


# ---------------------------------------------------------------------------------------------
# scenes

#: values that do not belong in a scene, or only just do
ODD_VALUES: tuple[Any, ...] = (
    float("nan"), float("inf"), float("-inf"), 10**400, -(10**400), 1e308, 1e-320, -0.0, 0, -1,
    2**63, "5000", "", "nan", True, None, [], {}, [1, 2], [1, 2, 3, 4], [[1, 2], 3, 4],
    ["a", 0, 0], [float("nan"), 0, 0], {"x": 1}, "if", "b 1", "\u00e9", 0.1, 12345.678,
)


def _odd_value(rng: random.Random) -> Any:
    """One of ODD_VALUES, copied: a shared list edited later could make the data cyclic."""
    return copy.deepcopy(rng.choice(ODD_VALUES))


def _cleanup_data() -> dict[str, Any]:
    import tomllib

    return tomllib.loads(CLEANUP_SCENE.read_text(encoding="utf-8"))


def _scene_base(rng: random.Random) -> dict[str, Any]:
    """The Clean Up scene, sometimes with the optional sections (robot limits, a person)."""
    data = _cleanup_data()
    if rng.random() < 0.5:
        data["robot"]["limits"] = {"v_max": 500, "omega_max": 90, "accel": 1000, "brake": 2000,
                                   "cycle": 0.1}
    if rng.random() < 0.5:
        data["moving"] = [{"name": "h1", "at": [0, 1000], "speed": 300, "radius": 200,
                           "behaviour": "straight", "heading": 90}]
    return data


def _paths(data: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path into nested dicts and lists."""
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _paths(v, prefix + (i,))
    return out


def _get(data: Any, path: tuple[Any, ...]) -> Any:
    for key in path:
        data = data[key]
    return data


def mutate_data(data: Any, rng: random.Random, max_ops: int = 3) -> Any:
    """Structural edits of scene/plan data: delete, replace, resize, duplicate, add a key."""
    for _ in range(rng.randint(1, max_ops)):
        paths = [p for p in _paths(data) if p]
        if not paths:
            return data
        path = rng.choice(paths)
        parent, key = _get(data, path[:-1]), path[-1]
        op = rng.randrange(7)
        if op == 0:
            del parent[key]
        elif op in (1, 2):
            parent[key] = _odd_value(rng)
        elif op == 3:  # a valid-looking number instead
            parent[key] = rng.choice((rng.randint(-5000, 5000), round(rng.uniform(-99, 99), 3)))
        elif op == 4 and isinstance(parent[key], list):
            value = parent[key]
            parent[key] = value[:-1] if value and rng.random() < 0.5 else value + value[:1] + [7]
        elif op == 5 and isinstance(parent, list):
            parent.append(json.loads(json.dumps(parent[key])))  # a duplicate entry
        elif isinstance(parent, dict):
            key = rng.choice(("extra", "nmae", "Name", "q3", "at", "limits", "moving", "speed"))
            parent[key] = _odd_value(rng)
    return data


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value if v is not None) + "]"
    if isinstance(value, dict):
        items = [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in value.items() if v is not None]
        return "{" + ", ".join(items) + "}"
    raise TypeError(value)


def toml_text(data: dict[str, Any]) -> str:
    """Scene-shaped data as TOML, every section an inline value (TOML has no null: left out)."""
    return "".join(f"{json.dumps(k)} = {_toml_value(v)}\n" for k, v in data.items()
                   if v is not None)


def random_scene_file(rng: random.Random) -> tuple[str, bytes]:
    """(extension, contents) of a scene file: structural or textual mutants, or odd bytes."""
    kind = rng.randrange(10)
    if kind <= 5:
        data = mutate_data(_scene_base(rng), rng) if kind else _scene_base(rng)
        if rng.random() < 0.5:
            return ".json", json.dumps(data).encode()
        return ".toml", toml_text(data).encode("utf-8", "surrogatepass")
    if kind <= 7:
        text = mutate_text(CLEANUP_SCENE.read_text(encoding="utf-8"), rng)
        return ".toml", text.encode("utf-8", "surrogatepass")
    if kind == 8:
        text = mutate_text(json.dumps(_scene_base(rng), indent=1), rng)
        return ".json", text.encode("utf-8", "surrogatepass")
    data = CLEANUP_SCENE.read_bytes()
    i = rng.randrange(len(data))
    odd = data[:i] + bytes([rng.randrange(128, 256)]) + data[i:]  # not UTF-8 there
    return rng.choice((".toml", ".json", ".txt", "")), odd


@pytest.mark.parametrize("n", examples_for(150))
def test_random_scene_files_load_or_fail_with_a_located_error(n: int, work: Path) -> None:
    from cosmop_lang.errors import CosmopError
    from cosmop_lang.scene.load import load_scene

    def run(seed: int) -> None:
        FIGURES.inputs["random scenes"] += 1
        ext, contents = random_scene_file(random.Random(seed))
        path = work / f"scene{ext}"
        for stale in work.glob("scene*"):
            stale.unlink()
        path.write_bytes(contents)
        try:
            load_scene(path)
        except CosmopError as e:
            assert e.exit_code == 2, str(e)
            first = str(e).splitlines()[0]
            assert first.startswith((f"{path}: error: ", f"{path}:")), first
            match = LOCATED.match(first) or WHOLE_FILE.match(first)
            assert match and match["file"] == str(path), first
        call = run_in_process("random scenes", "check", CLEANUP_TASK, "--scene", path)
        assert_well_behaved(call, "check", [CLEANUP_TASK, path])

    for_each_seed(n, run)


# ---------------------------------------------------------------------------------------------
# plans


@pytest.fixture(scope="module")
def good_plan(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The Clean Up plan at K = 24, as `solve --plan-out` writes it."""
    path = tmp_path_factory.mktemp("plan") / "plan.json"
    call = run_in_process("setup", "solve", CLEANUP_TASK, "--scene", CLEANUP_SCENE,
                          "--plan-out", path)
    assert call.exit_code == 0, call.stderr
    return json.loads(path.read_text(encoding="utf-8"))


def random_plan_file(rng: random.Random, plan: dict[str, Any]) -> bytes:
    kind = rng.randrange(10)
    if kind <= 6:
        data = json.loads(json.dumps(plan))
        if rng.random() < 0.5:  # mostly edit the steps, where the reader has most to check
            data["plan"] = mutate_data(data["plan"], rng)
        else:
            data = mutate_data(data, rng)
        if rng.random() < 0.3 and isinstance(data, dict) and isinstance(data.get("plan"), list):
            data["plan"] = data["plan"][: rng.randint(0, 3)]
        return json.dumps(data).encode()
    if kind <= 8:
        text = json.dumps(plan, indent=1)
        return mutate_text(text, rng).encode("utf-8", "surrogatepass")
    return bytes(rng.randrange(256) for _ in range(rng.randint(0, 64)))


@pytest.mark.parametrize("n", examples_for(40))
def test_random_plan_files_plot_or_fail_cleanly(n: int, work: Path,
                                                good_plan: dict[str, Any]) -> None:
    out = work / "out.svg"

    def run(seed: int) -> None:
        FIGURES.inputs["random plans"] += 1
        path = work / "plan.json"
        path.write_bytes(random_plan_file(random.Random(seed), good_plan))
        call = run_in_process("random plans", "plot", CLEANUP_TASK, "--scene", CLEANUP_SCENE,
                              "--plan", path, "-o", out)
        assert_well_behaved(call, "plot", [CLEANUP_TASK, CLEANUP_SCENE, path, out])

    for_each_seed(n, run)


# ---------------------------------------------------------------------------------------------
# the same contract through real subprocesses (real stdio, exit status, signals untouched)


def _subprocess_inputs(rooms: tuple[Path, Path]) -> list[tuple[str, bytes, Path | None]]:
    rng = random.Random(20240601)
    cleanup = CLEANUP_TASK.read_text(encoding="utf-8")
    rooms_text = rooms[0].read_text(encoding="utf-8")
    return [
        ("bytes", bytes(rng.randrange(256) for _ in range(200)), None),
        ("soup", token_soup(rng).encode(), None),
        ("cleanup", mutate_text(cleanup, rng).encode("utf-8", "surrogatepass"), CLEANUP_SCENE),
        ("rooms", mutate_text(rooms_text, rng).encode("utf-8", "surrogatepass"), rooms[1]),
    ]


def test_a_handful_of_fuzz_inputs_through_real_subprocesses(
        work: Path, rooms_example: tuple[Path, Path]) -> None:
    for name, data, scene in _subprocess_inputs(rooms_example):
        FIGURES.inputs["subprocess"] += 1
        spec = work / f"sub_{name}.cltl"
        spec.write_bytes(data)
        extra = ["--scene", str(scene)] if scene else []
        files = [spec] + ([scene] if scene else [])
        for command, args in (("check", []), ("compile", ["--bound", "2"]),
                              ("solve", ["--bound", "2", "--timeout", SOLVER_TIMEOUT])):
            FIGURES.calls["subprocess"] += 1
            result = run_cosmopc(command, spec, *args, *extra, timeout=CALL_TIMEOUT)
            FIGURES.exits["subprocess"][str(result.exit_code)] += 1
            call = Call([command, str(spec), *args, *extra], result.exit_code, result.stdout,
                        result.stderr)
            assert_well_behaved(call, command, files)


def test_a_broken_scene_and_plan_through_real_subprocesses(work: Path) -> None:
    scene = work / "sub_scene.toml"
    scene.write_text(CLEANUP_SCENE.read_text(encoding="utf-8").replace("l = 5000", "l = nan"),
                     encoding="utf-8")
    FIGURES.inputs["subprocess"] += 2
    FIGURES.calls["subprocess"] += 2
    result = run_cosmopc("check", CLEANUP_TASK, "--scene", scene, timeout=CALL_TIMEOUT)
    FIGURES.exits["subprocess"][str(result.exit_code)] += 1
    assert result.exit_code == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith(f"{scene}: error: workspace.l: expected a finite number")
    plan = work / "sub_plan.json"
    plan.write_bytes(b'{"format": "cosmop-plan/1", "plan": 3}')
    result = run_cosmopc("plot", CLEANUP_TASK, "--scene", CLEANUP_SCENE, "--plan", plan,
                         "-o", work / "sub.svg", timeout=CALL_TIMEOUT)
    FIGURES.exits["subprocess"][str(result.exit_code)] += 1
    assert result.exit_code == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith(f"{plan}: error: missing key 'bound' at the top level")


# ---------------------------------------------------------------------------------------------
# the generators themselves


def test_the_mutators_change_the_text_and_stay_seeded() -> None:
    text = CLEANUP_TASK.read_text(encoding="utf-8")
    mutants = [mutate_text(text, random.Random(seed)) for seed in range(50)]
    assert mutants == [mutate_text(text, random.Random(seed)) for seed in range(50)]
    assert sum(m != text for m in mutants) >= 45
    assert len(set(mutants)) >= 45


def test_token_soup_uses_every_kind_of_token() -> None:
    soup = " ".join(token_soup(random.Random(seed), 60) for seed in range(200))
    for token in ("forall", "<->", "wX", "//", "/*", "1" + "0" * 400, "{", "]", "名前"):
        assert token in soup


def test_the_toml_writer_round_trips_the_cleanup_scene() -> None:
    import tomllib

    assert tomllib.loads(toml_text(_cleanup_data())) == _cleanup_data()


# ---------------------------------------------------------------------------------------------
# known bugs the fuzzers found, pinned (strict: they fail loudly once fixed)


def test_a_huge_whole_number_in_robot_limits_is_a_scene_error(work: Path) -> None:
    from cosmop_lang.errors import SceneError
    from cosmop_lang.scene.load import load_scene

    path = work / "limits.json"
    data = {"workspace": {"x": 0, "y": 0, "l": 5000}, "agent": {"l": 400},
            "robot": {"at": [0, 0, 0], "limits": {"v_max": 10**400}}}
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(SceneError, match=r"robot\.limits\.v_max"):
        load_scene(path)


def test_a_huge_whole_number_in_a_moving_obstacle_is_a_scene_error(work: Path) -> None:
    path = work / "moving.json"
    data = {"workspace": {"x": 0, "y": 0, "l": 5000}, "agent": {"l": 400},
            "robot": {"at": [0, 0, 0]}, "moving": [{"at": [10**400, 0]}]}
    path.write_text(json.dumps(data), encoding="utf-8")
    call = run_in_process("pinned bugs", "check", CLEANUP_TASK, "--scene", path)
    assert call.exit_code == 2
    assert call.stderr.startswith(f"{path}: error: moving[0].at")


@pytest.mark.parametrize("pose", ["[1e999, -500, 0]", "[NaN, -500, 0]", "[-Infinity, -500, 0]",
                                  f"[1{'0' * 400}, -500, 0]", '["1e999", -500, 0]',
                                  "[-2000, -500, Infinity]"],
                         ids=["1e999", "NaN", "-Infinity", "401 digits", "string 1e999",
                              "infinite heading"])
def test_a_non_finite_pose_in_a_plan_is_a_plan_error(pose: str, work: Path,
                                                     good_plan: dict[str, Any]) -> None:
    first = '"pose": [-2000, -500, 0]'
    text = json.dumps(good_plan).replace(first, f'"pose": {pose}', 1)
    assert pose in text
    path = work / "nonfinite.json"
    path.write_text(text, encoding="utf-8")
    call = run_in_process("pinned bugs", "plot", CLEANUP_TASK, "--scene", CLEANUP_SCENE,
                          "--plan", path, "-o", work / "nonfinite.svg")
    assert call.exit_code == 2, call.stderr
    assert call.stderr.startswith(f"{path}: error: plan[0].pose")


def test_a_malformed_plan_step_error_names_the_plan_file(work: Path) -> None:
    path = work / "step.json"
    path.write_text('{"format": "cosmop-plan/1", "bound": 1, "initial": {"pose": [0, 0, 0], '
                    '"objects": {}}, "plan": [1]}', encoding="utf-8")
    call = run_in_process("pinned bugs", "plot", CLEANUP_TASK, "--scene", CLEANUP_SCENE,
                          "--plan", path, "-o", work / "step.svg")
    assert call.exit_code == 2
    assert call.stderr.startswith(f"{path}: error: plan[0]: expected a table")


@pytest.mark.parametrize("literal", ["1" + "0" * 4300, "0." + "0" * 4400 + "1"],
                         ids=["integer", "decimal"])
def test_a_number_literal_past_4300_digits_is_not_an_internal_error(literal: str,
                                                                   work: Path) -> None:
    spec = work / "long_literal.cltl"
    spec.write_text(f"var r: real\nspec r <= {literal}\n", encoding="utf-8")
    for command, extra in (("check", []), ("compile", ["--bound", "1"]),
                           ("solve", ["--bound", "1"])):
        call = run_in_process("pinned bugs", command, spec, *extra)
        assert_well_behaved(call, command, [spec])


def test_a_constant_past_4300_digits_is_not_an_internal_error(work: Path) -> None:
    lines = ["const A0 = 10000000000"] + [f"const A{i} = A{i - 1} * A{i - 1}"
                                          for i in range(1, 11)]  # A10 = 10^10240
    spec = work / "big_constant.cltl"
    spec.write_text("\n".join([*lines, "var c: int", "spec c <= A10", ""]), encoding="utf-8")
    assert run_in_process("pinned bugs", "check", spec).exit_code == 0
    for command, extra in (("compile", ["--bound", "1"]), ("solve", ["--bound", "1"])):
        call = run_in_process("pinned bugs", command, spec, *extra)
        assert_well_behaved(call, command, [spec])


def test_a_huge_exponent_in_const_is_refused_quickly() -> None:
    import subprocess

    try:
        result = run_cosmopc("check", CLEANUP_TASK, "--scene", CLEANUP_SCENE,
                             "--const", "clearance=1e99999999", timeout=15)
    except subprocess.TimeoutExpired:
        raise AssertionError("cosmopc check --const clearance=1e99999999 ran past 15 s") \
            from None
    assert result.exit_code == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith("error: --const clearance: 1e99999999 has more than"), \
        result.stderr
