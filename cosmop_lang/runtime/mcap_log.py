"""A run as an MCAP file for Foxglove: JSON messages with JSON schemas, on these topics.

| topic | schema | when |
|---|---|---|
| /scene | foxglove.SceneUpdate | at 0: walls (cubes), doors (lines), the workspace edge |
| /objects | foxglove.SceneUpdate | when an object moves, is picked up or set down |
| /robot/pose | foxglove.PoseInFrame | every control cycle |
| /robot/footprint | foxglove.SceneUpdate | every cycle: the robot's square (a cube) |
| /robot/state | cosmop.RobotState | every cycle: pose, v, omega, the command, braking, step, footprint |
| /people | foxglove.SceneUpdate | every cycle: a cylinder per person |
| /people/state | cosmop.People | every cycle: name, position, radius of each person |
| /plan | cosmop.Plan | when a plan begins (the initial one, each replan's) |
| /plan/path | foxglove.SceneUpdate | with /plan: the waypoints as a line strip |
| /plan/step | cosmop.Step | when the current step changes |
| /monitor/events | cosmop.MonitorEvent | violations, contacts, replans, clamps, at their time |
| /monitor/markers | foxglove.SceneUpdate | the same events as coloured spheres where the robot was |

Foxglove works in metres and seconds: positions are converted from mm, log times are the
simulated time (from 0) in nanoseconds, every frame is `map`. The `cosmop.*` messages keep the
runtime's units (mm, deg, s).
"""

from __future__ import annotations

import bisect
import json
import math
from typing import IO, Any

from ..scene.model import Scene
from .log import RunResult

FRAME = "map"
_NUM = {"type": "number"}
_STR = {"type": "string"}
_INT = {"type": "integer"}
_BOOL = {"type": "boolean"}


def _obj(**props: Any) -> dict[str, Any]:
    return {"type": "object", "properties": props}


def _arr(items: dict[str, Any]) -> dict[str, Any]:
    return {"type": "array", "items": items}


_TIME = _obj(sec=_INT, nsec=_INT)
_VEC3 = _obj(x=_NUM, y=_NUM, z=_NUM)
_QUAT = _obj(x=_NUM, y=_NUM, z=_NUM, w=_NUM)
_POSE = _obj(position=_VEC3, orientation=_QUAT)
_COLOR = _obj(r=_NUM, g=_NUM, b=_NUM, a=_NUM)
_CUBE = _obj(pose=_POSE, size=_VEC3, color=_COLOR)
_CYL = _obj(pose=_POSE, size=_VEC3, bottom_scale=_NUM, top_scale=_NUM, color=_COLOR)
_SPHERE = _obj(pose=_POSE, size=_VEC3, color=_COLOR)
_LINE = _obj(type=_INT, pose=_POSE, thickness=_NUM, scale_invariant=_BOOL,
             points=_arr(_VEC3), color=_COLOR, colors=_arr(_COLOR), indices=_arr(_INT))
_TEXT = _obj(pose=_POSE, billboard=_BOOL, font_size=_NUM, scale_invariant=_BOOL,
             color=_COLOR, text=_STR)
_ENTITY = _obj(timestamp=_TIME, frame_id=_STR, id=_STR, lifetime=_TIME, frame_locked=_BOOL,
               metadata=_arr(_obj(key=_STR, value=_STR)), arrows=_arr({}), cubes=_arr(_CUBE),
               spheres=_arr(_SPHERE), cylinders=_arr(_CYL), lines=_arr(_LINE),
               triangles=_arr({}), texts=_arr(_TEXT), models=_arr({}))
_STEP = _obj(step=_INT, primitive=_STR, args=_arr(_STR), pose=_arr(_NUM), objects=_obj())

