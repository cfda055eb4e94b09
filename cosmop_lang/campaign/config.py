"""Reading a campaign or sweep config (TOML) into the grid it names, with located errors.

A config names scenes (a bundled example, the rooms generator, or a task and scene file beside
the config) and the axes of the grid; see docs/campaigns.md. Errors point at the offending key
as `FILE:LINE:COL` (tomllib keeps no positions: `_Locator` finds the key's line in the text).
Each scene is loaded and checked here, on the client, so a bad task or scene fails before any
worker starts; its texts are then shipped with every task (`tasks.SceneCase`).
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from decimal import Decimal
from pathlib import Path
from typing import Any

from ..errors import CosmopError, FileError, UsageError
from ..source import Source, Span
from .tasks import BEHAVIOURS, SceneCase

#: the largest grid a config or the flags may name (a typo like `1-2000000` fails early)
MAX_TASKS = 1_000_000
_TOML_AT = re.compile(r"\(at line (\d+), column (\d+)\)|\(at end of document\)")


class ConfigError(UsageError):
    """A campaign or sweep config that cannot be read or does not follow the format (exit 2)."""


@dataclass(frozen=True)
class LimitSet:
    """A named set of robot-limit overrides (`--limit NAME=VALUE` of `cosmopc run`)."""

    name: str
    values: tuple[tuple[str, str], ...] = ()


@dataclass
class CampaignConfig:
    """The grid of a campaign: scenes x humans x behaviours x limit sets x seeds."""

    path: str
    scenes: list[SceneCase]
    seeds: list[int]
    humans: list[int]
    behaviours: list[str] = field(default_factory=lambda: ["mixed"])
    limits: list[LimitSet] = field(default_factory=lambda: [LimitSet("default")])
    max_time: float = 900.0
    backend: str | None = None
    timeout: float | None = None
    replan: bool = True


@dataclass
class SweepConfig:
    """The grid of a sweep: scenes x bounds x backends x repeats."""

    path: str
    scenes: list[SceneCase]
    bounds: list[str]  #: "task" (the spec's own bound), "auto", or a whole number as text
    backends: list[str]
    repeats: int = 1
    timeout: float | None = None


# ---------------------------------------------------------------------------------------------
# number lists of the command line and the config


#: people in one run, at most: more than any scene holds (the plot of the summary, and the
#: runtime's placement, need a number a float can hold)
MAX_PEOPLE = 100_000


def parse_int_list(text: str, what: str) -> list[int]:
    """`1-200`, `1,5,9` or `1-10,20` as the list of whole numbers it names (in order, no
    repeats); anything else is a `UsageError` naming `what` (the flag or key)."""
    out: list[int] = []
    seen: set[int] = set()
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:\s*-\s*(\d+))?", part)
        if not m:
            raise UsageError(f"{what} takes numbers and ranges like 1-200, 1,5,9 or 1-10,20, "
                             f"not {text!r}")
        lo = int(m[1])
        hi = int(m[2]) if m[2] is not None else lo
        if hi < lo:
            raise UsageError(f"{what}: the range {part} is empty (write it low-high)")
        if hi - lo + len(out) > MAX_TASKS:
            raise UsageError(f"{what}: {text!r} names more than {MAX_TASKS} values")
        for v in range(lo, hi + 1):
            if v not in seen:
                seen.add(v)
                out.append(v)
    return out


# ---------------------------------------------------------------------------------------------
# locating keys in the TOML text


class _Locator:
    """Finds where a key of a parsed TOML document is written, for error messages."""

    def __init__(self, source: Source) -> None:
        self.source = source
        self.lines = source.text.splitlines()

    def span(self, path: tuple[str | int, ...]) -> Span | None:
        """The span of the value of `path` (`("scenes", 1, "rooms")`), of its table's header
        when the key is not found on a line of its own, or None."""
        table: tuple[str | int, ...] = ()
        key = path[-1] if path and isinstance(path[-1], str) else None
        if len(path) >= 2 and isinstance(path[1], int):
            table, key = path[:2], (path[2] if len(path) > 2 else None)
        elif len(path) >= 2:
            table, key = path[:1], path[1]
        elif path:
            table, key = path[:1], None
        counts: dict[str, int] = {}
        current: tuple[str | int, ...] = ()
        header_at: int | None = None
        offset = 0
        starts = []
        for line in self.lines:
            starts.append(offset)
            offset += len(line) + 1
        for i, line in enumerate(self.lines):
            stripped = line.strip()
            m = re.fullmatch(r"\[\[\s*([A-Za-z0-9_-]+)\s*\]\]\s*(#.*)?", stripped)
            if m:
                n = counts.get(m[1], 0)
                counts[m[1]] = n + 1
                current = (m[1], n)
                if current == table:
                    header_at = i
                continue
            m = re.fullmatch(r"\[\s*([A-Za-z0-9_-]+)\s*\]\s*(#.*)?", stripped)
            if m:
                current = (m[1],)
                if current == table:
                    header_at = i
                continue
            if current == table and key is not None:
                m = re.match(rf"\s*\"?{re.escape(str(key))}\"?\s*=\s*", line)
                if m:
                    start = starts[i] + m.end()
                    return self.source.span(start, starts[i] + len(line.rstrip()))
        if header_at is not None:
            line = self.lines[header_at]
            start = starts[header_at] + (len(line) - len(line.lstrip()))
            return self.source.span(start, starts[header_at] + len(line.rstrip()))
        return None


class _Reader:
    """Reads one config document; every error is a located `ConfigError`."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.source = Source.from_file(path)
        self.locator = _Locator(self.source)
        try:
            self.data = tomllib.loads(self.source.text, parse_float=Decimal)
        except tomllib.TOMLDecodeError as e:
            raise self._syntax_error(str(e)) from None
        except ValueError as e:
            raise ConfigError(f"invalid TOML: {e}", path=str(path)) from None

    def _syntax_error(self, message: str) -> ConfigError:
        found = _TOML_AT.search(message)
        text = message[: found.start()].strip() if found else message
        if found and found.group(1):
            line, column = int(found.group(1)), int(found.group(2))
            offset = sum(len(t) + 1 for t in self.source.text.split("\n")[: line - 1]) + column - 1
        else:
            offset = len(self.source.text)
        return ConfigError(f"invalid TOML: {text}", self.source.span(offset, offset + 1),
                           path=str(self.path))

    def error(self, path: tuple[str | int, ...], message: str, hint: str | None = None
              ) -> ConfigError:
        span = self.locator.span(path)
        where = ".".join(str(p) if isinstance(p, str) else f"[{p}]" for p in path)
        where = where.replace(".[", "[")
        text = f"{where}: {message}" if where else message
        return ConfigError(text, span, path=str(self.path), hint=hint)

    # -- typed getters ---------------------------------------------------------------------
    def table(self, name: str, required: bool = True) -> dict[str, Any]:
        value = self.data.get(name)
        if value is None:
            if required:
                raise ConfigError(f"no [{name}] table", path=str(self.path),
                                  hint="see docs/campaigns.md for the config format")
            return {}
        if not isinstance(value, dict):
            raise self.error((name,), f"must be a table, not {_describe(value)}")
        return value

    def unknown_keys(self, where: tuple[str | int, ...], table: dict[str, Any],
                     known: set[str]) -> None:
        for key in table:
            if key not in known:
                from ..checks.symbols import suggest

                raise self.error((*where, key), f"unknown key `{key}`{suggest(key, sorted(known))}",
                                 hint="keys here: " + ", ".join(sorted(known)))

    def int_list(self, where: tuple[str | int, ...], value: Any, *, low: int = 0,
                 high: int | None = None) -> list[int]:
        if isinstance(value, str):
            try:
                values = parse_int_list(value, "this")
            except UsageError as e:
                raise self.error(where, e.message.replace("this ", "", 1)) from None
        elif isinstance(value, int) and not isinstance(value, bool):
            values = [value]
        elif isinstance(value, list) and value and all(
                isinstance(v, int) and not isinstance(v, bool) for v in value):
            values = list(dict.fromkeys(value))
        else:
            raise self.error(where, "expected a whole number, a list of them, or a range "
                             f"like \"1-200\", not {_describe(value)}")
        bad = [v for v in values if v < low]
        if bad:
            raise self.error(where, f"must be {low} or more, not {bad[0]}")
        if high is not None and any(v > high for v in values):
            raise self.error(where, f"at most {high}, not {_short(max(values))}")
        return values

    def number(self, where: tuple[str | int, ...], value: Any, *, positive: bool = True) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, Decimal)):
            raise self.error(where, f"expected a number, not {_describe(value)}")
        if positive and not value > 0:
            raise self.error(where, f"must be positive, not {value}")
        try:
            number = float(value)
        except OverflowError:  # a whole number past what a float holds
            number = math.inf
        if not math.isfinite(number):
            raise self.error(where, f"must be a finite number, not {_short(value)}")
        return number

    def string_list(self, where: tuple[str | int, ...], value: Any) -> list[str]:
        if isinstance(value, str):
            return [value]
        if isinstance(value, list) and value and all(isinstance(v, str) for v in value):
            return list(dict.fromkeys(value))
        raise self.error(where, f"expected a string or a list of strings, not {_describe(value)}")

    # -- scenes ----------------------------------------------------------------------------
    def scenes(self, *, expand_lists: bool) -> list[SceneCase]:
        entries = self.data.get("scenes")
        if entries is None:
            raise ConfigError("no [[scenes]]: name at least one scene", path=str(self.path),
                              hint="[[scenes]]\nexample = \"cleanup\"")
        if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
            raise self.error(("scenes",), "must be an array of tables ([[scenes]])")
        out: list[SceneCase] = []
        for i, entry in enumerate(entries):
            out.extend(self.scene_entry(i, entry, expand_lists))
        names: dict[str, int] = {}
        for case in out:
            if case.name in names:
                raise self.error(("scenes", case.index, "name"),
                                 f"two scenes are named {case.name!r}; give each a `name`")
            names[case.name] = case.index
        return out

    def scene_entry(self, i: int, entry: dict[str, Any], expand_lists: bool) -> list[SceneCase]:
        from . import scenes as S

        where: tuple[str | int, ...] = ("scenes", i)
        self.unknown_keys(where, entry, {"name", "example", "task", "scene", "rooms", "size",
                                         "consts", "bound"})
        consts = self.consts((*where, "consts"), entry.get("consts", {}))
        bound = entry.get("bound")
        if bound is not None and (isinstance(bound, bool) or not isinstance(bound, int)
                                  or bound < 0):
            raise self.error((*where, "bound"), f"must be a whole number, not {_describe(bound)}")
        example = entry.get("example")
        has_files = "task" in entry or "scene" in entry
        if example is None and not has_files:
            raise self.error(where, "a scene needs `example = \"cleanup\"`, `example = \"rooms\"` "
                             "or `task` and `scene` files")
        if example is not None and has_files:
            raise self.error((*where, "example"), "give `example` or `task` and `scene`, not both")
        if example is not None and example not in ("cleanup", "rooms"):
            raise self.error((*where, "example"), f"unknown example {example!r}",
                             hint="examples: cleanup, rooms")
        if example != "rooms":
            for key in ("rooms", "size"):
                if key in entry:
                    raise self.error((*where, key), f"`{key}` belongs to `example = \"rooms\"`")
        cases: list[tuple[str, Any]] = []
        try:
            if example == "cleanup":
                cases.append(("cleanup", S.cleanup_texts()))
            elif example == "rooms":
                rooms_v = entry.get("rooms", 9)
                sizes_v = entry.get("size", 32)
                rooms = self.int_list((*where, "rooms"), rooms_v, low=1)
                sizes = ([self.number((*where, "size"), s) for s in sizes_v]
                         if isinstance(sizes_v, list) else [self.number((*where, "size"), sizes_v)])
                if not expand_lists and (len(rooms) > 1 or len(sizes) > 1):
                    raise self.error((*where, "rooms"), "a campaign scene has one rooms and one "
                                     "size; write one [[scenes]] per rooms scene")
                for r in rooms:
                    for s in sizes:
                        try:
                            cases.append((f"rooms{r}-{s:g}m", S.rooms_texts(r, s, bound)))
                        except CosmopError as e:
                            raise self.error((*where, "rooms"), e.message, e.hint) from None
            else:
                for key in ("task", "scene"):
                    if not isinstance(entry.get(key), str):
                        raise self.error((*where, key) if key in entry else where,
                                         f"`{key}` must be the path of a file (beside the config)")
                base = self.path.parent
                cases.append((Path(entry["task"]).parent.name or Path(entry["task"]).stem,
                              S.file_texts(base / entry["task"], base / entry["scene"])))
        except FileError as e:
            for key in ("task", "scene"):
                if key in entry and e.path == str(self.path.parent / entry[key]):
                    raise self.error((*where, key), f"{e.path}: {e.message}", e.hint) from None
            raise
        name = entry.get("name")
        if name is not None and (not isinstance(name, str) or not re.fullmatch(r"[\w.+-]+", name)):
            raise self.error((*where, "name"), "a scene name is letters, digits and . _ + - only")
        out = []
        for default_name, texts in cases:
            shown = name if (name and len(cases) == 1) else (
                f"{name}-{default_name}" if name else default_name)
            out.append(S.checked_case(shown, i, texts, consts, bound if example != "rooms" else
                                      None, self.error))
        return out

    def consts(self, where: tuple[str | int, ...], value: Any) -> tuple[tuple[str, str], ...]:
        if not isinstance(value, dict):
            raise self.error(where, f"must be a table NAME = NUMBER, not {_describe(value)}")
        out = []
        for k, v in value.items():
            if isinstance(v, bool) or not isinstance(v, (int, Decimal, str)):
                raise self.error(where, f"constant {k}: expected a number, not {_describe(v)}")
            out.append((k, str(v)))
        return tuple(out)


