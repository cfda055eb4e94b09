"""Pictures of scenes, plans and runtime runs, as PNG or SVG (matplotlib, imported on use).

Every drawn thing carries an SVG id so tests and tools can find it: `workspace`, `wall-NAME`
(every obstacle), `door-NAME`, `object-NAME-start`, `object-NAME-goal`, `robot-start`,
`moving-NAME`, and for plans `path`, `primitive-NAME` (the markers of one primitive) and
`step-K` (the label of step K); for runs `run-path`, `track-NAME` and `mark-KIND` (contacts,
violations, replans).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import UsageError
from ..scene.model import Door, Obstacle, Scene

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Marker and colour of each primitive of the Clean Up library; others take `_SPARE_STYLES`.
PRIMITIVE_STYLES: dict[str, tuple[str, str]] = {
    "GoTo": ("o", "tab:blue"),
    "Push": ("s", "tab:orange"),
    "PickUp": ("^", "tab:green"),
    "Leave": ("v", "tab:red"),
}
_SPARE_STYLES = [("D", "tab:purple"), ("P", "tab:brown"), ("X", "tab:pink"), ("*", "tab:olive")]

#: Above this many doors, names are left off the picture: they would hide the plan.
_LABEL_LIMIT = 24

FORMATS = (".png", ".svg")


def plot_scene(scene: Scene, out_path: str | Path) -> Path:
    """Draw a scene alone: workspace, walls, doors, objects, the robot's start, moving obstacles."""
    out = _check_out_path(out_path)
    fig, _ = _scene_figure(scene)
    return _save(fig, out)


def plot_plan(scene: Scene, plan: Sequence[Mapping[str, Any]], out_path: str | Path,
              loop: int | None = None) -> Path:
    """Draw a plan over its scene: the path, each step's primitive and number, objects' goals.

    `plan[k-1]` is step k: `{"step": k, "primitive": "GoTo", "args": [...], "pose": [x, y, h],
    "objects": {"b1": {"x": .., "y": .., "carried": false}}}`, the action that leads from pose
    k (the scene's start for k = 1) to the pose it gives. With `loop` (a lasso's plan, whose
    last step goes back to state `loop`), steps loop+1.. are the loop, drawn in its own colour
    (`gid="loop"`) and named in the legend.
    """
    from ..model.plan import check_plan_steps

    out = _check_out_path(out_path)
    steps = check_plan_steps(plan)
    fig, ax = _scene_figure(scene, draw_moving=False)
    poses = [_float_pose(scene.robot.at)] + [s["pose"] for s in steps]
    ax.plot(
        [p[0] for p in poses], [p[1] for p in poses], "-", color="0.45", lw=1, zorder=3, gid="path"
    )
    if loop is not None and 0 <= loop < len(poses):
        cycle = poses[loop:]
        ax.plot([p[0] for p in cycle], [p[1] for p in cycle], "-", color="tab:green", lw=2.2,
                alpha=0.8, zorder=4, gid="loop", label=f"loop (steps {loop + 1}..{len(steps)}, "
                "forever)")
    _draw_headings(ax, poses[1:], _arrow_length(scene), "0.3", gid="headings")
    styles = _primitive_styles([s["primitive"] for s in steps])
    for name, (marker, colour) in styles.items():
        at = [s["pose"] for s in steps if s["primitive"] == name]
        ax.scatter(
            [p[0] for p in at],
            [p[1] for p in at],
            marker=marker,
            color=colour,
            s=42,
            zorder=5,
            label=name,
            gid=f"primitive-{name}",
        )
    _label_steps(ax, steps, float(scene.workspace.l) / 40)
    final = next((s["objects"] for s in reversed(steps) if s["objects"]), None)
    if final:
        _draw_object_goals(ax, scene, final, poses[-1])
    _legend(ax)
    return _save(fig, out)


