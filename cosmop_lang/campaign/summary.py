"""The summary of a results file: a table per condition, the exit code, and a plot.

Written beside the results as `<stem>.summary.md`, `.summary.json` and `.summary.png`.
A campaign's condition is (scene, people, behaviour, limits); a sweep's is (scene, bound,
backend). The exit code follows the records (see `exit_code`).
"""

from __future__ import annotations

import json
import statistics
from collections import Counter, defaultdict
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from .. import exitcodes
from ..outputs import write_bytes_atomic as write_atomic


def summary_paths(results: Path) -> dict[str, Path]:
    """The three summary files of a results file."""
    stem = results.with_suffix("") if results.suffix else results
    return {ext: stem.with_name(f"{stem.name}.summary.{ext}") for ext in ("md", "json", "png")}


def _stats(values: Iterable[float | None]) -> dict[str, float] | None:
    xs = [float(v) for v in values if v is not None]
    if not xs:
        return None
    return {"median": statistics.median(xs), "min": min(xs), "max": max(xs), "n": len(xs)}


# ---------------------------------------------------------------------------------------------
# campaigns


def campaign_conditions(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = defaultdict(list)
    for r in records:
        groups[(r["scene"], r["humans"], r["behaviour"], r["limits"])].append(r)
    out = []
    for (scene, humans, behaviour, limits), rs in sorted(groups.items()):  # people as numbers
        ran = [r for r in rs if r.get("error") is None]
        completed = sum(bool(r.get("completed")) for r in ran)
        out.append({
            "scene": scene, "humans": humans, "behaviour": behaviour, "limits": limits,
            "runs": len(rs), "errors": len(rs) - len(ran), "completed": completed,
            "completed_pct": 100.0 * completed / len(rs) if rs else 0.0,
            "unsafe_runs": sum(r.get("violations", 0) > 0 for r in ran),
            "robot_at_fault": sum(r.get("robot_at_fault", 0) for r in ran),
            "contacts": sum(r.get("contacts", 0) for r in ran),
            "replans": sum(r.get("replans", 0) for r in ran),
            "replanned_runs": sum(r.get("replans", 0) > 0 for r in ran),
            "min_distance_moving": _stats(r.get("min_distance_moving") for r in ran),
            "min_person_distance": _stats(r.get("min_person_distance") for r in ran),
            "sim_time": _stats(r.get("sim_time") for r in ran),
            "wall_s": _stats(r.get("timings", {}).get("wall_s") for r in rs),
            "retried": sum(bool(r.get("retried")) for r in rs),
        })
    return out


def campaign_problems(records: list[dict[str, Any]]) -> dict[str, list[str]]:
    """Keys of the runs that did not complete, were unsafe, or raised; and disagreements."""
    plans: dict[str, set[str]] = defaultdict(set)
    for r in records:
        if r.get("plan", {}).get("digest"):
            plans[r["scene"]].add(r["plan"]["digest"])
    return {
        "incomplete": [r["key"] for r in records if r.get("error") is None
                       and not r.get("completed")],
        "unsafe": [r["key"] for r in records if r.get("error") is None and r.get("violations")],
        "errors": [r["key"] for r in records if r.get("error") is not None],
        "disagreements": [f"scene {s}: {len(d)} different plans in one results file"
                          for s, d in sorted(plans.items()) if len(d) > 1],
    }


# ---------------------------------------------------------------------------------------------
# sweeps


def sweep_conditions(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    groups: dict[tuple[Any, ...], list[dict[str, Any]]] = defaultdict(list)
    for r in records:
        groups[(r["scene"], r["bound"], r["backend"])].append(r)
    out = []
    for (scene, bound, backend), rs in sorted(
            groups.items(), key=lambda kv: (kv[1][0].get("rooms") or 0, str(kv[0]))):
        out.append({
            "scene": scene, "rooms": rs[0].get("rooms"), "bound": bound, "backend": backend,
            "runs": len(rs), "answers": dict(sorted(Counter(r.get("status") for r in rs).items())),
            "K": sorted({r["K"] for r in rs if r.get("K") is not None}),
            "time_s": _stats(r.get("timings", {}).get("wall_s") for r in rs
                             if r.get("error") is None),
            "solve_s": _stats(r.get("timings", {}).get("solve_s") for r in rs
                              if r.get("error") is None),
            "retried": sum(bool(r.get("retried")) for r in rs),
        })
    return out


def sweep_problems(records: list[dict[str, Any]]) -> dict[str, list[str]]:
    """Unanswered solves, errors, and answers that disagree between backends or repeats."""
    by_problem: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in records:
        by_problem[(r["scene"], r["bound"])].append(r)
    disagree = []
    for (scene, bound), rs in sorted(by_problem.items()):
        answers = {r["status"] for r in rs if r.get("status") in ("sat", "unsat")}
        if len(answers) > 1:
            disagree.append(f"{scene} bound {bound}: " + ", ".join(
                sorted({f"{r['backend']} {r['status']}" for r in rs})))
        ks = {r["K"] for r in rs if r.get("status") == "sat"}
        if bound == "auto" and len(ks) > 1:
            disagree.append(f"{scene} bound auto: smallest K " + ", ".join(
                sorted({f"{r['backend']} {r['K']}" for r in rs if r.get("status") == "sat"})))
    return {
        "unknown": [r["key"] for r in records if r.get("status") == "unknown"],
        "errors": [r["key"] for r in records if r.get("error") is not None],
        "disagreements": disagree,
    }


# ---------------------------------------------------------------------------------------------
# the exit code


def exit_code(kind: str, records: list[dict[str, Any]], problems: dict[str, list[str]],
              missing: int, interrupted: bool) -> int:
    """campaign: 0 all finished, completed and safe; 5 a run incomplete or unsafe.
    sweep: 0 every task answered (sat or unsat). Both: 3 interrupted, a task missing or timed
    out; 4 an internal error or a disagreement; a task's own input error is its code (2)."""
    codes = [r["error"].get("exit_code", exitcodes.INTERNAL) for r in records
             if r.get("error") is not None]
    if problems["disagreements"] or exitcodes.INTERNAL in codes:
        return exitcodes.INTERNAL
    if interrupted or missing or exitcodes.UNKNOWN in codes or problems.get("unknown"):
        return exitcodes.UNKNOWN
    if exitcodes.INPUT_ERROR in codes:
        return exitcodes.INPUT_ERROR
    if kind == "campaign" and (problems["incomplete"] or problems["unsafe"] or codes):
        return exitcodes.RUN_FAILED
    return exitcodes.SUCCESS


# ---------------------------------------------------------------------------------------------
# rendering


def _mm(stat: dict[str, float] | None, key: str = "min") -> str:
    return "-" if stat is None else f"{stat[key]:.1f}"


def campaign_markdown(doc: dict[str, Any]) -> str:
    lines = [f"# Campaign {doc['config']}", "",
             f"{doc['finished']} of {doc['tasks']} runs recorded in {doc['results']}"
             + (f"; {doc['missing']} not run" if doc["missing"] else "")
             + f"; exit code {doc['exit_code']}.", "",
             ("| scene | people | behaviour | limits | runs | completed | unsafe runs | "
              "robot-at-fault | contacts | replans | min dist moving (min / median) mm | "
              "min dist to a person mm | sim time median (max) s | errors | retried |"),
             "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for c in doc["conditions"]:
        sim = c["sim_time"]
        lines.append(
            f"| {c['scene']} | {c['humans']} | {c['behaviour']} | {c['limits']} | {c['runs']} | "
            f"{c['completed_pct']:.1f}% | {c['unsafe_runs']} | {c['robot_at_fault']} | "
            f"{c['contacts']} | {c['replans']} ({c['replanned_runs']} runs) | "
            f"{_mm(c['min_distance_moving'])} / {_mm(c['min_distance_moving'], 'median')} | "
            f"{_mm(c['min_person_distance'])} | "
            + ("-" if sim is None else f"{sim['median']:.1f} ({sim['max']:.1f})")
            + f" | {c['errors']} | {c['retried']} |")
    lines.append("")
    lines.append(f"Contacts: {doc['contacts_source']}. Robot-at-fault: the runtime's safety "
                 "violations (every one happened while the robot moved).")
    lines.extend(_problem_lines(doc["problems"]))
    return "\n".join(lines) + "\n"


def sweep_markdown(doc: dict[str, Any]) -> str:
    lines = [f"# Sweep {doc['config']}", "",
             f"{doc['finished']} of {doc['tasks']} solves recorded in {doc['results']}"
             + (f"; {doc['missing']} not run" if doc["missing"] else "")
             + f"; exit code {doc['exit_code']}.", "",
             "| scene | bound | backend | runs | answer | K | time median s | min | max |",
             "|---|---|---|---:|---|---|---:|---:|---:|"]
    for c in doc["conditions"]:
        t = c["time_s"]
        answers = ", ".join(f"{k} {v}" if c["runs"] > 1 else str(k)
                            for k, v in c["answers"].items())
        times = "- | - | -" if t is None else \
            f"{t['median']:.3f} | {t['min']:.3f} | {t['max']:.3f}"
        lines.append(f"| {c['scene']} | {c['bound']} | {c['backend']} | {c['runs']} | "
                     f"{answers} | {','.join(map(str, c['K'])) or '-'} | {times} |")
    lines.extend(_problem_lines(doc["problems"]))
    return "\n".join(lines) + "\n"


def _problem_lines(problems: dict[str, list[str]]) -> list[str]:
    out = []
    for name, keys in problems.items():
        if keys:
            shown = ", ".join(keys[:20]) + (f" and {len(keys) - 20} more" if len(keys) > 20 else "")
            out += ["", f"**{name}** ({len(keys)}): {shown}"]
    return out


def plot_campaign(doc: dict[str, Any], path: Path) -> Path | None:
    """Completion and least distance while moving against the number of people."""
    lines: dict[tuple[str, str, str], list[dict[str, Any]]] = defaultdict(list)
    for c in doc["conditions"]:
        lines[(c["scene"], c["behaviour"], c["limits"])].append(c)
    if not lines:
        return None
    plt = _pyplot()
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for (scene, behaviour, limits), cs in sorted(lines.items()):
        cs.sort(key=lambda c: c["humans"])
        label = " / ".join(x for x in (scene, behaviour, limits)
                           if x not in ("mixed", "default"))
        xs = [c["humans"] for c in cs]
        a.plot(xs, [c["completed_pct"] for c in cs], marker="o", label=label)
        ys = [c["min_distance_moving"]["min"] if c["min_distance_moving"] else float("nan")
              for c in cs]
        b.plot(xs, ys, marker="o", label=label)
    from matplotlib.ticker import MaxNLocator

    for axis in (a, b):
        axis.xaxis.set_major_locator(MaxNLocator(integer=True))
    a.set(xlabel="people", ylabel="completed runs (%)", ylim=(0, 105))
    b.set(xlabel="people", ylabel="least distance while moving, over runs (mm)")
    a.legend(fontsize="small")
    fig.tight_layout()
    return _save(fig, plt, path)


def plot_sweep(doc: dict[str, Any], path: Path) -> Path | None:
    """Solve time against the number of rooms, one line per backend and bound."""
    lines: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for c in doc["conditions"]:
        if c["rooms"] is not None and c["time_s"] is not None:
            lines[(c["backend"], c["bound"])].append(c)
    if not lines:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for (backend, bound), cs in sorted(lines.items()):
        cs.sort(key=lambda c: c["rooms"])
        med = [c["time_s"]["median"] for c in cs]
        lo = [m - c["time_s"]["min"] for m, c in zip(med, cs, strict=True)]
        hi = [c["time_s"]["max"] - m for m, c in zip(med, cs, strict=True)]
        ax.errorbar([c["rooms"] for c in cs], med, yerr=[lo, hi], marker="o", capsize=3,
                    label=f"{backend} (bound {bound})")
    ax.set(xlabel="rooms", ylabel="time per solve (s), median and range", yscale="log")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return _save(fig, plt, path)


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, plt: Any, path: Path) -> Path:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    write_atomic(path, buf.getvalue())
    return path


def write_summary(kind: str, results: Path, config: str, records: list[dict[str, Any]],
                  tasks: int, interrupted: bool) -> dict[str, Any]:
    """Summarise `records` (those of the grid in the results file), write the three files and
    return the document (with `exit_code` and `files`)."""
    if kind == "campaign":
        conditions, problems = campaign_conditions(records), campaign_problems(records)
    else:
        conditions, problems = sweep_conditions(records), sweep_problems(records)
    missing = tasks - len(records)
    doc: dict[str, Any] = {
        "kind": kind, "config": config, "results": str(results), "tasks": tasks,
        "finished": len(records), "missing": missing, "interrupted": interrupted,
        "conditions": conditions, "problems": problems,
        "exit_code": exit_code(kind, records, problems, missing, interrupted),
    }
    if kind == "campaign":
        sources = sorted({r["contacts_source"] for r in records if "contacts_source" in r})
        doc["contacts_source"] = ", ".join(sources) or "-"
    paths = summary_paths(results)
    text = campaign_markdown(doc) if kind == "campaign" else sweep_markdown(doc)
    write_atomic(paths["md"], text.encode("utf-8"))
    write_atomic(paths["json"], (json.dumps(doc, indent=1, sort_keys=True) + "\n").encode())
    files = [paths["md"], paths["json"]]
    try:
        drawn = (plot_campaign if kind == "campaign" else plot_sweep)(doc, paths["png"])
    except ImportError:
        drawn = None
        doc["plot"] = 'no plot: matplotlib is not installed (pip install "cosmop-lang[plot]")'
    if drawn is not None:
        files.append(drawn)
    doc["files"] = [str(p) for p in files]
    doc["markdown"] = text
    return doc
