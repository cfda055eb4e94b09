"""Scene files: read TOML or JSON (one schema) into a `Scene`, validate it, and write it back.

Every number a scene holds is an exact `Fraction` (0.1 stays 1/10); every mistake raises a
`SceneError` naming the file, the entry and the field, e.g.
`scene.toml: error: doors[2].q1: expected 3 numbers [x, y, heading], got 2`.
Syntax errors of the file format are located (`scene.toml:3:7: error: ...`).
"""

from __future__ import annotations

import difflib
import json
import math
import re
from collections.abc import Callable, Mapping
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Any

from ..errors import SceneError
from ..source import Source
from .model import Agent, Door, MovingObstacle, Object, Obstacle, Robot, Scene, Workspace

_KEYWORDS = (
    "X wX Y Z F G O H U W R M S T not and or implies iff eventually always once historically "
    "until since release true false last next prev wnext wprev min max abs ite forall exists "
    "in var const set enum def spec bound bool int real import scene primitive frame init semantics finite infinite"
)
#: Keywords of the specification language: never valid as names of scene entities.
RESERVED: frozenset[str] = frozenset(_KEYWORDS.split())

#: The behaviours a moving obstacle (a person, for the runtime) can follow: those of
#: `cosmop_lang.runtime.people` (kept apart so that loading a scene needs no numpy).
BEHAVIOURS: tuple[str, ...] = ("straight", "random", "crossing", "parked", "social")

#: Runtime limits a robot may set: the fields of `cosmop_lang.runtime.RobotLimits`.
LIMITS: tuple[str, ...] = (
    "v_max", "v_back", "omega_max", "accel", "brake", "alpha", "cycle", "grip_gap", "grip_reach"
)
#: Limits that may be 0 (no reversing, no gap, a gripper that reaches only what it touches).
LIMITS_NON_NEGATIVE: frozenset[str] = frozenset({"v_back", "grip_gap", "grip_reach"})
#: The paper's symbols, accepted for limits as `--limit` accepts them.
LIMIT_ALIASES: dict[str, str] = {"A": "accel", "b": "brake", "eps": "cycle", "omega": "omega_max"}

#: The file formats by extension.
FORMATS: dict[str, str] = {".toml": "toml", ".json": "json"}

#: Decimal exponents beyond this are refused: exact conversion of 1e999999999 would not finish.
_EXPONENT_LIMIT = 100
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_TOML_AT = re.compile(r"\s*\(at (?:line (\d+), column (\d+)|end of document)\)\s*$")

_SECTIONS_REQUIRED = ("workspace", "agent", "robot")
_SECTIONS_OPTIONAL = ("obstacles", "doors", "objects", "moving")
#: (what an entry is called in messages, default-name prefix) per list section
_LIST_SECTIONS = {
    "obstacles": ("an obstacle", "o"),
    "doors": ("a door", "d"),
    "objects": ("an object", "b"),
    "moving": ("a moving obstacle", "h"),
}


# ---------------------------------------------------------------------------------------------
# reading


def load_scene(path: str | Path) -> Scene:
    """Read a scene file; the format follows the extension (`.toml` or `.json`)."""
    name = str(path)
    source = Source.from_file(path)
    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise SceneError(
            f"unknown scene format {Path(path).suffix or '(no extension)'!r}",
            path=name,
            hint="scene files end in .toml or .json",
        )
    return scene_from_dict(parse_scene_text(source, fmt), name)


