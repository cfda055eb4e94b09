"""`cosmopc run`: solve (or load) a plan, execute it in the runtime, replan with the compiler.

The receding horizon of the paper (§V, last paragraph): when a step cannot complete, the
supervisor hands over what it sees; `CompilerReplanner` writes that into the scene (the robot's
pose and the objects' states as the start, each blocking person as a square obstacle) and
solves the same specification again from there with the same compiler.
"""

from __future__ import annotations

import dataclasses
from fractions import Fraction
from pathlib import Path
from typing import Any

from .compiler import Program, load_program
from .errors import CosmopError
from .model.plan import extract_plan
from .scene.model import Object, Obstacle, Robot, Scene
from .source import Source

#: the library constants the runtime plans with when the user gives none: the paper's 0 lets
#: plans touch walls and objects, where passive safety lets the robot not move at all
RUN_CONSTS = {"clearance": Fraction(40)}


def numeric_steps(plan: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Plan steps with every number a float (the plan JSON may hold exact fractions as text)."""
    def num(v: Any) -> Any:
        if isinstance(v, str) and "/" in v:
            return float(Fraction(v))
        return v

    out = []
    for s in plan:
        step = dict(s)
        step["pose"] = [float(num(v)) for v in s["pose"]]
        step["objects"] = {k: {f: num(x) for f, x in o.items()} for k, o in s["objects"].items()}
        out.append(step)
    return out


class CompilerReplanner:
    """Solves the spec again from the runtime's current state (see the module docstring)."""

    def __init__(self, spec: Source, scene: Scene, consts: dict[str, Fraction], bound: int,
                 backend: str | None, timeout: float | None) -> None:
        self.spec = spec
        self.scene = scene
        self.consts = consts
        self.bound = bound
        self.backend = backend
        self.timeout = timeout
        self.log: list[dict[str, Any]] = []

    def scene_now(self, state: dict[str, Any], update: dict[str, Any]) -> Scene:
        x, y, heading = state["pose"]
        robot = Robot((Fraction(round(x)), Fraction(round(y)), Fraction(round(heading) % 360)),
                      dict(self.scene.robot.limits))
        objects = []
        for obj in self.scene.objects:
            now = state["objects"].get(obj.name, {})
            at = (Fraction(round(now.get("x", obj.at[0]))), Fraction(round(now.get("y", obj.at[1]))))
            objects.append(dataclasses.replace(obj, at=at, carried=bool(now.get("carried", False))))
        blocks = []
        for i, person in enumerate(update.get("blocking", [])):
            px, py = person.get("x", person.get("at", [0, 0])[0]), person.get("y", person.get("at", [0, 0])[1])
            r = person.get("radius", 250)
            blocks.append(Obstacle(f"person_{i}", (Fraction(round(px - r)), Fraction(round(py - r))),
                                   (Fraction(round(px + r)), Fraction(round(py + r)))))
        return dataclasses.replace(self.scene, robot=robot, objects=tuple(objects),
                                   obstacles=self.scene.obstacles + tuple(blocks))

    def __call__(self, state: dict[str, Any], update: dict[str, Any]) -> list[dict[str, Any]] | None:
        from .search import smallest_bound

        scene = self.scene_now(state, update)
        try:
            program = load_program(self.spec, scene, self.consts)
            low = max(0, len(state.get("remaining", [])) - 2)
            outcome = smallest_bound(program, low, max(low, self.bound) + 8,
                                     backend=self.backend, timeout=self.timeout)
        except CosmopError as e:
            self.log.append({"status": "error", "message": e.message})
            return None
        self.log.append({"status": outcome.status, "bound": outcome.bound})
        if outcome.trace is None:
            return None
        plan = extract_plan(program, outcome.trace) or []
        first = state.get("step", 1)
        steps = numeric_steps(plan)
        for k, s in enumerate(steps):
            s["step"] = first + k
        return steps


def objects_carried_supported() -> bool:
    return "carried" in Object.__dataclass_fields__


def run_command(spec_path: Path, scene: Scene, *, plan_path: Path | None, consts: dict[str, Fraction],
                bound: int | None, backend: str | None, timeout: float | None, humans: int,
                seed: int, limits: dict[str, str], log_path: Path | None,
                plot_path: Path | None, animate_path: Path | None, replan: bool = True
                ) -> tuple[int, str]:
    """The whole `run`: returns (exit code, summary text)."""
    from . import exitcodes
    from .compiler import resolve_bound, solve
    from .runtime import load_plan, run_plan

    spec = Source.from_file(spec_path)
    program: Program = load_program(spec, scene, consts)
    initial = None
    if plan_path is not None:
        plan = load_plan(plan_path, scene)
        steps: list[Any] = list(plan.steps)
        initial = plan
        K = len(steps)
    else:
        K = resolve_bound(program, bound)
        outcome = solve(program, K, backend, timeout)
        if outcome.trace is None:
            code = exitcodes.UNSAT if outcome.status == "unsat" else exitcodes.UNKNOWN
            return code, f"{outcome.status}: no plan within bound {K}; nothing to run"
        steps = numeric_steps(extract_plan(program, outcome.trace) or [])
    replanner = CompilerReplanner(spec, scene, consts, K, backend, timeout) if replan else None
    result = run_plan(scene, steps, humans=humans, seed=seed, limits=limits, replan=replanner,
                      initial=initial)
    if log_path is not None:
        try:
            log_path.write_text(result.to_json(indent=1) + "\n", encoding="utf-8")
        except OSError as e:
            from .errors import UsageError

            raise UsageError(f"cannot write {log_path}: {e.strerror or e}") from None
    if plot_path is not None:
        from .report.plot import plot_run

        tracks: dict[str, list[tuple[float, float]]] = {}
        names = [p.get("name", f"h{i}") for i, p in enumerate(result.people)]
        for cycle in result.log:
            for i, pos in enumerate(cycle.people):
                tracks.setdefault(names[i] if i < len(names) else f"h{i}", []).append(pos)
        plot_run(scene, [c.pose for c in result.log], tracks, plot_path)
    if animate_path is not None:
        from .runtime import animate_run

        animate_run(scene, result, animate_path)
    lines = [result.summary()]
    lines.append(f"least distance to any obstacle while moving: {result.min_distance_moving:.1f} "
                 f"mm (people may walk into a stopped robot: overall {result.min_distance:.1f} mm)")
    for v in result.violations[:10]:
        lines.append(f"safety violation: {v}")
    if result.message:
        lines.append(result.message)
    code = exitcodes.SUCCESS if result.completed and result.safe else exitcodes.RUN_FAILED
    return code, "\n".join(lines)