#: how each kind of run event is marked: (marker, colour, label)
RUN_MARKS: dict[str, tuple[str, str, str]] = {
    "violation": ("X", "red", "safety violation"),
    "contact": ("o", "darkorange", "person touched the stopped robot"),
    "replan": ("*", "purple", "replan"),
}


def plot_run(
    scene: Scene,
    poses: Sequence[Sequence[float]],
    obstacle_tracks: Mapping[str, Sequence[Sequence[float]]],
    out_path: str | Path,
    marks: Mapping[str, Sequence[Sequence[float]]] | None = None,
) -> Path:
    """Draw a runtime run: the robot's trajectory (x, y, heading), each moving obstacle's track
    (fading from faint, long ago, to solid, at the end, so that crowds stay readable), and
    `marks`: where the robot was at each event of a kind of `RUN_MARKS` (`mark-KIND`)."""
    from matplotlib.collections import LineCollection
    from matplotlib.colors import to_rgba

    out = _check_out_path(out_path)
    fig, ax = _scene_figure(scene, draw_moving=False)
    if poses:
        xs, ys = [float(p[0]) for p in poses], [float(p[1]) for p in poses]
        ax.plot(xs, ys, "-", color="tab:blue", lw=1.5, zorder=4, label="robot", gid="run-path")
        ax.plot(xs[-1:], ys[-1:], "o", color="tab:blue", zorder=5, gid="run-end")
    radii = {h.name: h.radius for h in scene.moving}
    cycle = [c["color"] for c in _rc_cycle()]
    for k, (name, track) in enumerate(obstacle_tracks.items()):
        if not track:
            continue
        colour = cycle[k % len(cycle)]
        xs, ys = [float(p[0]) for p in track], [float(p[1]) for p in track]
        segments = [[(xs[i], ys[i]), (xs[i + 1], ys[i + 1])] for i in range(len(xs) - 1)]
        n = max(len(segments), 1)
        fade = [to_rgba(colour, min(1.0, 0.08 + 0.92 * (i + 1) / n)) for i in range(len(segments))]
        lines = LineCollection(segments, colors=fade, linewidths=1.0, zorder=4, label=name,
                               gid=f"track-{name}")
        ax.add_collection(lines)
        disc = _patches().Circle(
            (xs[-1], ys[-1]),
            radii.get(name, 250.0),
            fill=False,
            color=colour,
            zorder=4,
            gid=f"track-{name}-end",
        )
        ax.add_patch(disc)
    for kind, (marker, colour, label) in RUN_MARKS.items():
        at = (marks or {}).get(kind, [])
        if at:
            ax.scatter([float(p[0]) for p in at], [float(p[1]) for p in at], marker=marker,
                       color=colour, s=70, zorder=6, label=f"{label} ({len(at)})",
                       gid=f"mark-{kind}")
    _legend(ax)
    return _save(fig, out)


def _rc_cycle() -> list[dict[str, Any]]:
    import matplotlib

    return list(matplotlib.rcParams["axes.prop_cycle"])


# ---------------------------------------------------------------------------------------------
# the scene


