"""Top-down drawing of a room: walls in their colours, blocks, start pose and targets."""

from __future__ import annotations

import math

from matplotlib.axes import Axes
from matplotlib.patches import Circle, Rectangle
from matplotlib.transforms import Affine2D

from srlcli.schema import EnvConfig


def draw_room(ax: Axes, room: EnvConfig, show_targets: bool = True) -> None:
    """Draws the room's walls, blocks, cues, start (arrow) and targets (circles of the target radius) on ``ax``."""
    for wall in room.walls:
        (x0, y0), (x1, y1) = wall.start, wall.end
        ax.plot([x0, x1], [y0, y1], color=wall.color, linewidth=5, solid_capstyle="projecting", zorder=3)
    for block in room.blocks:
        sx, sy = block.size_m[0], block.size_m[1]
        rect = Rectangle((-sx / 2, -sy / 2), sx, sy, facecolor=block.color, edgecolor="black",
                         linestyle="-" if block.collision else ":", zorder=3)
        rect.set_transform(Affine2D().rotate(block.yaw_rad).translate(*block.center) + ax.transData)
        ax.add_patch(rect)
    for cue in room.cues or []:  # a cue panel, hatched in the colour of each target it can name
        sx, sy = cue.size_m[0], cue.size_m[1]
        for k, color in enumerate(cue.colors):
            part = Rectangle((-sx / 2 + k * sx / len(cue.colors), -sy / 2), sx / len(cue.colors), sy,
                             facecolor=color, edgecolor="black", linestyle=":", hatch="//", zorder=4)
            part.set_transform(Affine2D().rotate(cue.yaw_rad).translate(*cue.center) + ax.transData)
            ax.add_patch(part)
    s = room.start
    ax.annotate("", xy=(s.x + 0.35 * math.cos(s.theta_rad), s.y + 0.35 * math.sin(s.theta_rad)), xytext=(s.x, s.y),
                arrowprops=dict(arrowstyle="-|>", color="black", lw=2), zorder=5)
    ax.plot([s.x], [s.y], "ko", markersize=5, zorder=5, label="start")
    if show_targets:
        for i, (tx, ty) in enumerate(room.targets):
            active = room.target_draw == "episode" or i == room.target  # every target is active in some episode
            ax.add_patch(Circle((tx, ty), room.target_radius_m, facecolor="gold" if active else "none",
                                edgecolor="darkgoldenrod", alpha=0.8, zorder=4))
            ax.annotate(f"T{i + 1}", (tx, ty), ha="center", va="center", fontsize=8, zorder=6)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
