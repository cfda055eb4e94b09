"""The tasks of a campaign and a sweep: pure functions of their parameters.

Every parameter object carries the texts of its task and scene (`SceneTexts`), so a worker needs
no shared files, only the same cosmop-lang. Each task returns a small JSON-ready record: what
it ran, what came out, and `timings` and `worker` (the only fields that differ between two runs
of the same task). A task never raises for a failure of its own: the record carries `error`.

    plan = solve_plan(case, backend, timeout)          # once per scene, shared by its runs
    record = run_task(RunParams(...), plan)            # one seeded `run` among people
    record = solve_task(SolveParams(...))              # one solve of a sweep
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass
from fractions import Fraction
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import CosmopError

if TYPE_CHECKING:
    from ..compiler import Program
    from ..scene.model import Scene

#: people behaviours of a campaign: `mixed` is what `cosmopc run --humans` generates (the
#: behaviours in turn); the others give every generated person that one behaviour
BEHAVIOURS = ("mixed", "straight", "random", "crossing", "parked")


@dataclass(frozen=True)
class SceneTexts:
    """A task and its scene as texts, with the local libraries the task imports."""

    spec_name: str
    spec_text: str
    scene_name: str
    scene_text: str
    scene_fmt: str  #: "toml" or "json"
    libraries: tuple[tuple[str, str], ...] = ()  #: (file name, text) beside the task
    rooms: int | None = None  #: a generated rooms scene: its number of rooms and side (m)
    size_m: float | None = None


@dataclass(frozen=True)
class SceneCase:
    """A scene of the grid: its texts, constant overrides and bound (fixed by the config)."""

    name: str
    index: int  #: its [[scenes]] entry in the config
    texts: SceneTexts
    consts: tuple[tuple[str, str], ...]  #: the config's overrides, as exact-number text
    bound: int | None
    #: the constants a run plans with: the overrides, and `run.RUN_CONSTS` where declared
    run_consts: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class RunParams:
    """One seeded execution of a scene's plan among people."""

    key: str
    case: SceneCase
    humans: int
    behaviour: str
    limits_name: str
    limits: tuple[tuple[str, str], ...]
    seed: int
    max_time: float
    backend: str
    timeout: float | None
    replan: bool


@dataclass(frozen=True)
class SolveParams:
    """One solve of a sweep: a scene at a bound ("task", "auto" or K) on a backend."""

    key: str
    case: SceneCase
    bound: str
    backend: str
    repeat: int
    timeout: float | None


# ---------------------------------------------------------------------------------------------
# loading a case where the task runs


@cache
def _library_folder(texts: SceneTexts) -> str:
    """A folder holding the task and its local libraries (once per process and task)."""
    folder = Path(tempfile.mkdtemp(prefix="cosmop-campaign-"))
    for name, text in texts.libraries:
        (folder / name).write_text(text, encoding="utf-8")
    task = folder / Path(texts.spec_name).name
    task.write_text(texts.spec_text, encoding="utf-8")
    return str(task)


def case_source(case: SceneCase) -> Any:
    """The task's `Source`; named as in the config, or placed beside its libraries."""
    from ..source import Source

    if case.texts.libraries:
        return Source.from_file(_library_folder(case.texts))
    return Source(case.texts.spec_name, case.texts.spec_text)


@cache
def case_scene(texts: SceneTexts) -> Scene:
    """The scene, parsed and validated from its text."""
    from ..scene.load import parse_scene_text, scene_from_dict
    from ..source import Source

    source = Source(texts.scene_name, texts.scene_text)
    return scene_from_dict(parse_scene_text(source, texts.scene_fmt), texts.scene_name)


def case_consts(case: SceneCase, run: bool) -> dict[str, Fraction]:
    from ..syntax.numbers import parse_exact

    return {k: parse_exact(v) for k, v in (case.run_consts if run else case.consts)}


def load_case_program(case: SceneCase, run: bool) -> Program:
    """The checked program of a case, with the run's constants (`run`) or the config's."""
    from ..compiler import load_program

    return load_program(case_source(case), case_scene(case.texts), case_consts(case, run))