SCHEMAS: dict[str, dict[str, Any]] = {
    "foxglove.SceneUpdate": _obj(
        deletions=_arr(_obj(timestamp=_TIME, type=_INT, id=_STR)), entities=_arr(_ENTITY)
    ),
    "foxglove.PoseInFrame": _obj(timestamp=_TIME, frame_id=_STR, pose=_POSE),
    "cosmop.RobotState": _obj(
        t=_NUM, x=_NUM, y=_NUM, heading=_NUM, v=_NUM, omega=_NUM, command_v=_NUM,
        command_omega=_NUM, braking=_BOOL, step=_INT, footprint=_arr(_arr(_NUM)),
    ),
    "cosmop.People": _obj(t=_NUM, people=_arr(_obj(name=_STR, x=_NUM, y=_NUM, radius=_NUM))),
    "cosmop.Plan": _obj(t=_NUM, steps=_arr(_STEP)),
    "cosmop.Step": _obj(t=_NUM, step=_INT, primitive=_STR, args=_arr(_STR), target=_arr(_NUM)),
    "cosmop.MonitorEvent": _obj(
        t=_NUM, end=_NUM, event=_STR, kind=_STR, subject=_STR, detail=_STR,
        distance=_NUM, envelope=_NUM,
    ),
}

#: topic -> schema name
TOPICS = {
    "/scene": "foxglove.SceneUpdate",
    "/objects": "foxglove.SceneUpdate",
    "/robot/pose": "foxglove.PoseInFrame",
    "/robot/footprint": "foxglove.SceneUpdate",
    "/robot/state": "cosmop.RobotState",
    "/people": "foxglove.SceneUpdate",
    "/people/state": "cosmop.People",
    "/plan": "cosmop.Plan",
    "/plan/path": "foxglove.SceneUpdate",
    "/plan/step": "cosmop.Step",
    "/monitor/events": "cosmop.MonitorEvent",
    "/monitor/markers": "foxglove.SceneUpdate",
}

_COLOURS = {
    "wall": (0.25, 0.25, 0.25, 1.0),
    "door": (0.6, 0.4, 0.1, 1.0),
    "object": (0.9, 0.6, 0.1, 1.0),
    "robot": (0.12, 0.47, 0.71, 0.8),
    "person": (0.8, 0.2, 0.6, 0.6),
    "plan": (0.2, 0.7, 0.3, 1.0),
    "violation": (0.9, 0.0, 0.0, 1.0),
    "contact": (1.0, 0.6, 0.0, 1.0),
    "replan": (0.5, 0.0, 0.9, 1.0),
    "clamp": (0.5, 0.5, 0.5, 1.0),
}


def _time(t: float) -> dict[str, int]:
    ns = round(t * 1e9)
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def _colour(name: str) -> dict[str, float]:
    r, g, b, a = _COLOURS[name]
    return {"r": r, "g": g, "b": b, "a": a}


def _pose(x_mm: float, y_mm: float, heading_deg: float = 0.0, z: float = 0.0) -> dict[str, Any]:
    half = math.radians(heading_deg) / 2
    return {
        "position": {"x": x_mm / 1000, "y": y_mm / 1000, "z": z},
        "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)},
    }


def _entity(t: float, ident: str, **shapes: list[dict[str, Any]]) -> dict[str, Any]:
    entity: dict[str, Any] = {
        "timestamp": _time(t), "frame_id": FRAME, "id": ident, "lifetime": _time(0.0),
        "frame_locked": False, "metadata": [],
    }
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts",
                 "models"):
        entity[kind] = shapes.get(kind, [])
    return entity


def _update(*entities: dict[str, Any]) -> dict[str, Any]:
    return {"deletions": [], "entities": list(entities)}


def _cube(x0: float, y0: float, x1: float, y1: float, colour: str, height: float) -> dict:
    thick = 20.0  # walls of zero thickness are drawn 20 mm thick
    w, h = max(x1 - x0, thick), max(y1 - y0, thick)
    return {"pose": _pose((x0 + x1) / 2, (y0 + y1) / 2, 0.0, height / 2),
            "size": {"x": w / 1000, "y": h / 1000, "z": height}, "color": _colour(colour)}