def parse_scene_text(source: Source, fmt: str) -> dict[str, Any]:
    """Parse a scene file's text (format `toml` or `json`) into plain data, floats as `Decimal`."""
    if fmt not in ("toml", "json"):
        raise ValueError(f"unknown scene format {fmt!r}")
    import tomllib  # (imported with the first scene: a spec without one never needs it)

    try:
        if fmt == "toml":
            return tomllib.loads(source.text, parse_float=Decimal)
        data = json.loads(source.text, parse_float=Decimal, object_pairs_hook=_json_object)
    except tomllib.TOMLDecodeError as e:
        raise _toml_syntax_error(source, str(e)) from None
    except json.JSONDecodeError as e:
        span = source.span(e.pos, e.pos + 1)
        raise SceneError(f"invalid JSON: {e.msg}", span, path=source.name) from None
    except _DuplicateKey as e:
        raise SceneError(f"duplicate key {e.key!r} in a JSON object", path=source.name) from None
    except RecursionError:
        raise SceneError(f"invalid {fmt.upper()}: nested too deeply", path=source.name) from None
    except ValueError as e:  # an integer literal longer than Python converts (4300 digits)
        raise SceneError(f"invalid {fmt.upper()}: {e}", path=source.name) from None
    if not isinstance(data, dict):
        raise SceneError(
            f"expected an object at the top level, got {_describe(data)}", path=source.name
        )
    return data


def _toml_syntax_error(source: Source, message: str) -> SceneError:
    """A located `SceneError` from a `TOMLDecodeError` message ending in `(at line L, column C)`."""
    found = _TOML_AT.search(message)
    text = message[: found.start()] if found else message
    if found and found.group(1):
        line, column = int(found.group(1)), int(found.group(2))
        lines = source.text.split("\n")
        offset = sum(len(t) + 1 for t in lines[: line - 1]) + column - 1
    else:
        offset = len(source.text)
    return SceneError(f"invalid TOML: {text}", source.span(offset, offset + 1), path=source.name)


class _DuplicateKey(Exception):
    def __init__(self, key: str) -> None:
        self.key = key