def _scene_figure(scene: Scene, draw_moving: bool = True) -> tuple[Figure, Axes]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 6.5))
    ax = fig.add_subplot()
    patches = _patches()
    w = scene.workspace
    half = float(w.l) / 2
    x0, y0 = float(w.x) - half, float(w.y) - half
    ax.add_patch(
        patches.Rectangle((x0, y0), 2 * half, 2 * half, fill=False, lw=1.5, gid="workspace")
    )
    margin = 0.04 * 2 * half
    ax.set_xlim(x0 - margin, x0 + 2 * half + margin)
    ax.set_ylim(y0 - margin, y0 + 2 * half + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("/".join(Path(scene.name).parts[-2:]) or "scene", fontsize=10)
    ax.grid(True, lw=0.3, alpha=0.5)
    labels = len(scene.doors) <= _LABEL_LIMIT
    for o in scene.obstacles:
        _draw_obstacle(ax, o, labels)
    arrow = _arrow_length(scene)
    for d in scene.doors:
        _draw_door(ax, d, arrow, labels)
    for b in scene.objects:
        _draw_object(
            ax,
            float(b.at[0]),
            float(b.at[1]),
            float(b.l),
            f"object-{b.name}-start",
            fill=False,
            label=b.name,
        )
    _draw_robot(ax, _float_pose(scene.robot.at), float(scene.agent.l), arrow)
    if draw_moving:
        for h in scene.moving:
            ax.add_patch(
                patches.Circle(
                    h.at, h.radius, fill=False, ls="--", color="tab:purple", gid=f"moving-{h.name}"
                )
            )
            ax.annotate(h.name, h.at, fontsize=7, color="tab:purple", ha="center", va="center")
    return fig, ax


def _draw_obstacle(ax: Axes, o: Obstacle, label: bool) -> None:
    x0, x1, y0, y1 = float(o.xmin), float(o.xmax), float(o.ymin), float(o.ymax)
    if x0 == x1 or y0 == y1:
        ax.plot(
            [x0, x1],
            [y0, y1],
            "-",
            color="0.15",
            lw=3,
            solid_capstyle="butt",
            zorder=2,
            gid=f"wall-{o.name}",
        )
    else:
        ax.add_patch(
            _patches().Rectangle(
                (x0, y0), x1 - x0, y1 - y0, color="0.35", zorder=2, gid=f"wall-{o.name}"
            )
        )
    if label:
        ax.annotate(
            o.name,
            ((x0 + x1) / 2, (y0 + y1) / 2),
            fontsize=7,
            color="0.15",
            xytext=(3, 3),
            textcoords="offset points",
        )


def _draw_door(ax: Axes, d: Door, length: float, label: bool) -> None:
    """One artist per door: the link between its poses and an arrow for each pose's heading."""
    from matplotlib.collections import PatchCollection
    from matplotlib.path import Path as MplPath

    patches = _patches()
    q1, q2 = _float_pose(d.q1), _float_pose(d.q2)
    link = patches.PathPatch(MplPath([q1[:2], q2[:2]]))
    shapes = [link] + [_arrow(q, length) for q in (q1, q2)]
    colour = "tab:orange"
    ax.add_collection(
        PatchCollection(
            shapes,
            facecolors=["none", colour, colour],
            edgecolors=colour,
            linestyles=["--", "-", "-"],
            linewidths=1,
            zorder=3,
            gid=f"door-{d.name}",
        )
    )
    if label:
        middle = ((q1[0] + q2[0]) / 2, (q1[1] + q2[1]) / 2)
        ax.annotate(
            d.name, middle, fontsize=7, color=colour, xytext=(4, -9), textcoords="offset points"
        )


def _draw_object(
    ax: Axes, x: float, y: float, side: float, gid: str, fill: bool, label: str | None = None
) -> None:
    ax.add_patch(
        _patches().Rectangle(
            (x - side / 2, y - side / 2),
            side,
            side,
            fill=fill,
            color="tab:green",
            ls="-" if fill else "--",
            zorder=4,
            gid=gid,
        )
    )
    if label:
        ax.annotate(
            label,
            (x, y),
            fontsize=7,
            color="tab:green",
            xytext=(0, -11),
            textcoords="offset points",
            ha="center",
        )


def _draw_object_goals(
    ax: Axes, scene: Scene, final: Mapping[str, Any], robot: tuple[float, float, float]
) -> None:
    """Each object where the plan leaves it (on the robot if still carried)."""
    for b in scene.objects:
        state = final.get(b.name)
        if not isinstance(state, Mapping):
            continue
        if state["carried"]:
            x, y = robot[0], robot[1]
        else:
            x, y = state["x"], state["y"]
        _draw_object(ax, x, y, float(b.l), f"object-{b.name}-goal", fill=True)


def _draw_robot(ax: Axes, pose: tuple[float, float, float], side: float, length: float) -> None:
    from matplotlib.collections import PatchCollection

    patches = _patches()
    square = patches.Rectangle((pose[0] - side / 2, pose[1] - side / 2), side, side)
    ax.add_collection(
        PatchCollection(
            [square, _arrow(pose, length)],
            facecolors=["none", "tab:blue"],
            edgecolors="tab:blue",
            linewidths=1.2,
            zorder=5,
            gid="robot-start",
        )
    )


def _draw_headings(
    ax: Axes, poses: Sequence[tuple[float, float, float]], length: float, colour: str, gid: str
) -> None:
    if not poses:
        return
    ax.quiver(
        [p[0] for p in poses],
        [p[1] for p in poses],
        [math.cos(math.radians(p[2])) * length for p in poses],
        [math.sin(math.radians(p[2])) * length for p in poses],
        angles="xy",
        scale_units="xy",
        scale=1,
        width=0.003,
        color=colour,
        zorder=4,
        gid=gid,
    )


def _label_steps(ax: Axes, steps: list[dict[str, Any]], cell: float) -> None:
    """Number each step at the pose it reaches; steps ending within one `cell` stack their numbers."""
    seen: dict[tuple[int, int], int] = {}
    for s in steps:
        key = (round(s["pose"][0] / cell), round(s["pose"][1] / cell))
        stacked = seen.get(key, 0)
        seen[key] = stacked + 1
        ax.annotate(
            str(s["step"]),
            s["pose"][:2],
            xytext=(5, 4 + 9 * stacked),
            textcoords="offset points",
            fontsize=7,
            zorder=6,
            gid=f"step-{s['step']}",
        )


def _arrow(pose: tuple[float, float, float], length: float) -> Any:
    dx = math.cos(math.radians(pose[2])) * length
    dy = math.sin(math.radians(pose[2])) * length
    return _patches().FancyArrow(
        pose[0],
        pose[1],
        dx,
        dy,
        width=length * 0.08,
        head_width=length * 0.35,
        head_length=length * 0.35,
        length_includes_head=True,
    )


def _legend(ax: Axes) -> None:
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)