# ---------------------------------------------------------------------------------------------
# the plan of a scene, shared by its runs


def solve_plan(case: SceneCase, backend: str, timeout: float | None) -> dict[str, Any]:
    """Solve a scene's task at its bound as `cosmopc run` does: {"status", "bound", "steps",
    "digest", "reason"}; steps only for "sat"; a failure is status "error" with its message."""
    from ..api import solve

    out: dict[str, Any] = {"scene": case.name, "bound": case.bound, "backend": backend,
                           "steps": [], "reason": ""}
    try:
        program = load_case_program(case, run=True)
        result = solve(program, bound=case.bound, backend=backend, timeout=timeout)
        out["status"] = result.status
        out["reason"] = result.reason
        if result.plan is not None:
            out["steps"] = [dict(s) for s in result.plan]
    except CosmopError as e:
        out.update(status="error", reason=str(e), exit_code=e.exit_code)
    out["digest"] = _digest(out["steps"])
    return out


# ---------------------------------------------------------------------------------------------
# one run


def run_task(params: RunParams, plan: dict[str, Any]) -> dict[str, Any]:
    """Execute `plan` (from `solve_plan`) once with `params`' people, seed and limits; the
    replanner solves the same task again on this worker when a step cannot complete."""
    start, cpu = time.perf_counter(), time.process_time()
    record = base_record(params)
    record["plan"] = {"bound": plan.get("bound"), "digest": plan.get("digest"),
                      "backend": plan.get("backend"), "status": plan.get("status")}
    try:
        if plan.get("status") != "sat":
            code = {"unknown": 3, "error": plan.get("exit_code", 4)}.get(plan["status"], 5)
            record["error"] = {"type": "NoPlan", "exit_code": code,
                               "message": f"{plan['status']}: no plan within bound "
                                          f"{plan.get('bound')}: {plan.get('reason', '')}".rstrip(": ")}
        else:
            record.update(_run(params, plan["steps"]))
    except CosmopError as e:
        record["error"] = {"type": type(e).__name__, "exit_code": e.exit_code, "message": str(e)}
    except Exception as e:  # noqa: BLE001 - recorded; the campaign goes on
        record["error"] = {"type": type(e).__name__, "exit_code": 4, "message": str(e)}
    record["timings"] = {"wall_s": round(time.perf_counter() - start, 3),
                         "cpu_s": round(time.process_time() - cpu, 3)}
    record["worker"] = worker_name()
    return record


def _run(params: RunParams, steps: list[dict[str, Any]]) -> dict[str, Any]:
    from ..run import CompilerReplanner
    from ..runtime import run_plan
    from ..runtime.people import generate_people

    case = params.case
    scene = case_scene(case.texts)
    replanner = None
    if params.replan:
        replanner = CompilerReplanner(case_source(case), scene, case_consts(case, True),
                                      case.bound or len(steps), params.backend, params.timeout)
    humans, people = params.humans, ()
    if params.behaviour != "mixed":
        people = tuple(dataclasses.replace(p, behaviour=params.behaviour)
                       for p in generate_people(scene, params.humans, params.seed))
        humans = 0
    result = run_plan(scene, [dict(s) for s in steps], humans=humans, seed=params.seed,
                      limits=dict(params.limits), replan=replanner, max_time=params.max_time,
                      people=people)
    d = result.to_dict()
    kinds = Counter(v.kind for v in result.violations)
    out = {
        "completed": result.completed, "safe": result.safe,
        "steps_done": result.steps_done, "steps_total": result.steps_total,
        "sim_time": d["sim_time"],
        "violations": len(result.violations), "violation_kinds": dict(sorted(kinds.items())),
        "replans": len(result.replans),
        "replans_failed": sum(r.new_steps is None for r in result.replans),
        "min_distance_moving": d["min_distance_moving"],
        "min_person_distance": d["min_person_distance"],
        "min_distance": d["min_distance"],
        "message": result.message,
        "digest": hashlib.sha256(result.to_json().encode("utf-8")).hexdigest(),
    }
    out.update(contact_fields(result, d))
    return out


