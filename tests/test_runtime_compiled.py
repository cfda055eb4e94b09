"""The runtime on plans the compiler makes: the shipped Clean Up example, solved and executed."""

from __future__ import annotations

from fractions import Fraction

import pytest

from cosmop_lang.compiler import load_program, solve
from cosmop_lang.model.planfile import plan_document
from cosmop_lang.resources import data_dir
from cosmop_lang.runtime import parse_plan, retry_replanner, run_plan
from cosmop_lang.runtime.feasibility import flush_legs
from cosmop_lang.scene.load import load_scene

EXAMPLE = data_dir("examples") / "cleanup"


@pytest.fixture(scope="module", params=[0, 40, 100],
                ids=["clearance=0", "clearance=40", "clearance=100 (cosmopc run)"])
def compiled(request):
    """(scene, plan) for the Clean Up task solved with the library's `clearance` constant."""
    scene = load_scene(EXAMPLE / "scene.toml")
    program = load_program(EXAMPLE / "task.cltl", scene, {"clearance": Fraction(request.param)})
    outcome = solve(program)
    assert outcome.status == "sat", outcome.reason
    document = plan_document(program, outcome.states, outcome.plan)
    return scene, parse_plan(document, scene)


def test_the_compiled_plan_runs_safely_and_completes_unless_a_leg_is_flush(compiled):
    """Safe always. Complete, unless a Go To leg of the plan slides along an object at zero
    clearance (the global layer allows it; passive safety cannot move while touching): then the
    run stops at such a leg and says why."""
    scene, plan = compiled
    result = run_plan(scene, plan.steps, initial=plan)
    assert result.violations == []
    flush = {
        f.step for f in flush_legs(scene, plan.steps, plan.initial_pose, dict(plan.initial_objects))
    }
    if result.completed:
        assert result.steps_done == len(plan.steps) == 24
        assert all(s.error_mm <= 15.0 for s in result.steps)
    else:
        failed = result.steps[-1]
        assert failed.step in flush and "flush along" in failed.reason, (failed, flush)


@pytest.mark.slow
def test_the_compiled_plan_runs_safely_among_people(compiled):
    """Safe always; complete when no leg is flush (tight legs are fragile: a person's detour
    can leave the robot where the leg cannot be driven any more)."""
    scene, plan = compiled
    flush = flush_legs(scene, plan.steps, plan.initial_pose, dict(plan.initial_objects))
    for seed in range(2):
        result = run_plan(
            scene, plan.steps, initial=plan, humans=3, seed=seed, replan=retry_replanner
        )
        assert result.violations == []
        assert result.completed or flush, result.message