def _arrow_length(scene: Scene) -> float:
    return max(float(scene.agent.l) / 2, float(scene.workspace.l) / 60)


def _primitive_styles(names: list[str]) -> dict[str, tuple[str, str]]:
    """Marker and colour for each primitive used, in order of first use."""
    styles: dict[str, tuple[str, str]] = {}
    spare = iter(_SPARE_STYLES * (1 + len(names) // len(_SPARE_STYLES)))
    for name in names:
        if name not in styles:
            styles[name] = PRIMITIVE_STYLES.get(name) or next(spare)
    return styles


def _float_pose(q: Sequence[Any]) -> tuple[float, float, float]:
    return float(q[0]), float(q[1]), float(q[2])


# ---------------------------------------------------------------------------------------------
# output


def _patches() -> Any:
    try:
        from matplotlib import patches
    except ImportError:
        raise UsageError(
            "plotting needs matplotlib, which is not installed",
            hint="pip install 'cosmop-lang[plot]'",
        ) from None
    return patches


def _check_out_path(out_path: str | Path) -> Path:
    out = Path(out_path)
    if out.suffix.lower() not in FORMATS:
        raise UsageError(
            f"cannot tell the picture format of {str(out)!r}",
            hint="name the output file .png or .svg",
        )
    _patches()  # fail on a missing matplotlib before any work
    return out


def _save(fig: Figure, out: Path) -> Path:
    """Write the figure; SVGs keep text as text and carry no date, so reruns give equal files."""
    import matplotlib

    fmt = out.suffix.lower()[1:]
    fig.tight_layout()
    rc = {"svg.fonttype": "none", "svg.hashsalt": "cosmop-lang"}
    metadata = {"Date": None} if fmt == "svg" else None
    import io

    from ..outputs import write_bytes_atomic

    picture = io.BytesIO()
    with matplotlib.rc_context(rc):
        fig.savefig(picture, format=fmt, dpi=130, metadata=metadata, bbox_inches="tight")
    write_bytes_atomic(out, picture.getvalue())
    return out
