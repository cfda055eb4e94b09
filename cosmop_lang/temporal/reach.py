"""Step invariants: the states each instant can reach, over-approximated as a union of boxes.

A trace's state k+1 satisfies the step constraints (primitives, frames) at step k, and state 0
the initial constraints. Forward interval propagation of those constraints from the initial
state gives, for each instant k, a finite set of boxes (an interval per state variable) that
holds every state any trace can be in at k. The compiler adds "state k lies in one of these
boxes" to the problem. Being implied by the constraints it changes no answer and no model, but
the solver no longer has to discover it: atoms no reachable state satisfies are settled before
search (81 rooms, K = 50: about 3x faster with yices), and a bound too short to reach the goal
is unsat by propagation alone (--bound auto proves it per K).

Only what is sound is used: constraints that are not state formulas (init) or not step-local
(steps) are left out, which only enlarges the boxes. Propagation through a disjunction takes
the hull of its branches; a disequality and an `ite` inside a sum constrain nothing. The
transition is split per value of the implicit `action`, so each box has one successor box per
primitive instance. Boxes inside others are dropped; past `MAX_BOXES` an instant's boxes are
merged into their hull.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from ..ir.nodes import BINARY_TEMPORAL, INTERVAL_TEMPORAL, UNARY_TEMPORAL, walk_postorder
from ..ir.types import BOOL
from ..smt.terms import Term, num_text

if TYPE_CHECKING:
    from ..ir.constraints import Constraint
    from .lower import Lowering
    from .templates import Templates

#: an instant with more boxes than this keeps only their hull
MAX_BOXES = 400
#: instants beyond which boxes are not computed (later instants get no invariant)
MAX_INSTANTS = 500
#: the budget, in propagated comparisons per window term and instant: the boxes cost at most a
#: few times what lowering the problem costs, and no further instant starts past it
WORK_PER_TERM = 3
#: passes of propagation over a conjunction
_PASSES = 2

Bound = Any  # int | Fraction | None (None: unbounded on that side)
Box = tuple[tuple[Bound, Bound], ...]


@dataclass
class Reach:
    """Per-instant boxes over `names` (symbol bases such as `x`, `carried.b1`, `action`)."""

    names: list[str]
    sorts: list[str]
    #: each variable's domain (bool 0..1, enum indices, else unbounded), as in the boxes
    domains: list[tuple[Bound, Bound]]
    boxes: list[list[Box]]  # boxes[k]: instant k
    #: whether the last entry holds for every later instant too (a fixpoint, or no state)
    complete: bool = True
    #: the SMT-LIB text of each instant's invariant (None: no information)
    texts: dict[int, str | None] = field(default_factory=dict)

    def at(self, k: int) -> list[Box] | None:
        """The boxes of instant k; None when they were not computed (no information)."""
        if k < len(self.boxes):
            return self.boxes[k]
        return self.boxes[-1] if self.complete else None


class _Window:
    """The step-local constraints on a two-state window, split by the action they are guarded by."""

    def __init__(self, constraints: Sequence[Constraint], lowering: Lowering,
                 templates: Templates) -> None:
        self.window = window = templates.window(lowering)
        self.builder = window.b
        table = lowering.table
        self.names: list[str] = []
        self.sorts: list[str] = []
        self.domain: list[tuple[Bound, Bound]] = []
        for info in table.vars.values():
            sort = lowering.sort_of(info.type)
            dom: tuple[Bound, Bound] = (None, None)
            if info.type == BOOL:
                dom = (0, 1)
            elif info.type.enum_name is not None:
                dom = (0, len(table.enums[info.type.enum_name].members) - 1)
            for index in info.instances():
                base = info.name if not index else info.name + "." + ".".join(index)
                self.names.append(base)
                self.sorts.append(sort)
                self.domain.append(dom)
        n = len(self.names)
        self.n = n
        self.slot = {f"{b}@0": i for i, b in enumerate(self.names)}
        self.slot.update({f"{b}@1": n + i for i, b in enumerate(self.names)})
        self.is_int = [s != "Real" for s in self.sorts] * 2
        self.action = self.slot.get("action@0")
        #: per possible action, the box its constraints require of the current state
        self.pre: list[tuple[int, list[tuple[int, Bound, Bound]]]] | None = None
        #: per comparison term (by id): its (slot, coefficient) pairs, None with an ite
        self.slots: dict[int, list[tuple[int, Any]] | None] = {}
        #: per (comparison, polarity) on one symbol: its slot and the interval it allows
        self.units: dict[tuple[int, bool], tuple[int, tuple[Bound, Bound] | None]] = {}
        #: comparisons propagated so far (the budget's unit)
        self.work = 0
        self.init: list[Term] = []
        self.common: list[Term] = []
        self.guarded: dict[int, list[Term]] = {}
        for c in constraints:
            if c.instants == "initial":
                if _is_state_formula(c.formula):
                    self.init.append(self.window.at(c.formula)[0])
            elif templates.is_local(c.formula):
                term = self.window.at(c.formula)[0]
                value, rest = self._guard(term)
                if value is None:
                    self.common.extend(_conjuncts(term))
                else:
                    self.guarded.setdefault(value, []).extend(_conjuncts(rest))
        # atoms first: the disjunctions after them then branch from a tighter box
        self.common.sort(key=_is_compound)
        for terms in self.guarded.values():
            terms.sort(key=_is_compound)

    def _guard(self, t: Term) -> tuple[int | None, Term]:
        """`(or (not (= action@0 j)) rest...)` -> (j, rest)."""
        if self.action is None or t.op != "or":
            return None, t
        for i, c in enumerate(t.args):
            if c.op == "not" and c.args[0].op == "cmp":
                rel, k, atoms, _ = c.args[0].args
                if (rel == "=" and len(atoms) == 1 and atoms[0][1] == 1
                        and atoms[0][0].op == "avar" and atoms[0][0].args[0] == "action@0"):
                    rest = [a for j, a in enumerate(t.args) if j != i]
                    return int(-k), self.builder.or_(rest)
        return None, t


def _conjuncts(t: Term) -> list[Term]:
    out, stack = [], [t]
    while stack:
        x = stack.pop()
        if x.op == "and":
            stack.extend(reversed(x.args))
        else:
            out.append(x)
    return out


def _is_compound(t: Term) -> bool:
    return t.op in ("and", "or", "iff") or (t.op == "not" and t.args[0].op in ("and", "or", "iff"))


def _is_state_formula(formula) -> bool:
    for n in walk_postorder(formula):
        if n.op in UNARY_TEMPORAL or n.op in BINARY_TEMPORAL or n.op in INTERVAL_TEMPORAL \
                or n.op in ("shift", "last0", "lastf"):
            return False
    return True


def reachable(constraints: Sequence[Constraint], lowering: Lowering, K: int) -> Reach | None:
    """The boxes of instants 0..K (None when there are no step constraints)."""
    from .templates import templates_of

    w = _Window(constraints, lowering, templates_of(lowering.b))
    if not w.common and not w.guarded:
        return None
    n = w.n
    start = list(w.domain) + list(w.domain)
    box = _propagate_all(w, w.init, start)
    if box is None:
        return Reach(w.names, w.sorts, w.domain, [[]])
    first: Box = tuple(box[:n])
    levels: list[list[Box]] = [[first]]
    cache: dict[Box, list[Box]] = {}
    actions = sorted(w.guarded) if w.action is not None else [None]
    if w.action is not None:
        lo, hi = w.domain[w.action]
        actions = list(range(lo, hi + 1))
    complete = False
    budget = WORK_PER_TERM * max(K, 1) * max(len(w.builder), 100)
    for _k in range(min(K, MAX_INSTANTS)):
        nxt: dict[Box, None] = {}
        for b in levels[-1]:
            succ = cache.get(b)
            if succ is None:
                succ = _successors(w, b, actions)
                cache[b] = succ
            for s in succ:
                nxt[s] = None
        boxes = _prune(list(nxt), w)
        if boxes == levels[-1]:
            complete = True  # a fixpoint: every later instant has the same boxes
            break
        levels.append(boxes)
        if not boxes:
            complete = True
            break
        if w.work > budget:
            break
    return Reach(w.names, w.sorts, w.domain, levels, complete)


def _successors(w: _Window, box: Box, actions: list[int | None]) -> list[Box]:
    n = w.n
    out: list[Box] = []
    for a in _possible(w, box, actions):
        cur = list(box) + list(w.domain)
        terms = w.common
        if a is not None:
            cur[w.action] = (a, a)
            terms = w.common + w.guarded.get(a, [])
        res = _propagate_all(w, terms, cur)
        if res is not None:
            out.append(tuple(res[n:]))
    return out


def _possible(w: _Window, box: Box, actions: list[int | None]) -> list[int | None]:
    """The actions whose precondition box (what their constraints alone require of the current
    state) meets `box`; the others cannot be taken from any state in it."""
    if w.action is None:
        return actions
    if w.pre is None:
        w.pre = []
        for a in actions:
            cur = list(w.domain) + list(w.domain)
            cur[w.action] = (a, a)
            res = _propagate_all(w, w.common + w.guarded.get(a, []), cur)
            if res is not None:
                # only the bounded sides filter
                sides = [(i, lo, hi) for i, (lo, hi) in enumerate(res[:w.n])
                         if (lo, hi) != w.domain[i]]
                w.pre.append((a, sides))
    out = []
    for a, sides in w.pre:
        for i, plo, phi in sides:
            lo, hi = box[i]
            if (plo is not None and hi is not None and plo > hi) or (
                    phi is not None and lo is not None and phi < lo):
                break
        else:
            out.append(a)
    return out


def _prune(boxes: list[Box], w: _Window) -> list[Box]:
    """Drop boxes inside others; merge into the hull past MAX_BOXES."""
    if len(boxes) <= 1:
        return boxes
    # larger boxes first (a box can only be inside one at least as large)
    order = sorted(range(len(boxes)), key=lambda i: _size(boxes[i]), reverse=True)
    keep: list[int] = []
    # kept boxes grouped by their first interval, then by their second: a box can only be
    # inside a box of a group whose intervals hold its own
    groups: dict[tuple[Bound, Bound], dict[Any, list[Box]]] = {}
    two = w.n > 1
    for i in order:
        b = boxes[i]
        lo, hi = b[0]
        lo2, hi2 = b[1] if two else (None, None)
        found = False
        for (glo, ghi), inner in groups.items():
            if not ((glo is None or (lo is not None and glo <= lo))
                    and (ghi is None or (hi is not None and hi <= ghi))):
                continue
            for key, members in inner.items():
                if two:
                    klo, khi = key
                    if not ((klo is None or (lo2 is not None and klo <= lo2))
                            and (khi is None or (hi2 is not None and hi2 <= khi))):
                        continue
                if any(_inside(b, m) for m in members):
                    found = True
                    break
            if found:
                break
        if not found:
            keep.append(i)
            groups.setdefault(b[0], {}).setdefault(b[1] if two else None, []).append(b)
    keep.sort()
    out = [boxes[i] for i in keep]
    if len(out) > MAX_BOXES:
        return [_hull(out)]
    return out


def _size(box: Box) -> tuple[int, float]:
    """(unbounded sides, sum of widths): an order in which a box never precedes one holding it."""
    unbounded = 0
    width = 0.0
    for lo, hi in box:
        if lo is None or hi is None:
            unbounded += (lo is None) + (hi is None)
        else:
            width += float(hi - lo)
    return unbounded, width


def _inside(a: Box, b: Box) -> bool:
    for (alo, ahi), (blo, bhi) in zip(a, b):
        if blo is not None and (alo is None or alo < blo):
            return False
        if bhi is not None and (ahi is None or ahi > bhi):
            return False
    return True


def _hull(boxes: list[Box]) -> Box:
    out = []
    for i in range(len(boxes[0])):
        los = [b[i][0] for b in boxes]
        his = [b[i][1] for b in boxes]
        out.append((None if any(v is None for v in los) else min(los),
                    None if any(v is None for v in his) else max(his)))
    return tuple(out)


# ---- interval propagation ----
def _propagate_all(w: _Window, terms: list[Term], box: list) -> list | None:
    for _ in range(_PASSES):
        before = box
        for t in terms:
            box = _prop(w, t, True, box)
            if box is None:
                return None
        if box is before or box == before:
            break
    return box


def _prop(w: _Window, t: Term, pos: bool, box: list) -> list | None:
    """Tighten `box` so that it still holds every point where t (pos) or not t (not pos) holds;
    None if there is none. `box` is not modified (a new list is returned when it changes)."""
    op = t.op
    if op == "cmp":  # the most frequent case first
        unit = w.units.get((t.id, pos))
        if unit is not None:
            # a bound on one symbol: meet with the interval it allows (computed once)
            i, iv = unit
            w.work += 1
            return None if iv is None else _meet(box, i, iv, w.is_int[i])
        return _prop_cmp(w, t, pos, box)
    if op == "and" and pos or op == "or" and not pos:
        for c in t.args:
            box = _prop(w, c, pos, box)
            if box is None:
                return None
        return box
    if op == "true":
        return box if pos else None
    if op == "false":
        return None if pos else box
    if op == "not":
        return _prop(w, t.args[0], not pos, box)
    if op == "bvar":
        i = w.slot.get(t.args[0])
        if i is None:
            return box
        return _meet(box, i, (1, 1) if pos else (0, 0), True)
    if op == "or" or op == "and":
        if any(_entailed(w, c, pos, box) for c in t.args):
            return box
        results = [r for c in t.args if (r := _prop(w, c, pos, box)) is not None]
        if not results:
            return None
        if len(results) == 1:
            return results[0]
        return _join(results)
    if op == "iff":
        a, b = t.args
        if pos:
            branches = [(a, True, b, True), (a, False, b, False)]
        else:
            branches = [(a, True, b, False), (a, False, b, True)]
        results = []
        for x, px, y, py in branches:
            r = _prop(w, x, px, box)
            if r is not None:
                r = _prop(w, y, py, r)
            if r is not None:
                results.append(r)
        if not results:
            return None
        return results[0] if len(results) == 1 else _join(results)
    return box  # call and anything else: no information


def _entailed(w: _Window, t: Term, pos: bool, box: list) -> bool:
    """Whether t (pos) or not t holds everywhere in box (checked for atoms only)."""
    if t.op == "not":
        return _entailed(w, t.args[0], not pos, box)
    if t.op == "true":
        return pos
    if t.op == "false":
        return not pos
    if t.op == "bvar":
        i = w.slot.get(t.args[0])
        if i is None:
            return False
        return box[i] == ((1, 1) if pos else (0, 0))
    if t.op == "cmp":
        rel, k, atoms, _ = t.args
        lo, hi = _sum_range(w, atoms, box)
        rhs = -k
        if rel == "<=":
            return (hi is not None and hi <= rhs) if pos else (lo is not None and lo > rhs)
        if rel == "<":
            return (hi is not None and hi < rhs) if pos else (lo is not None and lo >= rhs)
        if pos:
            return lo is not None and lo == rhs and hi == rhs
        return (lo is not None and lo > rhs) or (hi is not None and hi < rhs)
    return False


def _sum_range(w: _Window, atoms, box: list) -> tuple[Bound, Bound]:
    lo: Bound = 0
    hi: Bound = 0
    for a, c in atoms:
        i = w.slot.get(a.args[0]) if a.op == "avar" else None
        if i is None:
            return None, None
        vlo, vhi = box[i]
        if c > 0:
            lo = None if lo is None or vlo is None else lo + c * vlo
            hi = None if hi is None or vhi is None else hi + c * vhi
        else:
            lo = None if lo is None or vhi is None else lo + c * vhi
            hi = None if hi is None or vlo is None else hi + c * vlo
    return lo, hi


def _prop_cmp(w: _Window, t: Term, pos: bool, box: list) -> list | None:
    unit = w.units.get((t.id, pos))
    if unit is not None:
        # a bound on one symbol: meet with the interval it allows (computed once)
        i, iv = unit
        w.work += 1
        return None if iv is None else _meet(box, i, iv, w.is_int[i])
    rel, k, atoms, real = t.args
    rhs = -k
    # the relation as lower <= sum <= upper
    lower: Bound = None
    upper: Bound = None
    if rel == "<=":
        if pos:
            upper = rhs
        else:
            lower = rhs if real else rhs + 1
    elif rel == "<":
        if pos:
            upper = rhs
        else:
            lower = rhs
    else:  # =
        if pos:
            lower = upper = rhs
        else:
            lo, hi = _sum_range(w, atoms, box)
            if lo is not None and lo == rhs and hi == rhs:
                return None
            return box
    w.work += 1
    slots = w.slots.get(t.id, False)
    if slots is False:
        slots = []
        for a, c in atoms:
            i = w.slot.get(a.args[0]) if a.op == "avar" else None
            if i is None:
                # an ite (or a symbol outside the window) in the sum: no information
                slots = None
                break
            slots.append((i, c))
        w.slots[t.id] = slots
    if slots is None:
        return box
    if len(slots) == 1:
        i, c = slots[0]
        lo_q = None if lower is None else _quotient(lower, c)
        hi_q = None if upper is None else _quotient(upper, c)
        iv = (lo_q, hi_q) if c > 0 else (hi_q, lo_q)
        # the interval in the variable's own terms (rounded inward for an integer)
        whole = _meet([(None, None)], 0, iv, w.is_int[i])
        w.units[(t.id, pos)] = (i, None if whole is None else whole[0])
        return None if whole is None else _meet(box, i, whole[0], w.is_int[i])
    # each term's range, the finite part of the sum's bounds and how many terms are unbounded
    terms = []
    lo_fin: Bound = 0
    hi_fin: Bound = 0
    lo_inf = hi_inf = 0
    for i, c in slots:
        vlo, vhi = box[i]
        tlo, thi = (vlo, vhi) if c > 0 else (vhi, vlo)
        tlo = None if tlo is None else c * tlo
        thi = None if thi is None else c * thi
        terms.append((tlo, thi))
        if tlo is None:
            lo_inf += 1
        else:
            lo_fin += tlo
        if thi is None:
            hi_inf += 1
        else:
            hi_fin += thi
    if (upper is not None and lo_inf == 0 and lo_fin > upper) or (
            lower is not None and hi_inf == 0 and hi_fin < lower):
        return None
    for (i, c), (tlo, thi) in zip(slots, terms):
        # the rest of the sum, without this term
        if tlo is None:
            rest_lo = lo_fin if lo_inf == 1 else None
        else:
            rest_lo = lo_fin - tlo if lo_inf == 0 else None
        if thi is None:
            rest_hi = hi_fin if hi_inf == 1 else None
        else:
            rest_hi = hi_fin - thi if hi_inf == 0 else None
        new_lo: Bound = None
        new_hi: Bound = None
        if upper is not None and rest_lo is not None:
            q = _quotient(upper - rest_lo, c)
            if c > 0:
                new_hi = q
            else:
                new_lo = q
        if lower is not None and rest_hi is not None:
            q = _quotient(lower - rest_hi, c)
            if c > 0:
                new_lo = q if new_lo is None else max(new_lo, q)
            else:
                new_hi = q if new_hi is None else min(new_hi, q)
        if new_lo is None and new_hi is None:
            continue
        box = _meet(box, i, (new_lo, new_hi), w.is_int[i])
        if box is None:
            return None
    return box


def _quotient(a, c):
    """a / c exactly (an int when it divides)."""
    if type(a) is int and type(c) is int and a % c == 0:
        return a // c
    return Fraction(a) / c


def _meet(box: list, i: int, iv: tuple[Bound, Bound], is_int: bool) -> list | None:
    lo, hi = box[i]
    nlo, nhi = iv
    if is_int:
        if nlo is not None and type(nlo) is not int:
            nlo = math.ceil(nlo)
        if nhi is not None and type(nhi) is not int:
            nhi = math.floor(nhi)
    else:
        if nlo is not None and type(nlo) is not int:
            nlo = _norm(nlo)
        if nhi is not None and type(nhi) is not int:
            nhi = _norm(nhi)
    if nlo is not None and (lo is None or nlo > lo):
        lo = nlo
    if nhi is not None and (hi is None or nhi < hi):
        hi = nhi
    if lo is not None and hi is not None and lo > hi:
        return None
    if (lo, hi) == box[i]:
        return box
    out = list(box)
    out[i] = (lo, hi)
    return out


def _norm(x):
    x = Fraction(x)
    return int(x) if x.denominator == 1 else x


def _join(boxes: list[list]) -> list:
    out = list(boxes[0])
    for b in boxes[1:]:
        for i, (lo, hi) in enumerate(b):
            olo, ohi = out[i]
            if (olo, ohi) == (lo, hi):
                continue
            out[i] = (None if olo is None or lo is None else min(olo, lo),
                      None if ohi is None or hi is None else max(ohi, hi))
    return out


# ---- the constraints ----
#: the macro that holds the fixpoint's boxes, applied at each instant from the fixpoint on
FIXPOINT_MACRO = "_invfix"


def _fixpoint_start(reach: Reach, K: int) -> int | None:
    """The first instant whose invariant is the fixpoint macro's application (None: no macro,
    when the fixpoint holds at fewer than two instants of 0..K)."""
    first = len(reach.boxes) - 1
    if not reach.complete or not reach.boxes[-1] or K - first < 1:
        return None
    return first


def invariant_preamble(reach: Reach, K: int) -> str:
    """The `define-fun` the invariants of instants 0..K use (empty when they use none)."""
    if _fixpoint_start(reach, K) is None:
        return ""
    params = [f"p{i}" for i in range(len(reach.names))]
    body = _boxes_text(reach, reach.boxes[-1], params)
    decls = " ".join(f"({p} {sort})" for p, sort in zip(params, reach.sorts))
    return f"(define-fun {FIXPOINT_MACRO} ({decls}) Bool {body})\n"


def invariant_texts(reach: Reach, K: int) -> list[str]:
    """For each instant 0..K with boxes, "its state lies in one of them" as an SMT-LIB Bool
    expression (`false` for an instant no state reaches; nothing after it). From the fixpoint
    on (when it holds at two or more instants) the expression applies the macro of
    `invariant_preamble`, which must come first."""
    out: list[str] = []
    fix = _fixpoint_start(reach, K)
    for k in range(K + 1):
        if fix is not None and k >= fix:
            out.append(f"({FIXPOINT_MACRO} {' '.join(f'{n}@{k}' for n in reach.names)})")
            continue
        text = reach.texts.get(k, "")
        if text == "":
            text = reach.texts[k] = _instant_text(reach, k)
        if text is None:
            break
        out.append(text)
        if text == "false":
            break
    return out


def _instant_text(reach: Reach, k: int) -> str | None:
    boxes = reach.at(k)
    if boxes is None:
        return None
    if not boxes:
        return "false"
    return _boxes_text(reach, boxes, [f"{name}@{k}" for name in reach.names])


def _boxes_text(reach: Reach, boxes: list[Box], names: list[str]) -> str:
    """"The state `names` lies in one of `boxes`" (not empty)."""
    hull = _hull(boxes)
    parts: list[str] = []
    for i in range(len(names)):
        parts.extend(_bounds(names[i], reach.sorts[i], hull[i], reach.domains[i]))
    if len(boxes) > 1:
        alts = []
        for box in boxes:
            conj: list[str] = []
            for i in range(len(names)):
                if box[i] != hull[i]:
                    conj.extend(_bounds(names[i], reach.sorts[i], box[i], hull[i]))
            if not conj:
                alts = []  # a box equal to the hull: the disjunction says nothing more
                break
            alts.append(conj[0] if len(conj) == 1 else f"(and {' '.join(conj)})")
        if len(alts) == 1:
            parts.append(alts[0])
        elif alts:
            parts.append(f"(or {' '.join(alts)})")
    if not parts:
        return "true"
    return parts[0] if len(parts) == 1 else f"(and {' '.join(parts)})"


def _bounds(sym: str, sort: str, iv: tuple[Bound, Bound],
            known: tuple[Bound, Bound] | None) -> list[str]:
    lo, hi = iv
    klo, khi = known or (None, None)
    if sort == "Bool":
        if lo == 1:
            return [sym]
        if hi == 0:
            return [f"(not {sym})"]
        return []
    real = sort == "Real"
    out = []
    if lo is not None and lo != klo:
        out.append(f"(<= {num_text(lo, real)} {sym})")
    if hi is not None and hi != khi:
        out.append(f"(<= {sym} {num_text(hi, real)})")
    return out