def _line(points: list[tuple[float, float]], colour: str, t: float = 0.02) -> dict[str, Any]:
    return {"type": 0, "pose": _pose(0.0, 0.0), "thickness": t, "scale_invariant": False,
            "points": [{"x": x / 1000, "y": y / 1000, "z": 0.01} for x, y in points],
            "color": _colour(colour), "colors": [], "indices": []}


def _footprint(x: float, y: float, heading: float, half: float) -> list[list[float]]:
    c, s = math.cos(math.radians(heading)), math.sin(math.radians(heading))
    return [[x + c * dx - s * dy, y + s * dx + c * dy]
            for dx, dy in ((half, half), (-half, half), (-half, -half), (half, -half))]


def scene_markers(scene: Scene) -> dict[str, Any]:
    """The scene's walls, doors and workspace edge as one SceneUpdate."""
    walls = [_cube(float(o.xmin), float(o.ymin), float(o.xmax), float(o.ymax), "wall", 1.0)
             for o in scene.obstacles]
    doors = [_line([(float(d.q1[0]), float(d.q1[1])), (float(d.q2[0]), float(d.q2[1]))], "door")
             for d in scene.doors]
    ws = scene.workspace
    h = float(ws.l) / 2
    x0, y0, x1, y1 = float(ws.x) - h, float(ws.y) - h, float(ws.x) + h, float(ws.y) + h
    edge = _line([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)], "wall")
    return _update(_entity(0.0, "walls", cubes=walls), _entity(0.0, "doors", lines=doors + [edge]))


def run_messages(scene: Scene, result: RunResult) -> list[tuple[str, float, dict[str, Any]]]:
    """(topic, time, message) for the whole run, in time order (stable within a time)."""
    out: list[tuple[str, float, dict[str, Any]]] = [("/scene", 0.0, scene_markers(scene))]
    half = float(scene.agent.l) / 2
    sides = {b.name: float(b.l) for b in scene.objects}
    names = [p.get("name", f"person{i + 1}") for i, p in enumerate(result.people)]
    radii = [float(p.get("radius", 250.0)) for p in result.people]
    last_objects: object = None
    last_step: int | None = None
    targets = {(s.step, round(s.start, 6)): s for s in result.steps}
    for c in result.log:
        x, y, heading = c.pose
        out.append(("/robot/pose", c.t, {"timestamp": _time(c.t), "frame_id": FRAME,
                                          "pose": _pose(x, y, heading)}))
        box = {"pose": _pose(x, y, heading, 0.15), "size": {"x": 2 * half / 1000,
               "y": 2 * half / 1000, "z": 0.3}, "color": _colour("robot")}
        out.append(("/robot/footprint", c.t, _update(_entity(c.t, "robot", cubes=[box]))))
        out.append(("/robot/state", c.t, {
            "t": c.t, "x": x, "y": y, "heading": heading, "v": c.v, "omega": c.omega,
            "command_v": c.command[0], "command_omega": c.command[1], "braking": c.braking,
            "step": c.step, "footprint": _footprint(x, y, heading, half)}))
        people = [{"name": names[i] if i < len(names) else f"person{i + 1}", "x": px, "y": py,
                   "radius": radii[i] if i < len(radii) else 250.0}
                  for i, (px, py) in enumerate(c.people)]
        cylinders = [{"pose": _pose(p["x"], p["y"], 0.0, 0.85),
                      "size": {"x": 2 * p["radius"] / 1000, "y": 2 * p["radius"] / 1000,
                               "z": 1.7}, "bottom_scale": 1.0, "top_scale": 1.0,
                      "color": _colour("person")} for p in people]
        out.append(("/people", c.t, _update(_entity(c.t, "people", cylinders=cylinders))))
        out.append(("/people/state", c.t, {"t": c.t, "people": people}))
        if c.objects != last_objects:
            cubes = [_cube(ox - sides.get(n, 100) / 2, oy - sides.get(n, 100) / 2,
                           ox + sides.get(n, 100) / 2, oy + sides.get(n, 100) / 2, "object",
                           0.5 if carried else 0.3) for n, ox, oy, carried in c.objects]
            out.append(("/objects", c.t, _update(_entity(c.t, "objects", cubes=cubes))))
            last_objects = c.objects
        if c.step != last_step:
            rec = next((s for (k, start), s in targets.items()
                        if k == c.step and start <= c.t + 1e-6 and s.end >= c.t - 1e-6), None)
            target = [] if rec is None or rec.target is None else [
                v for v in rec.target if math.isfinite(v)]
            out.append(("/plan/step", c.t, {
                "t": c.t, "step": c.step, "primitive": rec.primitive if rec else "",
                "args": list(rec.args) if rec else [], "target": target}))
            last_step = c.step
    for plan in result.plans:
        t = float(plan["time"])
        out.append(("/plan", t, {"t": t, "steps": plan["steps"]}))
        path = [(float(s["pose"][0]), float(s["pose"][1])) for s in plan["steps"]]
        out.append(("/plan/path", t, _update(_entity(t, "plan", lines=[_line(path, "plan")]))))
    times = [c.t for c in result.log]
    for t, event in monitor_events(result):
        out.append(("/monitor/events", t, event))
        if times:
            x, y, _ = result.log[max(0, bisect.bisect_right(times, t) - 1)].pose
            colour = "violation" if event["event"] == "violation" else event["event"]
            marker = {"pose": _pose(x, y, 0.0, 0.4), "size": {"x": 0.25, "y": 0.25, "z": 0.25},
                      "color": _colour(colour)}
            out.append(("/monitor/markers", t, _update(_entity(
                t, f"{event['event']}-{t:.3f}-{event['subject']}", spheres=[marker]))))
    out.sort(key=lambda m: m[1])
    return out