def contact_fields(result: Any, d: dict[str, Any]) -> dict[str, Any]:
    """Robot-at-fault violations and contacts, from what the runtime reports.

    Today every `Violation` is the robot's (it happened while the robot moved), and a contact is
    a violation of kind `contact`; people walking into a stopped robot are not counted by the
    runtime (only `min_distance` shows them). Separate accounting, where the runtime has it
    (`contacts`, `robot_at_fault`), is taken as it is.
    """
    out: dict[str, Any] = {}
    if "robot_at_fault" in d:
        v = d["robot_at_fault"]
        out["robot_at_fault"] = len(v) if isinstance(v, list) else v
    else:
        out["robot_at_fault"] = len(result.violations)
    if "contacts" in d:
        v = d["contacts"]
        out["contacts"] = len(v) if isinstance(v, list) else v
        out["contacts_source"] = "runtime contacts"
    else:
        out["contacts"] = sum(v.kind == "contact" for v in result.violations)
        out["contacts_source"] = "violations of kind contact"
    return out


# ---------------------------------------------------------------------------------------------
# one solve of a sweep


def solve_task(params: SolveParams) -> dict[str, Any]:
    """Solve the scene's task at `params.bound` on `params.backend`: answer, K and timings."""
    from ..api import solve

    start = time.perf_counter()
    case = params.case
    record = base_record(params)
    try:
        program = load_case_program(case, run=False)
        if params.bound == "auto":
            result = solve(program, bound="auto", min_bound=0,
                           max_bound=max(100, case.bound or 0), backend=params.backend,
                           timeout=params.timeout)
        else:
            K = case.bound if params.bound == "task" else int(params.bound)
            result = solve(program, bound=K, backend=params.backend, timeout=params.timeout)
        record.update(status=result.status, K=result.bound, reason=result.reason)
        if result.trace is not None:
            record["trace_digest"] = _digest(result.trace)
        timings = {k: round(v, 6) for k, v in result.timings.items()}
    except CosmopError as e:
        record.update(status="error", K=None)
        record["error"] = {"type": type(e).__name__, "exit_code": e.exit_code, "message": str(e)}
        timings = {}
    except Exception as e:  # noqa: BLE001 - recorded; the sweep goes on
        record.update(status="error", K=None)
        record["error"] = {"type": type(e).__name__, "exit_code": 4, "message": str(e)}
        timings = {}
    timings["wall_s"] = round(time.perf_counter() - start, 6)
    record["timings"] = timings
    record["worker"] = worker_name()
    return record


# ---------------------------------------------------------------------------------------------


def base_record(params: RunParams | SolveParams) -> dict[str, Any]:
    """The fields of a task's record that name the task (what a failed task's record has)."""
    if isinstance(params, RunParams):
        return {"kind": "run", "key": params.key, **describe_case(params.case),
                "humans": params.humans, "behaviour": params.behaviour,
                "limits": params.limits_name, "seed": params.seed, "max_time": params.max_time,
                "error": None}
    return {"kind": "solve", "key": params.key, **describe_case(params.case),
            "bound": params.bound, "backend": params.backend, "repeat": params.repeat,
            "error": None}


def failure_record(params: RunParams | SolveParams, error: BaseException) -> dict[str, Any]:
    """The record of a task that did not return (its worker died too often, or it raised)."""
    record = base_record(params)
    if isinstance(params, SolveParams):
        record.update(status="error", K=None)
    record["error"] = {"type": type(error).__name__, "exit_code": 4,
                       "message": str(error) or type(error).__name__}
    record["timings"] = {}
    record["worker"] = ""
    return record


def describe_case(case: SceneCase) -> dict[str, Any]:
    """What a record says about its scene."""
    out: dict[str, Any] = {"scene": case.name}
    if case.texts.rooms is not None:
        out.update(rooms=case.texts.rooms, size_m=case.texts.size_m)
    return out


def worker_name() -> str:
    """The address of the Dask worker running this task, or "local" outside a cluster."""
    if "distributed" in sys.modules:
        try:
            from distributed import get_worker

            return str(get_worker().address)
        except ValueError:
            pass
    return "local"


def _digest(value: Any) -> str:
    text = json.dumps(value, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]
