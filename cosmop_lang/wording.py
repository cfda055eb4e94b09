"""Small helpers for the words of messages: `counted(1, "constraint")` is "1 constraint"."""

from __future__ import annotations


def counted(n: int, noun: str, plural: str | None = None) -> str:
    """`n` and the noun, singular for exactly one: "1 step", "0 steps", "3 people"."""
    return f"{n} {noun if n == 1 else (plural or noun + 's')}"
