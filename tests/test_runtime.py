"""The runtime end to end: the hand-made Clean Up plan, with and without people.

The default run uses 5 seeds for 3 and 6 people (the issue's 20-seed campaign, on the
compiler's plans with the compiler replanning, is tests/test_runtime_campaign.py); `-m slow`
runs 100 seeds each.
"""

from __future__ import annotations

import json
import math
import os
from concurrent.futures import ProcessPoolExecutor

import pytest

from cosmop_lang.runtime.api import retry_replanner, run_plan
from cosmop_lang.runtime.demo import clean_up_plan, clean_up_scene

SCENE = clean_up_scene()
STEPS = clean_up_plan()


@pytest.fixture(scope="module")
def alone():
    return run_plan(SCENE, STEPS)


def test_alone_the_plan_completes_safely_and_precisely(alone):
    assert alone.completed, alone.message
    assert alone.steps_done == len(STEPS) == 13
    assert alone.violations == []
    assert alone.replans == []
    assert alone.min_distance > 0
    for s in alone.steps:
        assert s.status == "done"
        assert s.error_mm <= 15.0 and s.error_deg <= 2.0, s


def test_alone_the_objects_end_where_the_plan_puts_them(alone):
    final = {name: (x, y, carried) for name, x, y, carried in alone.log[-1].objects}
    planned = STEPS[-1].objects
    for name, o in planned.items():
        x, y, carried = final[name]
        assert not carried and not o.carried
        assert math.hypot(x - o.x, y - o.y) <= 15.0, (name, x, y, o)


def test_without_people_the_seed_does_not_matter(alone):
    other = run_plan(SCENE, STEPS, seed=7)
    other.seed = alone.seed
    assert other.to_json() == alone.to_json()


def test_the_log_is_json_with_every_cycle(alone):
    data = json.loads(alone.to_json())
    assert data["completed"] is True and data["steps_done"] == 13
    cycle = data["log"][10]
    assert set(cycle) >= {"t", "pose", "v", "omega", "people", "objects", "step"}
    assert len(data["log"]) == len(alone.log) >= alone.sim_time / 0.1 - 1


def _run(humans: int, seed: int):
    # the default limit, 20 x the plan's nominal duration
    result = run_plan(SCENE, STEPS, humans=humans, seed=seed, replan=retry_replanner)
    result.log = []  # the per-cycle log stays in the worker: only the verdicts are needed
    return result


def _runs(humans: int, seeds: range):
    """One run per seed, on up to two cores."""
    workers = min(2, os.cpu_count() or 1)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(_run, [humans] * len(seeds), seeds))


def _check_campaign(results, min_rate: float) -> None:
    unsafe = [(r.seed, r.violations[:2]) for r in results if r.violations]
    assert not unsafe, unsafe
    done = sum(r.completed for r in results)
    failures = [(r.seed, r.message) for r in results if not r.completed]
    assert done >= min_rate * len(results), failures
    for r in results:
        assert r.min_distance_moving > 0  # never touching anything while moving


@pytest.mark.parametrize("humans", [3, 6])
def test_with_people_no_violation_and_completion(humans):
    _check_campaign(_runs(humans, range(5)), 1.0)


@pytest.mark.slow
@pytest.mark.parametrize("humans", [3, 6])
def test_with_people_over_a_hundred_seeds(humans):
    _check_campaign(_runs(humans, range(100)), 0.95)


def test_identical_seeds_give_identical_logs():
    a = run_plan(SCENE, STEPS[:5], humans=6, seed=11)
    b = run_plan(SCENE, STEPS[:5], humans=6, seed=11)
    c = run_plan(SCENE, STEPS[:5], humans=6, seed=12)
    assert a.to_json() == b.to_json()
    assert a.to_json() != c.to_json()
