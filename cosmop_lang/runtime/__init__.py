"""The runtime (local layer): execute a plan on a simulated robot among people, passively safe.

Pipeline position: plan (from `cosmop_lang.model`) -> `run_plan` -> `RunResult` (log, safety
violations, replans). See docs/runtime.md for the model, the safety condition and the controllers.
"""

from .animate import animate_run
from .api import load_plan, parse_plan, retry_replanner, run_plan
from .dwa import DWAConfig
from .log import RunResult
from .people import PersonSpec, generate_people
from .plan import Plan, PlanStep
from .robot import RobotLimits, parse_limit_args, resolve_limits
from .supervisor import NoPlan, SupervisorConfig

__all__ = [
    "DWAConfig",
    "NoPlan",
    "PersonSpec",
    "Plan",
    "PlanStep",
    "RobotLimits",
    "RunResult",
    "SupervisorConfig",
    "animate_run",
    "generate_people",
    "load_plan",
    "parse_limit_args",
    "parse_plan",
    "resolve_limits",
    "retry_replanner",
    "run_plan",
]
