"""Hover texts and completion candidates for a document, from its `Analysis` and `NameIndex`.

Pure functions of offsets and library objects (no protocol types), so that the server only
converts positions and wraps results.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from ..format.layout import Printer, binding_text, set_ref_text, statement_head
from ..ir import program as P
from ..scene.model import Scene
from .analysis import Analysis
from .index import Declaration, NameIndex

#: one-line meanings of operators and keywords (docs/language.md §4 and §7)
OPERATORS: dict[str, str] = {
    "X": "`X φ`: strong next: there is a next instant and φ holds there (false at K)",
    "wX": "`wX φ`: weak next: φ holds at the next instant, if there is one (true at K)",
    "Y": "`Y φ`: strong previous: there is a previous instant and φ held there (false at 0)",
    "Z": "`Z φ`: weak previous: φ held at the previous instant, if any (true at 0)",
    "F": "`F φ` (eventually): φ holds now or at some later instant up to K; `F[a,b] φ`: at "
         "some instant k+a..k+b",
    "G": "`G φ` (always): φ holds now and at every later instant up to K; `G[a,b] φ`: at "
         "every instant k+a..k+b (up to K)",
    "O": "`O φ` (once): φ held now or at some earlier instant; `O[a,b] φ`: at some instant "
         "k-b..k-a (from 0)",
    "H": "`H φ` (historically): φ held now and at every earlier instant; `H[a,b] φ`: at "
         "every instant k-b..k-a (from 0)",
    "U": "`φ U ψ` (until): ψ holds at some i ≥ k, and φ at every instant from k before i; "
         "`φ U[a,b] ψ`: with i in k+a..k+b",
    "W": "`φ W ψ`: weak until: `(φ U ψ) | G φ`",
    "R": "`φ R ψ` (release): `!(!φ U !ψ)`: ψ holds up to and including the first φ",
    "M": "`φ M ψ`: strong release: `ψ U (φ & ψ)`",
    "S": "`φ S ψ` (since): ψ held at some i ≤ k, and φ at every instant after i up to k; "
         "`φ S[a,b] ψ`: with i in k-b..k-a",
    "T": "`φ T ψ`: trigger: `!(!φ S !ψ)`",
    "!": "`!φ` (not): negation", "&": "`φ & ψ` (and): conjunction",
    "|": "`φ | ψ` (or): disjunction", "->": "`φ -> ψ` (implies): implication (right-assoc.)",
    "<->": "`φ <-> ψ` (iff): equivalence",
    "next": "`next(t)`: the term t at the next instant (an atom using it is false at K)",
    "prev": "`prev(t)`: the term t at the previous instant (an atom using it is false at 0)",
    "wnext": "`wnext(t)`: t at the next instant; an atom using it is true at K",
    "wprev": "`wprev(t)`: t at the previous instant; an atom using it is true at 0",
    "last": "`last`: the last instant K; `last(φ)`: φ holds at K",
    "forall": "`forall x in S: φ`: φ for every element x of S (unrolled at compile time)",
    "exists": "`exists x in S: φ`: φ for some element x of S (unrolled at compile time)",
    "min": "`min(a, b)`: the smaller of two terms", "max": "`max(a, b)`: the larger of two terms",
    "abs": "`abs(t)`: the absolute value of a term",
    "ite": "`ite(φ, a, b)`: a where φ holds, else b",
    "var": "`var v: T`, `var v[S, ...]: T`: a state variable (bool, int, real or an enum)",
    "const": "`const N = e`: a compile-time number or Boolean (`--const N=V` overrides it)",
    "set": "`set S = {a, b}`: a finite set; its elements are global names",
    "enum": "`enum E { a, b }`: an enumeration type",
    "bound": "`bound K`: the default bound (instants 0..K)",
    "semantics": "`semantics finite | infinite`: traces 0..K (the default), or lassos: states "
                 "0..K whose last is followed by a loop state l (infinitely often: `G F φ`)",
    "def": "`def f(x, ...) := φ`: a macro, inlined where it is used",
    "spec": "`spec φ`: φ must hold at instant 0",
    "import": "`import lib`: use lib.cltl (the bundled stdlib first, then beside this file)",
    "scene": "`scene w`: the spec takes a scene file, named `w` here",
    "primitive": "`primitive P[x in S] := φ`: a transition constraint chosen by `action`",
    "frame": "`frame φ`: φ holds at every step 0..K-1",
    "init": "`init φ`: φ holds at instant 0",
    "property": "`property P := φ`: `cosmopc verify` checks φ on every trace of the model "
                "(`solve` ignores it)",
    "action": "`action`: the primitive chosen at each step (an implicit enum variable)",
}
_WORD_FORMS = {"not": "!", "and": "&", "or": "|", "implies": "->", "iff": "<->",
               "eventually": "F", "always": "G", "once": "O", "historically": "H",
               "until": "U", "since": "S", "release": "R"}
KEYWORDS = sorted({*OPERATORS, *_WORD_FORMS, "true", "false", "in", "bool", "int", "real"}
                  - {"!", "&", "|", "->", "<->"})

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_PATH = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(?:\s*\.\s*[A-Za-z_][A-Za-z0-9_]*)*")
_SYMBOL = re.compile(r"<->|->|[!&|]")


def word_at(text: str, offset: int) -> tuple[int, int] | None:
    """The [start, end) of the name or keyword under `offset` (or just before it)."""
    for m in _WORD.finditer(text, max(0, offset - 100), min(len(text), offset + 100)):
        if m.start() <= offset <= m.end():
            return m.start(), m.end()
    return None


# ---- hover ----
def hover(analysis: Analysis, index: NameIndex, offset: int) -> tuple[str, int, int] | None:
    """Markdown for what lies under `offset`, and the range it describes."""
    text = analysis.source.text
    occ = index.at(analysis.source.name, offset)
    path = _field_path(text, offset)
    if path is not None and len(path[0]) > 1:
        shown = _field_hover(analysis, index, path[0])
        if shown is None:
            head = index.at(analysis.source.name, path[1])
            if head is not None and head.target[0] == "local":
                shown = f"`{head.name}` is quantified: `{'.'.join(path[0])}` depends on it"
        if shown is not None:
            return shown, path[1], path[2]
    if occ is not None:
        if occ.target[0] == "local":
            kind = index.locals.get(occ.target, "local")
            return f"`{occ.name}`: {kind} name (local)", occ.start, occ.end
        decl = index.declarations.get(occ.name)
        if decl is not None:
            return describe(analysis, decl), occ.start, occ.end
        table = analysis.table
        if table is not None and occ.name in table.elements:
            value = scene_value(analysis, [occ.name])
            fields = f"; fields {', '.join(field_names(value))}" if value is not None else ""
            shown = f"`{occ.name}`: an element of `{table.elements[occ.name]}` (from the scene)"
            return shown + fields, occ.start, occ.end
    word = word_at(text, offset)
    if word is not None:
        w = text[word[0]:word[1]]
        key = _WORD_FORMS.get(w, w)
        if key in OPERATORS:
            return OPERATORS[key], word[0], word[1]
    for m in _SYMBOL.finditer(text, max(0, offset - 3), min(len(text), offset + 3)):
        if m.start() <= offset < m.end():
            return OPERATORS[m[0]], m.start(), m.end()
    return None


def describe(analysis: Analysis, decl: Declaration) -> str:
    """The hover text of a global declaration."""
    d = decl.decl
    code = _code(d)
    where = f"\n\n*{decl.kind}*, declared in `{_short(decl.file)}`"
    table = analysis.table
    extra = ""
    if isinstance(d, P.VarDecl):
        info = table.vars.get(d.name) if table is not None else None
        kind = d.type_name
        if d.index_sets:
            sets = []
            for i, ref in enumerate(d.index_sets):
                known = info is not None and i < len(info.index_sets)
                elems = info.index_sets[i] if known else None  # type: ignore[union-attr]
                shown = f" = {{{', '.join(elems[:12])}{', ...' if len(elems) > 12 else ''}}}" \
                    if elems is not None else ""
                sets.append(f"`{set_ref_text(ref)}`{shown}")
            extra = f"\n\n{kind}, indexed by " + " × ".join(sets)
        else:
            extra = f"\n\n{kind}"
    elif isinstance(d, P.ConstDecl) and decl.kind == "constant":
        value = _const_value(analysis, d.name)
        if value is not None:
            overridden = analysis.expander is not None and d.name in analysis.expander.overrides
            extra = f"\n\nvalue: `{value}`" + (" (overridden by the configuration)"
                                                if overridden else "")
    elif decl.kind == "set element":
        extra = f"\n\nan element of set `{d.name}`"  # type: ignore[union-attr]
        code = f"set {d.name} = {{...}}"  # type: ignore[union-attr]
    elif decl.kind == "enum member":
        extra = f"\n\na member of enum `{d.name}`"  # type: ignore[union-attr]
        code = _code(d)
    elif isinstance(d, P.SceneDecl) and analysis.scene_path is not None:
        extra = f"\n\nscene file: `{analysis.scene_path}`"
    elif isinstance(d, P.PrimitiveDecl):
        params = ", ".join(binding_text(b) for b in d.bindings) or "no parameters"
        extra = f"\n\nparameters: {params}; the body is its guard and effect, required at " \
                "every step where `action` chooses it"
    elif isinstance(d, P.DefDecl):
        extra = f"\n\nparameters: {', '.join(d.params) if d.params else 'none'}"
    return f"```cltl\n{code}\n```{extra}{where}"


def _code(d: P.Decl) -> str:
    head, root = statement_head(d)
    if root is None:
        return head
    body = Printer().flat(root)
    if len(body) > 400:
        body = body[:400] + " ..."
    return f"{head} {body}"


def _short(name: str) -> str:
    return name.rsplit("/", 1)[-1]


def _const_value(analysis: Analysis, name: str) -> Any:
    expander = analysis.expander
    if expander is None:
        return None
    try:
        node = expander._const(name, None)
    except Exception:  # noqa: BLE001 - an erroneous constant has no value to show
        return None
    if node.op == "num":
        return _number(node.attr)
    if node.op == "bool":
        return "true" if node.attr else "false"
    return None


def _number(value: Fraction) -> str:
    return str(value.numerator) if value.denominator == 1 else f"{value} (= {float(value):g})"


def _field_path(text: str, offset: int) -> tuple[list[str], int, int] | None:
    """`world.robot.at.x` under the cursor, cut after the part under it, and its range."""
    for m in _PATH.finditer(text, max(0, offset - 200), min(len(text), offset + 200)):
        if m.start() <= offset <= m.end():
            parts: list[str] = []
            end = m.start()
            for w in _WORD.finditer(m[0]):
                parts.append(w[0])
                end = m.start() + w.end()
                if m.start() + w.end() >= offset:
                    break
            return parts, m.start(), end
    return None


def scene_value(analysis: Analysis, path: list[str]) -> Any:
    """The scene value at `world.robot.at` or `b1.at.x` (a record or a number), else None."""
    from ..passes.expand import Rec

    expander, table = analysis.expander, analysis.table
    if expander is None or table is None or analysis.scene is None:
        return None
    head = path[0]
    if head in table.scenes and table.scenes[head][1] is not None:
        value: Any = Rec(table.scenes[head][1], head)
    elif head in table.elements and table.sets.get(table.elements[head]) is not None \
            and head in table.sets[table.elements[head]].records:
        value = Rec(table.sets[table.elements[head]].records[head], head)
    else:
        return None
    for fname in path[1:]:
        if not isinstance(value, Rec):
            return None
        obj = value.value
        if isinstance(obj, Scene) and fname in ("obstacles", "doors", "objects"):
            return tuple(getattr(obj, fname))
        try:
            value = expander._field_of(obj, value.path, fname, None)
        except Exception:  # noqa: BLE001 - not a field: nothing to show
            return None
    return value


def _field_hover(analysis: Analysis, index: NameIndex, path: list[str]) -> str | None:
    from ..passes.expand import Rec

    value = scene_value(analysis, path)
    shown = ".".join(path)
    if value is None:
        return None
    if isinstance(value, tuple):
        names = [getattr(v, "name", "?") for v in value]
        return f"`{shown}`: a scene set of {len(names)}: {', '.join(names[:20])}" + \
            (", ..." if len(names) > 20 else "")
    if isinstance(value, Rec):
        return f"`{shown}`: a scene record; fields {', '.join(field_names(value))}"
    if value.op == "num":
        return f"`{shown}` = `{_number(value.attr)}` (from the scene)"
    if value.op == "bool":
        return f"`{shown}` = `{'true' if value.attr else 'false'}` (from the scene)"
    return None


def field_names(rec: Any) -> list[str]:
    """The fields a scene record offers (`world` -> workspace, agent, ...; a point -> x, y)."""
    from ..passes.expand import _POINT_FIELDS, _record_fields

    obj = rec.value
    if isinstance(obj, Scene):
        return ["workspace", "agent", "robot", "obstacles", "doors", "objects"]
    if isinstance(obj, tuple):
        return list(_POINT_FIELDS.get(len(obj), ()))
    return list(_record_fields(type(obj)))


# ---- completion ----
@dataclass(frozen=True)
class Candidate:
    """One completion: its label, kind (a word of `KINDS` in server.py) and detail."""

    label: str
    kind: str
    detail: str = ""


_AFTER_DOT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*)\.([A-Za-z_0-9]*)$")
_AFTER_IN = re.compile(r"\bin\s+([A-Za-z_][A-Za-z0-9_.]*)?$")
_IN_LITERAL = re.compile(r"\bin\s*\{[^{}]*$")
_IN_INDEX = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\[([^\[\]]*)$")


def completions(analysis: Analysis, index: NameIndex, offset: int) -> list[Candidate]:
    """What may be written at `offset`."""
    text = analysis.source.text
    line_start = text.rfind("\n", 0, offset) + 1
    before = text[line_start:offset]
    dot = _AFTER_DOT.search(before)
    if dot is not None:
        return _field_candidates(analysis, dot[1].split("."))
    if _AFTER_IN.search(before):
        return _set_candidates(analysis, index)
    if _IN_LITERAL.search(before):
        table = analysis.table
        return [Candidate(e, "element", f"an element of {s}")
                for e, s in sorted(table.elements.items())] if table is not None else []
    in_index = _IN_INDEX.search(before)
    if in_index is not None and analysis.table is not None:
        elements = _index_candidates(analysis, in_index[1], in_index[2].count(","))
        if elements is not None:
            return [*_local_candidates(analysis, offset), *elements]
    out = [Candidate(k, "keyword", OPERATORS.get(_WORD_FORMS.get(k, k), "")) for k in KEYWORDS]
    out.extend(_local_candidates(analysis, offset))
    kinds = {"variable": "variable", "constant": "constant", "set": "set",
             "set element": "element", "enum": "enum", "enum member": "element",
             "definition": "function", "primitive": "function", "scene": "module"}
    for name, decl in sorted(index.declarations.items()):
        out.append(Candidate(name, kinds.get(decl.kind, "variable"), decl.kind))
    table = analysis.table
    if table is not None:
        known = {c.label for c in out}
        for elem, set_name in sorted(table.elements.items()):
            if elem not in known:
                out.append(Candidate(elem, "element", f"an element of {set_name}"))
        if "action" in table.vars:
            out.append(Candidate("action", "variable", "the primitive chosen at each step"))
    return out


def _index_candidates(analysis: Analysis, var: str, position: int) -> list[Candidate] | None:
    """The elements of the index set at `position` of an indexed variable (or a primitive)."""
    table = analysis.table
    assert table is not None
    info = table.vars.get(var)
    if info is not None and position < len(info.index_sets):
        name = info.index_set_names[position]
        return [Candidate(e, "element", f"an element of {name}")
                for e in info.index_sets[position]]
    return None


def _field_candidates(analysis: Analysis, path: list[str]) -> list[Candidate]:
    from ..passes.expand import Rec

    value = scene_value(analysis, path)
    if isinstance(value, Rec):
        out = []
        for f in field_names(value):
            inner = scene_value(analysis, [*path, f])
            detail = f"= {_number(inner.attr)}" if inner is not None and not isinstance(
                inner, (Rec, tuple)) and inner.op == "num" else ""
            out.append(Candidate(f, "field", detail))
        return out
    return []


def _set_candidates(analysis: Analysis, index: NameIndex) -> list[Candidate]:
    out = [Candidate(n, "set", "a set") for n, d in sorted(index.declarations.items())
           if d.kind == "set"]
    table = analysis.table
    if table is not None:
        out.extend(Candidate(n, "set", f"{len(s.elements)} elements")
                   for n, s in sorted(table.sets.items()) if "." in n)
    elif analysis.module is not None:
        for m in analysis.modules:
            for d in m.decls:
                if isinstance(d, P.SceneDecl):
                    out.extend(Candidate(f"{d.name}.{f}", "set", "a scene set")
                               for f in ("obstacles", "doors", "objects"))
    return out


_STATEMENT_START = re.compile(
    r"^[ \t]*(var|const|set|enum|bound|semantics|def|spec|import|scene|primitive|frame|init)\b",
    re.MULTILINE)
_BOUND_NAME = re.compile(
    r"(?:\b(?:forall|exists)\s+|,\s*|\[\s*)([A-Za-z_][A-Za-z0-9_]*)\s+in\b")
_DEF_PARAMS = re.compile(r"def\s+[A-Za-z_][A-Za-z0-9_]*\s*\(([^)]*)\)")


def _local_candidates(analysis: Analysis, offset: int) -> list[Candidate]:
    """Parameters and quantified variables bound before `offset` in its statement: read from
    the text (which may not parse while it is being typed)."""
    text = analysis.source.text
    starts = [m.start() for m in _STATEMENT_START.finditer(text, 0, offset)]
    chunk = text[starts[-1] if starts else 0:offset]
    out: dict[str, Candidate] = {}
    params = _DEF_PARAMS.match(chunk.lstrip())
    if params is not None:
        for p in params[1].split(","):
            if p.strip():
                out.setdefault(p.strip(), Candidate(p.strip(), "variable", "parameter"))
    for m in _BOUND_NAME.finditer(chunk):
        out.setdefault(m[1], Candidate(m[1], "variable", "bound here"))
    return list(out.values())
