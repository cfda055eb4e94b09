"""The issue's campaign: the compiler's plans for the Clean Up example and a 9-room example,
executed among 0, 3 and 6 people with the compiler replanning (what `cosmopc run` does).

Each scene is solved once per module (with `RUN_CONSTS`, as `cosmopc run` solves) and its plan
shared by every seed; the runs go to two worker processes. Checked: no passive-safety violation
in any run, nothing touched while moving, the task completed in at least 95% of the runs, and
identical logs for identical seeds (a replanned run when there is one). Default: 5 seeds for 3
and 6 people (with nobody the seed plays no part: one run, and a second seed gives the same
log); `-m slow`: 100 seeds each, the soak run (20 seeds were a third of the default test run's
CPU time). The figures are printed (`-s` shows them).
"""

from __future__ import annotations

import hashlib
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import pytest

from cosmop_lang.compiler import load_program, resolve_bound, solve
from cosmop_lang.examples import write_rooms
from cosmop_lang.resources import data_dir
from cosmop_lang.run import RUN_CONSTS, CompilerReplanner
from cosmop_lang.runtime import RunResult, run_plan
from cosmop_lang.scene.load import load_scene
from cosmop_lang.scene.model import Scene
from cosmop_lang.source import Source

SEEDS = 5
SLOW_SEEDS = 100
MIN_COMPLETION = 0.95


@dataclass(frozen=True)
class Case:
    """One scene, its task and the plan solved for it once."""

    name: str
    spec: Source
    scene: Scene
    consts: dict[str, Fraction]
    bound: int
    steps: tuple[dict, ...]

    def run(self, humans: int, seed: int) -> tuple[RunResult, CompilerReplanner]:
        replanner = CompilerReplanner(self.spec, self.scene, self.consts, self.bound, None, None)
        # reactive people, the default (they give way to the robot at doors: see social.py)
        result = run_plan(self.scene, [dict(s) for s in self.steps], humans=humans, seed=seed,
                          replan=replanner)
        return result, replanner


def solved_case(name: str, folder: Path) -> Case:
    """Solve `folder`'s task.cltl in its scene.toml as `cosmopc run` does."""
    spec = Source.from_file(folder / "task.cltl")
    scene = load_scene(folder / "scene.toml")
    consts = dict(RUN_CONSTS)
    program = load_program(spec, scene, consts)
    bound = resolve_bound(program, None)
    outcome = solve(program, bound)
    assert outcome.status == "sat", outcome.reason
    steps = tuple(outcome.plan or [])
    return Case(name, spec, scene, consts, bound, steps)


@pytest.fixture(scope="module")
def cases(tmp_path_factory) -> dict[str, Case]:
    rooms = tmp_path_factory.mktemp("rooms9")
    write_rooms(9, 32.0, rooms)
    return {"cleanup": solved_case("cleanup", data_dir("examples") / "cleanup"),
            "rooms9": solved_case("rooms9", rooms)}


# -- the campaign, on two cores ------------------------------------------------------------------

@dataclass(frozen=True)
class Verdict:
    """What a worker sends back about one run (the log stays there; its digest comes back)."""

    seed: int
    completed: bool
    violations: tuple[str, ...]
    replans: int
    min_distance_moving: float
    message: str
    cpu_s: float
    digest: str


_CASE: Case | None = None


def _init_worker(case: Case) -> None:
    global _CASE
    _CASE = case


def _run_one(humans: int, seed: int) -> Verdict:
    assert _CASE is not None
    start = time.process_time()
    result, _ = _CASE.run(humans, seed)
    return Verdict(seed, result.completed, tuple(str(v) for v in result.violations),
                   len(result.replans), result.min_distance_moving, result.message,
                   time.process_time() - start, digest(result))


def digest(result: RunResult) -> str:
    return hashlib.sha256(result.to_json().encode("utf-8")).hexdigest()


def campaign(case: Case, humans: int, seeds: range) -> list[Verdict]:
    workers = min(2, os.cpu_count() or 1)
    with ProcessPoolExecutor(workers, initializer=_init_worker, initargs=(case,)) as pool:
        return list(pool.map(_run_one, [humans] * len(seeds), seeds))


def check_campaign(case: Case, humans: int, verdicts: list[Verdict], wall_s: float) -> None:
    done = sum(v.completed for v in verdicts)
    replans = sum(v.replans for v in verdicts)
    cpu = [v.cpu_s for v in verdicts]
    print(f"\n{case.name}, {humans} people: {len(verdicts)} runs, {done} completed, "
          f"{sum(len(v.violations) for v in verdicts)} violations, {replans} replans in "
          f"{sum(v.replans > 0 for v in verdicts)} runs; CPU per run {sum(cpu) / len(cpu):.1f} s "
          f"mean, {max(cpu):.1f} s max; {wall_s:.0f} s wall")
    unsafe = [(v.seed, v.violations[:2]) for v in verdicts if v.violations]
    assert not unsafe, unsafe
    touching = [(v.seed, v.min_distance_moving) for v in verdicts if v.min_distance_moving <= 0]
    assert not touching, touching
    failures = [(v.seed, v.message) for v in verdicts if not v.completed]
    assert done >= MIN_COMPLETION * len(verdicts), failures


@pytest.mark.parametrize("name", ["cleanup", "rooms9"])
def test_alone_the_plan_completes_safely_whatever_the_seed(cases, name):
    case = cases[name]
    result, replanner = case.run(0, 0)
    assert result.completed, result.message
    assert result.violations == [] and result.replans == [] and replanner.log == []
    assert result.steps_done == len(case.steps)
    other, _ = case.run(0, 7)
    other.seed = result.seed
    assert other.to_json() == result.to_json()


def _campaign_test(cases, name: str, humans: int, seeds: int) -> list[Verdict]:
    case = cases[name]
    start = time.perf_counter()
    verdicts = campaign(case, humans, range(seeds))
    check_campaign(case, humans, verdicts, time.perf_counter() - start)
    return verdicts


@pytest.mark.parametrize("humans", [3, 6])
@pytest.mark.parametrize("name", ["cleanup", "rooms9"])
def test_among_people_no_violation_and_the_task_completes(cases, name, humans):
    verdicts = _campaign_test(cases, name, humans, SEEDS)
    if humans == 6:  # identical seeds, identical logs: a replanned run (the cheapest) again
        again = min(verdicts, key=lambda v: (v.replans == 0, v.cpu_s, v.seed))
        result, _ = cases[name].run(humans, again.seed)
        assert digest(result) == again.digest, again.seed


@pytest.mark.slow
@pytest.mark.parametrize("humans", [3, 6])
@pytest.mark.parametrize("name", ["cleanup", "rooms9"])
def test_among_people_over_a_hundred_seeds(cases, name, humans):
    _campaign_test(cases, name, humans, SLOW_SEEDS)
