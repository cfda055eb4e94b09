"""Spellings users bring from other tools (Spot, NuSMV, BLACK, C) and the hint naming ours.

`&&` or `[]` fail to parse (syntax/messages.py locates them); `Always(p)` parses as a call, so
the check of names asks `foreign_word_hint` too.
"""

from __future__ import annotations

#: operator symbols of other tools and ours
SYMBOLS = {
    "&&": "write `&` (or `and`) for a conjunction",
    "||": "write `|` (or `or`) for a disjunction",
    "=>": "write `->` (or `implies`) for an implication",
    "<=>": "write `<->` (or `iff`) for an equivalence",
    "[]": "write `G` (or `always`) for 'always'",
    "<>": "write `F` (or `eventually`) for 'eventually'",
    "~": "write `!` (or `not`) for a negation",
}
#: `<>` between two terms: not equal (Pascal, SQL)
NOT_EQUAL = "write `!=` for 'not equal'"
#: operator words of other tools and ours
WORDS = {
    "Always": "write `G` (or `always`) for 'always'",
    "Globally": "write `G` (or `always`) for 'always'",
    "Eventually": "write `F` (or `eventually`) for 'eventually'",
    "Until": "write `U` (or `until`) for 'until'",
    "untill": "write `U` (or `until`) for 'until'",
}


def foreign_word_hint(word: str) -> str | None:
    """The hint for an operator word of another tool (`Always`, `Until`...), else None."""
    return WORDS.get(word)