def monitor_events(result: RunResult) -> list[tuple[float, dict[str, Any]]]:
    """The run's violations, contacts, replans and clamps as `cosmop.MonitorEvent`s."""
    def event(t: float, end: float, kind: str, what: str, subject: str, detail: str,
              d: float = 0.0, env: float = 0.0) -> tuple[float, dict[str, Any]]:
        return t, {"t": t, "end": end, "event": kind, "kind": what, "subject": subject,
                   "detail": detail, "distance": d, "envelope": env}

    events = [event(v.time, v.end, "violation", v.kind, v.obstacle,
                    f"v {v.v:.0f} mm/s, omega {v.omega:.1f} deg/s", v.distance, v.envelope)
              for v in result.violations]
    events += [event(c.start, c.end, "contact", "person on the stopped robot", c.person,
                     f"{c.duration:.2f} s", c.depth) for c in result.contacts]
    events += [event(r.time, r.time, "replan", "replan", f"step {r.step}",
                     r.reason + (f"; {r.rejected}" if r.rejected else "")) for r in result.replans]
    events += [event(c.time, c.time, "clamp", c.limit, "robot",
                     f"asked {c.asked[0]:.0f} mm/s, {c.asked[1]:.1f} deg/s; "
                     f"given {c.given[0]:.0f} mm/s, {c.given[1]:.1f} deg/s")
               for c in result.clamps]
    return sorted(events, key=lambda e: e[0])


def write_mcap(stream: IO[bytes], scene: Scene, result: RunResult) -> None:
    """Write the run to an open binary stream as MCAP."""
    from mcap.writer import Writer

    writer = Writer(stream)
    writer.start(profile="", library="cosmop-lang")
    schema_ids = {name: writer.register_schema(name, "jsonschema",
                                               json.dumps(schema).encode("utf-8"))
                  for name, schema in SCHEMAS.items()}
    channels = {topic: writer.register_channel(topic, "json", schema_ids[name])
                for topic, name in TOPICS.items()}
    for seq, (topic, t, message) in enumerate(run_messages(scene, result)):
        ns = round(t * 1e9)
        data = json.dumps(message, allow_nan=False, separators=(",", ":")).encode("utf-8")
        writer.add_message(channels[topic], log_time=ns, data=data, publish_time=ns, sequence=seq)
    writer.finish()