def _short(value: Any) -> str:
    """A number as an error message shows it: its first digits when it has hundreds."""
    text = str(value)
    return text if len(text) <= 24 else f"{text[:12]}...({len(text)} digits)"


def _describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a table"
    return repr(value) if not isinstance(value, Decimal) else str(value)


# ---------------------------------------------------------------------------------------------
# the two documents


def read_campaign(path: Path) -> CampaignConfig:
    """Read and check a campaign config (every scene loaded and its task checked)."""
    r = _Reader(path)
    r.unknown_keys((), r.data, {"campaign", "scenes", "limits"})
    c = r.table("campaign")
    r.unknown_keys(("campaign",), c, {"seeds", "humans", "behaviours", "max_time", "backend",
                                      "timeout", "replan"})
    seeds = r.int_list(("campaign", "seeds"), c.get("seeds", "1-10"))
    humans = r.int_list(("campaign", "humans"), c.get("humans", [0]), high=MAX_PEOPLE)
    behaviours = r.string_list(("campaign", "behaviours"), c.get("behaviours", ["mixed"]))
    for b in behaviours:
        if b not in BEHAVIOURS:
            raise r.error(("campaign", "behaviours"), f"unknown behaviour {b!r}",
                          hint="behaviours: " + ", ".join(BEHAVIOURS))
    max_time = r.number(("campaign", "max_time"), c.get("max_time", 900))
    timeout = r.number(("campaign", "timeout"), c["timeout"]) if "timeout" in c else None
    backend = c.get("backend")
    if backend is not None and not isinstance(backend, str):
        raise r.error(("campaign", "backend"), f"expected a backend name, not {_describe(backend)}")
    if backend is not None:
        _check_backend(r, ("campaign", "backend"), backend)
    replan = c.get("replan", True)
    if not isinstance(replan, bool):
        raise r.error(("campaign", "replan"), f"expected true or false, not {_describe(replan)}")
    limits = _limit_sets(r)
    scenes = r.scenes(expand_lists=False)
    return CampaignConfig(str(path), scenes, seeds, humans, behaviours, limits, max_time,
                          backend, timeout, replan)