def _json_object(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """Build a JSON object, refusing repeated keys (TOML refuses them too)."""
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = value
    return out


# ---------------------------------------------------------------------------------------------
# validation


def scene_from_dict(data: Mapping[str, Any], name: str = "<scene>") -> Scene:
    """Validate plain data (as read from TOML/JSON, or built in Python) into a `Scene`.

    `name` is the file the data came from; it names the scene and prefixes every error.
    """
    return _SceneReader(name).read(data)


class _SceneReader:
    """Validates one scene's data; `name` is the file every error it raises names."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.names: dict[str, str] = {}  # entity name -> where it was given

    # -- errors ---------------------------------------------------------------------------

    def fail(self, where: str, message: str, hint: str | None = None) -> SceneError:
        prefix = f"{where}: " if where else ""
        return SceneError(prefix + message, path=self.name, hint=hint)

    # -- structure ------------------------------------------------------------------------

    def read(self, data: Mapping[str, Any]) -> Scene:
        if not isinstance(data, Mapping):
            raise self.fail("", f"expected a table at the top level, got {_describe(data)}")
        self.fields(data, "", "a scene", _SECTIONS_REQUIRED, _SECTIONS_OPTIONAL, sections=True)
        lists = {key: self.entries(data, key) for key in _SECTIONS_OPTIONAL}
        return Scene(
            workspace=self.workspace(data["workspace"]),
            agent=self.agent(data["agent"]),
            robot=self.robot(data["robot"]),
            obstacles=tuple(self.obstacle(e, w, n) for e, w, n in lists["obstacles"]),
            doors=tuple(self.door(e, w, n) for e, w, n in lists["doors"]),
            objects=tuple(self.object(e, w, n) for e, w, n in lists["objects"]),
            moving=tuple(self.moving(e, w, n) for e, w, n in lists["moving"]),
            name=self.name,
        )

    def table(self, value: Any, where: str, what: str) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(where, f"expected a table ({what}), got {_describe(value)}")
        return value

    def fields(
        self,
        table: Mapping[str, Any],
        where: str,
        what: str,
        required: tuple[str, ...],
        optional: tuple[str, ...] = (),
        sections: bool = False,
    ) -> None:
        """Refuse unknown keys (suggesting near ones) and report the first missing key."""
        allowed = required + optional
        kind = "section" if sections else "field"
        for key in table:
            if key not in allowed:
                near = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.5)
                hint = f"did you mean {near[0]!r}? " if near else ""
                hint += f"the {kind}s of {what} are: {', '.join(allowed)}"
                raise self.fail(where, f"unknown {kind} {key!r}", hint=hint)
        for key in required:
            if key not in table:
                raise self.fail(
                    where, f"missing {kind} {key!r} ({what} needs {', '.join(required)})"
                )

    def entries(
        self, data: Mapping[str, Any], key: str
    ) -> list[tuple[Mapping[str, Any], str, str]]:
        """The entries of a list section with their paths and names (given or default)."""
        what, prefix = _LIST_SECTIONS[key]
        value = data.get(key, [])
        if not isinstance(value, list):
            raise self.fail(key, f"expected a list of tables, got {_describe(value)}")
        out = []
        for i, entry in enumerate(value, start=1):
            where = f"{key}[{i - 1}]"
            entry = self.table(entry, where, what)
            if "name" in entry:
                name = self.entity_name(entry["name"], f"{where}.name")
            else:
                name = self.entity_name(f"{prefix}{i}", where, default=True)
            out.append((entry, where, name))
        return out

    def entity_name(self, value: Any, where: str, default: bool = False) -> str:
        if not isinstance(value, str):
            raise self.fail(where, f"expected a name (a string), got {_describe(value)}")
        if not _IDENTIFIER.fullmatch(value):
            raise self.fail(
                where,
                f"{value!r} is not a valid name",
                hint="names are identifiers: a letter or _, then letters, digits or _",
            )
        if value in RESERVED:
            raise self.fail(
                where,
                f"{value!r} is a reserved word of the language",
                hint=f"choose another name, e.g. {value + '_1'!r}",
            )
        if value in self.names:
            raise self.fail(
                where,
                f"duplicate name {value!r} (already used by {self.names[value]})",
                hint=f"{value!r} is this entry's default name; give it a name" if default else None,
            )
        self.names[value] = where
        return value

    # -- sections -------------------------------------------------------------------------

    def workspace(self, value: Any) -> Workspace:
        t = self.table(value, "workspace", "the workspace")
        self.fields(t, "workspace", "the workspace", ("x", "y", "l"))
        return Workspace(
            x=self.number(t["x"], "workspace.x"),
            y=self.number(t["y"], "workspace.y"),
            l=self.positive(t["l"], "workspace.l"),
        )

    def agent(self, value: Any) -> Agent:
        t = self.table(value, "agent", "the agent")
        self.fields(t, "agent", "the agent", ("l",))
        return Agent(l=self.positive(t["l"], "agent.l"))

    def robot(self, value: Any) -> Robot:
        t = self.table(value, "robot", "the robot")
        self.fields(t, "robot", "the robot", ("at",), ("limits",))
        at = self.vector(t["at"], "robot.at", ("x", "y", "heading"))
        limits: dict[str, float] = {}
        if "limits" in t:
            lt = self.table(t["limits"], "robot.limits", "the robot's limits")
            names = LIMITS + tuple(LIMIT_ALIASES)
            self.fields(lt, "robot.limits", "the robot's limits", (), names)
            for key, raw in lt.items():
                name, where = LIMIT_ALIASES.get(key, key), f"robot.limits.{key}"
                if name in limits:
                    raise self.fail(where, f"{key!r} is another name of {name!r}, given already")
                if name in LIMITS_NON_NEGATIVE:
                    exact = self.number(raw, where, minimum=0)
                else:
                    exact = self.positive(raw, where)
                limits[name] = self.real(exact, where)
        return Robot(at=(at[0], at[1], at[2]), limits=limits)

    def obstacle(self, t: Mapping[str, Any], where: str, name: str) -> Obstacle:
        self.fields(t, where, "an obstacle", ("p1", "p2"), ("name",))
        p1 = self.vector(t["p1"], f"{where}.p1", ("x", "y"))
        p2 = self.vector(t["p2"], f"{where}.p2", ("x", "y"))
        return Obstacle(name=name, p1=(p1[0], p1[1]), p2=(p2[0], p2[1]))

    def door(self, t: Mapping[str, Any], where: str, name: str) -> Door:
        self.fields(t, where, "a door", ("q1", "q2"), ("name",))
        q1 = self.vector(t["q1"], f"{where}.q1", ("x", "y", "heading"))
        q2 = self.vector(t["q2"], f"{where}.q2", ("x", "y", "heading"))
        return Door(name=name, q1=(q1[0], q1[1], q1[2]), q2=(q2[0], q2[1], q2[2]))

    def object(self, t: Mapping[str, Any], where: str, name: str) -> Object:
        self.fields(t, where, "an object", ("l", "at"), ("name",))
        at = self.vector(t["at"], f"{where}.at", ("x", "y"))
        return Object(name=name, l=self.positive(t["l"], f"{where}.l"), at=(at[0], at[1]))

    def moving(self, t: Mapping[str, Any], where: str, name: str) -> MovingObstacle:
        optional = ("name", "speed", "radius", "behaviour", "heading", "park_until")
        self.fields(t, where, "a moving obstacle", ("at",), optional)
        at = self.vector(t["at"], f"{where}.at", ("x", "y"))
        fields: dict[str, Any] = {}
        for key in ("speed", "radius", "heading", "park_until"):
            if key in t:
                at_key = f"{where}.{key}"
                if key == "radius":
                    exact = self.positive(t[key], at_key)
                else:
                    exact = self.number(t[key], at_key, None if key == "heading" else 0)
                fields[key] = self.real(exact, at_key)
        if "behaviour" in t:
            fields["behaviour"] = self.choice(t["behaviour"], f"{where}.behaviour", BEHAVIOURS)
        if "park_until" in t and fields.get("behaviour") != "parked":
            raise self.fail(
                f"{where}.park_until",
                "only a parked moving obstacle has a park_until",
                hint='add behaviour = "parked", or leave park_until out',
            )
        xy = (self.real(at[0], f"{where}.at[0] (x)"), self.real(at[1], f"{where}.at[1] (y)"))
        return MovingObstacle(name=name, at=xy, **fields)

    # -- values ---------------------------------------------------------------------------

    def number(self, value: Any, where: str, minimum: int | None = None) -> Fraction:
        """An exact number: ints and decimals become `Fraction`s; no booleans, NaN or inf."""
        if isinstance(value, bool) or not isinstance(value, (int, float, Decimal, Fraction)):
            raise self.fail(where, f"expected a number, got {_describe(value)}")
        if (
            isinstance(value, Decimal)
            and not value.is_finite()
            or (isinstance(value, float) and not math.isfinite(value))
        ):
            raise self.fail(where, f"expected a finite number, got {_describe(value)}")
        if isinstance(value, Decimal) and value and abs(value.adjusted()) > _EXPONENT_LIMIT:
            raise self.fail(where, f"number out of range (beyond 1e{_EXPONENT_LIMIT}), got {value}")
        if isinstance(value, int) and abs(value) >= 10 ** (_EXPONENT_LIMIT + 1):
            # as for decimals: no scene is that big, and the runtime's floats end near 1e308
            digits = len(str(abs(value)))
            raise self.fail(
                where,
                f"number out of range (beyond 1e{_EXPONENT_LIMIT}), got a {digits}-digit integer",
            )
        exact = Fraction(str(value)) if isinstance(value, float) else Fraction(value)
        if minimum is not None and exact < minimum:
            raise self.fail(where, f"must be at least {minimum}, got {_describe(value)}")
        return exact

    def real(self, exact: Fraction, where: str) -> float:
        """A number the runtime simulates with, as a float (range-checked by `number`)."""
        try:
            return float(exact)
        except OverflowError:  # a Fraction built in Python, not read from a file
            raise self.fail(where, f"number out of range for a float, got {exact}") from None

    def positive(self, value: Any, where: str) -> Fraction:
        exact = self.number(value, where)
        if exact <= 0:
            raise self.fail(where, f"must be positive, got {_describe(value)}")
        return exact

    def vector(self, value: Any, where: str, parts: tuple[str, ...]) -> tuple[Fraction, ...]:
        shape = f"{len(parts)} numbers [{', '.join(parts)}]"
        if not isinstance(value, list):
            raise self.fail(where, f"expected {shape}, got {_describe(value)}")
        if len(value) != len(parts):
            raise self.fail(where, f"expected {shape}, got {len(value)}")
        return tuple(
            self.number(v, f"{where}[{i}] ({p})") for i, (v, p) in enumerate(zip(value, parts))
        )

    def choice(self, value: Any, where: str, options: tuple[str, ...]) -> str:
        if value not in options or not isinstance(value, str):
            listed = ", ".join(repr(o) for o in options)
            near = difflib.get_close_matches(str(value), options, n=1, cutoff=0.6)
            hint = f"did you mean {near[0]!r}?" if near else None
            raise self.fail(where, f"expected one of {listed}, got {_describe(value)}", hint=hint)
        return value


def _describe(value: Any) -> str:
    """A value as a message shows it: `true (a boolean)`, `"5000" (a string)`, `a list of 2`."""
    if isinstance(value, bool):
        return f"{str(value).lower()} (a boolean)"
    if isinstance(value, str):
        return f"{json.dumps(value)} (a string)"
    if isinstance(value, (int, Fraction)):
        return str(value)
    if isinstance(value, (float, Decimal)):
        return str(value).lower().replace("infinity", "inf")
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, Mapping):
        return "a table"
    if value is None:
        return "null"
    return type(value).__name__


# ---------------------------------------------------------------------------------------------
# writing


def scene_to_dict(scene: Scene) -> dict[str, Any]:
    """A scene as plain data in the file schema, every name explicit.

    Integers stay `int`; other numbers become `float` only where that is exact (a short
    decimal such as 0.1); a number with no exact decimal form (1/3) is a `SceneError`.
    """

    def num(value: Fraction, where: str) -> int | float:
        return _plain_number(value, where, scene.name)

    def vec(values: tuple[Fraction, ...], where: str) -> list[int | float]:
        return [num(v, f"{where}[{i}]") for i, v in enumerate(values)]

    w = scene.workspace
    data: dict[str, Any] = {
        "workspace": {
            "x": num(w.x, "workspace.x"),
            "y": num(w.y, "workspace.y"),
            "l": num(w.l, "workspace.l"),
        },
        "agent": {"l": num(scene.agent.l, "agent.l")},
        "robot": {"at": vec(scene.robot.at, "robot.at")},
    }
    if scene.robot.limits:
        data["robot"]["limits"] = {k: _float(v) for k, v in scene.robot.limits.items()}
    data["obstacles"] = [
        {
            "name": o.name,
            "p1": vec(o.p1, f"obstacles[{i}].p1"),
            "p2": vec(o.p2, f"obstacles[{i}].p2"),
        }
        for i, o in enumerate(scene.obstacles)
    ]
    data["doors"] = [
        {"name": d.name, "q1": vec(d.q1, f"doors[{i}].q1"), "q2": vec(d.q2, f"doors[{i}].q2")}
        for i, d in enumerate(scene.doors)
    ]
    data["objects"] = [
        {"name": b.name, "l": num(b.l, f"objects[{i}].l"), "at": vec(b.at, f"objects[{i}].at")}
        for i, b in enumerate(scene.objects)
    ]
    if scene.moving:
        data["moving"] = [
            {
                "name": h.name,
                "at": [_float(h.at[0]), _float(h.at[1])],
                "speed": _float(h.speed),
                "radius": _float(h.radius),
                "behaviour": h.behaviour,
                "heading": _float(h.heading),
            }
            for h in scene.moving
        ]
        for entry, h in zip(data["moving"], scene.moving):
            if math.isfinite(h.park_until):
                entry["park_until"] = _float(h.park_until)
    return data


def dumps_scene(scene: Scene, fmt: str = "toml", comment: str | None = None) -> str:
    """A scene as the text of a scene file in format `toml` or `json`.

    `comment` heads a TOML file as `#` lines; JSON has no comments, so it is left out there.
    """
    data = scene_to_dict(scene)
    if fmt == "json":
        return _json_value(data, "") + "\n"
    if fmt == "toml":
        head = "".join(f"# {line}".rstrip() + "\n" for line in (comment or "").splitlines())
        return head + ("\n" if head else "") + _toml_document(data)
    raise ValueError(f"unknown scene format {fmt!r}")


def dump_scene(scene: Scene, path: str | Path, comment: str | None = None) -> None:
    """Write a scene file; the format follows the extension (`.toml` or `.json`)."""
    fmt = FORMATS.get(Path(path).suffix.lower())
    if fmt is None:
        raise SceneError(
            f"unknown scene format {Path(path).suffix or '(no extension)'!r}",
            path=str(path),
            hint="scene files end in .toml or .json",
        )
    text = dumps_scene(scene, fmt, comment)
    from ..outputs import write_text_atomic

    write_text_atomic(path, text)


def _plain_number(value: Fraction, where: str, name: str) -> int | float:
    if value.denominator == 1:
        return int(value)
    as_float = float(value)
    if Fraction(str(as_float)) != value:
        raise SceneError(f"{where}: {value} has no exact decimal form to write", path=name)
    return as_float


def _float(value: float) -> int | float:
    """Runtime numbers: whole ones written as ints, the rest as floats."""
    return int(value) if float(value).is_integer() else float(value)


def _json_value(value: Any, pad: str) -> str:
    """Indented JSON with each list of numbers on one line, as a person would write it."""
    inner = pad + "  "
    if isinstance(value, Mapping) and value:
        items = [f"{inner}{json.dumps(k)}: {_json_value(v, inner)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + f"\n{pad}}}"
    if isinstance(value, list) and any(isinstance(v, (Mapping, list)) for v in value):
        items = [inner + _json_value(v, inner) for v in value]
        return "[\n" + ",\n".join(items) + f"\n{pad}]"
    return json.dumps(value)


def _toml_document(data: Mapping[str, Any]) -> str:
    """A TOML document for scene-shaped data: tables, arrays of tables, scalars and arrays."""
    blocks: list[str] = []
    for key, value in data.items():
        if isinstance(value, Mapping):
            blocks.extend(_toml_table([key], value))
        elif isinstance(value, list) and all(isinstance(v, Mapping) for v in value):
            # an empty list is left out: written after a table, `key = []` would join that table
            for entry in value:
                lines = [f"[[{key}]]"] + [f"{k} = {_toml_value(v)}" for k, v in entry.items()]
                blocks.append("\n".join(lines) + "\n")
        else:
            blocks.insert(0, f"{key} = {_toml_value(value)}\n")
    return "\n".join(blocks)


def _toml_table(keys: list[str], table: Mapping[str, Any]) -> list[str]:
    scalars = [f"{k} = {_toml_value(v)}" for k, v in table.items() if not isinstance(v, Mapping)]
    out = ["\n".join([f"[{'.'.join(keys)}]"] + scalars) + "\n"]
    for k, v in table.items():
        if isinstance(v, Mapping):
            out.extend(_toml_table(keys + [k], v))
    return out


_TOML_SCALARS: dict[type, Callable[[Any], str]] = {
    bool: lambda v: "true" if v else "false",
    int: str,
    float: repr,
    str: json.dumps,
}


def _toml_value(value: Any) -> str:
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"cannot write {value!r} to TOML")
    return _TOML_SCALARS[type(value)](value)
