"""Exact numbers from text within a size limit: spec literals, `--const` values, plan fields.

`Fraction("1e99999999")` builds 10**99999999 (minutes of work), and Python refuses int/str
conversions past 4300 digits; text here is sized up before any big number is built, and
`MAX_DIGITS` bounds every exact number a spec can hold (literals and folded constants).
"""

from __future__ import annotations

import contextlib
import math
import re
import sys
from collections.abc import Iterator
from fractions import Fraction

#: the most decimal digits of an exact number's numerator or denominator
MAX_DIGITS = 100_000
#: the same in bits (a little more than MAX_DIGITS digits)
MAX_BITS = math.ceil(MAX_DIGITS * math.log2(10))
#: what the CLI lets Python convert between int and text: numbers in an encoding are products
#: of those a spec holds; converting this many digits takes about a second
INT_TEXT_DIGITS = 4 * MAX_DIGITS

_DECIMAL = re.compile(r"([+-]?)(\d*)(?:\.(\d*))?(?:[eE]([+-]?\d+))?")
_RATIO = re.compile(r"([+-]?\d+)/(\d+)")
#: digits converted in one go: below Python's default limit of 4300
_CHUNK = 4000


class NumberTooLarge(ValueError):
    """A number whose exact value has more than `MAX_DIGITS` digits."""


def too_large(value: Fraction) -> bool:
    """True if the numerator or the denominator has more than about `MAX_DIGITS` digits."""
    return max(value.numerator.bit_length(), value.denominator.bit_length()) > MAX_BITS


def parse_exact(text: str) -> Fraction:
    """The exact value of `12`, `-2.5`, `.5`, `1e3`, `2.5E-3` or `1/3` (spaces around allowed).

    Raises `ValueError` for anything else, and `NumberTooLarge` for a value past `MAX_DIGITS`
    digits, before building it.
    """
    text = text.strip()
    ratio = _RATIO.fullmatch(text)
    if ratio:
        numerator, denominator = (_whole(t) for t in ratio.groups())
        if denominator == 0:
            raise ValueError(f"division by zero in {text!r}")
        return Fraction(numerator, denominator)
    match = _DECIMAL.fullmatch(text)
    if not match or not (match[2] or match[3]):
        raise ValueError(f"not a number: {text!r}")
    sign, whole, fraction, exponent = match[1], match[2], match[3] or "", match[4] or "0"
    mantissa = (whole + fraction).lstrip("0")
    if not mantissa:
        return Fraction(0)
    if len(exponent.lstrip("+-").lstrip("0")) > 9:
        raise NumberTooLarge(f"the exponent of {_shorten(text)} is out of range")
    scale = int(exponent) - len(fraction)
    if len(mantissa) + max(scale, 0) > MAX_DIGITS or 1 - scale > MAX_DIGITS:
        raise NumberTooLarge(f"{_shorten(text)} has more than {MAX_DIGITS} digits")
    value = Fraction(_whole(mantissa)) * Fraction(10) ** scale
    return -value if sign == "-" else value


def _whole(digits: str) -> int:
    """A whole number from its decimal digits, whatever Python's int/str limit is."""
    sign = -1 if digits.startswith("-") else 1
    digits = digits.lstrip("+-").lstrip("0") or "0"
    if len(digits) > MAX_DIGITS:
        raise NumberTooLarge(f"a number of {len(digits)} digits has more than {MAX_DIGITS}")
    return sign * _digits_value(digits)


def _digits_value(digits: str) -> int:
    if len(digits) <= _CHUNK:
        return int(digits)
    low = len(digits) // 2
    return _digits_value(digits[:-low]) * 10**low + _digits_value(digits[-low:])


def _shorten(text: str) -> str:
    return text if len(text) <= 40 else f"{text[:20]}...{text[-12:]}"


@contextlib.contextmanager
def long_int_text() -> Iterator[None]:
    """Within: Python converts ints of up to `INT_TEXT_DIGITS` digits to and from text (the
    CLI's choice for a command: an exact number a spec holds may be longer than Python's
    default 4300). The limit is the interpreter's, so it is put back on the way out."""
    previous = sys.get_int_max_str_digits()
    if previous != 0 and previous < INT_TEXT_DIGITS:
        sys.set_int_max_str_digits(INT_TEXT_DIGITS)
    try:
        yield
    finally:
        sys.set_int_max_str_digits(previous)
