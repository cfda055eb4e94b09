"""An animated GIF of a run: walls, doors, objects, people and the robot, cycle by cycle.

matplotlib (and Pillow, for its GIF writer) are imported only when `animate_run` is called, and
drawing uses the Agg canvas directly, so the caller's pyplot backend is left alone.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..scene.model import Scene
from .log import RunResult
from .safety import footprint_radius


def animate_run(
    scene: Scene,
    result: RunResult,
    out_path: str | Path,
    *,
    fps: int = 10,
    stride: int = 2,
    dpi: int = 72,
) -> Path:
    """Write `result`'s log as a GIF (one frame every `stride` cycles) and return its path."""
    from matplotlib import animation
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon, Rectangle

    out = Path(out_path)
    frames = result.log[:: max(1, stride)] or result.log
    ws = scene.workspace
    half_ws = float(ws.l) / 2
    fig = Figure(figsize=(5, 5), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.set_aspect("equal")
    ax.set_xlim(float(ws.x) - half_ws - 100, float(ws.x) + half_ws + 100)
    ax.set_ylim(float(ws.y) - half_ws - 100, float(ws.y) + half_ws + 100)
    ax.add_patch(
        Rectangle(
            (float(ws.x) - half_ws, float(ws.y) - half_ws),
            float(ws.l),
            float(ws.l),
            fill=False,
            lw=1.5,
            color="black",
        )
    )
    for o in scene.obstacles:
        w, h = float(o.xmax - o.xmin), float(o.ymax - o.ymin)
        ax.add_patch(
            Rectangle((float(o.xmin), float(o.ymin)), max(w, 1), max(h, 1), color="dimgray", lw=3)
        )
    for d in scene.doors:
        xs = [float(d.q1[0]), float(d.q2[0])]
        ys = [float(d.q1[1]), float(d.q2[1])]
        ax.plot(xs, ys, ls=":", color="tab:green", lw=1)
        ax.text(sum(xs) / 2, sum(ys) / 2, d.name, color="tab:green", fontsize=7)
    side = float(scene.agent.l)
    rho = footprint_radius(side)
    sides = {b.name: float(b.l) for b in scene.objects}
    robot = Polygon([[0, 0]] * 4, closed=True, color="tab:blue", alpha=0.8)
    ax.add_patch(robot)
    (trail,) = ax.plot([], [], color="tab:blue", lw=0.8, alpha=0.6)
    objects = {
        n: ax.add_patch(Rectangle((0, 0), s, s, color="tab:orange")) for n, s in sides.items()
    }
    n_people = len(frames[0].people) if frames else 0
    people = [
        ax.add_patch(Circle((0, 0), 250.0, color="tab:red", alpha=0.5)) for _ in range(n_people)
    ]
    radii = [float(p.get("radius", 250.0)) for p in result.people] or [250.0] * n_people
    for c, r in zip(people, radii):
        c.set_radius(r)
    title = ax.set_title("")
    trail_x: list[float] = []
    trail_y: list[float] = []

    def draw(k: int) -> list:
        rec = frames[k]
        x, y, h = rec.pose
        th = math.radians(h)
        robot.set_xy(
            [
                (x + rho * math.cos(th + a), y + rho * math.sin(th + a))
                for a in (math.pi / 4, 3 * math.pi / 4, 5 * math.pi / 4, 7 * math.pi / 4)
            ]
        )
        trail_x.append(x)
        trail_y.append(y)
        trail.set_data(trail_x, trail_y)
        for name, ox, oy, carried in rec.objects:
            s = sides[name]
            objects[name].set_xy((ox - s / 2, oy - s / 2))
            objects[name].set_alpha(0.4 if carried else 1.0)
        for c, (px, py) in zip(people, rec.people):
            c.center = (px, py)
        title.set_text(f"t = {rec.t:5.1f} s   step {rec.step}   v = {rec.v:4.0f} mm/s")
        return [robot, trail, title, *objects.values(), *people]

    anim = animation.FuncAnimation(fig, draw, frames=len(frames), blit=False)
    from ..outputs import atomic_path, cannot_write, write_bytes_atomic

    with atomic_path(out) as tmp:
        try:
            if tmp is not None:
                anim.save(str(tmp), writer=animation.PillowWriter(fps=fps))
            else:  # /dev/null and the like: Pillow needs a file name that says GIF
                import tempfile

                with tempfile.TemporaryDirectory() as folder:
                    gif = Path(folder) / "run.gif"
                    anim.save(str(gif), writer=animation.PillowWriter(fps=fps))
                    write_bytes_atomic(out, gif.read_bytes())
        except OSError as e:
            raise cannot_write(out, e) from None
    return out