def _limit_sets(r: _Reader) -> list[LimitSet]:
    from ..runtime.robot import resolve_limits

    entries = r.data.get("limits")
    if entries is None:
        return [LimitSet("default")]
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise r.error(("limits",), "must be an array of tables ([[limits]])")
    out: list[LimitSet] = []
    for i, entry in enumerate(entries):
        name = entry.get("name", f"limits{i + 1}")
        if not isinstance(name, str) or not re.fullmatch(r"[\w.+-]+", name):
            raise r.error(("limits", i, "name"), "a limit-set name is letters, digits and . _ + -")
        if any(s.name == name for s in out):
            raise r.error(("limits", i, "name"), f"two limit sets are named {name!r}")
        values = tuple((k, str(v)) for k, v in entry.items() if k != "name")
        for k, v in values:
            try:
                resolve_limits(None, {k: v})
            except CosmopError as e:
                raise r.error(("limits", i, k), e.message, e.hint) from None
        out.append(LimitSet(name, values))
    return out


def read_sweep(path: Path) -> SweepConfig:
    """Read and check a sweep config (every scene loaded and its task checked)."""
    r = _Reader(path)
    r.unknown_keys((), r.data, {"sweep", "scenes"})
    s = r.table("sweep")
    r.unknown_keys(("sweep",), s, {"backends", "bounds", "repeats", "timeout"})
    backends = r.string_list(("sweep", "backends"), s.get("backends", ["z3"]))
    for b in backends:
        _check_backend(r, ("sweep", "backends"), b)
    raw = s.get("bounds", ["task"])
    raw = raw if isinstance(raw, list) else [raw]
    bounds: list[str] = []
    for b in raw:
        if isinstance(b, int) and not isinstance(b, bool) and b >= 0:
            bounds.append(str(b))
        elif b in ("task", "auto"):
            bounds.append(b)
        else:
            raise r.error(("sweep", "bounds"), f"a bound is a whole number, \"task\" or \"auto\", "
                          f"not {_describe(b)}")
    repeats = s.get("repeats", 1)
    if isinstance(repeats, bool) or not isinstance(repeats, int) or repeats < 1:
        raise r.error(("sweep", "repeats"), f"must be a whole number from 1, not {_describe(repeats)}")
    timeout = r.number(("sweep", "timeout"), s["timeout"]) if "timeout" in s else None
    scenes = r.scenes(expand_lists=True)
    return SweepConfig(str(path), scenes, list(dict.fromkeys(bounds)), backends, repeats, timeout)


def _check_backend(r: _Reader, where: tuple[str | int, ...], name: str) -> None:
    from ..backends.registry import get_backend

    try:
        get_backend(name)
    except CosmopError as e:
        raise r.error(where, e.message, e.hint) from None
