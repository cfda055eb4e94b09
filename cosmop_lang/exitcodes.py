"""The one exit-code table shared by every `cosmopc` command.

0  sat / success
1  unsat: no trace or plan within the bound
2  usage or input error
3  unknown, timeout or resource limit
4  internal error or certification failure
5  `run` did not complete or recorded a safety violation
"""

SUCCESS = 0
UNSAT = 1
INPUT_ERROR = 2
UNKNOWN = 3
INTERNAL = 4
RUN_FAILED = 5

#: a solve's (or a check's) answer -> its code; "the answer is no" is 1 for every command
_FOR_STATUS = {"sat": SUCCESS, "unsat": UNSAT, "unknown": UNKNOWN}


def for_status(status: str) -> int:
    """The exit code of an answer: the one place where a solver status becomes a code."""
    return _FOR_STATUS.get(status, INTERNAL)
