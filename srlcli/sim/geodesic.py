"""Path distance in a room: the length of the shortest collision-free path to a point, around walls and blocks.

Where a wall stands between the robot and the target, the straight-line distance points into the wall; the path
distance follows the corridor. It is computed once per target on a grid over the room: cells closer to a wall
or a solid block than ``clearance_m`` are blocked, Dijkstra runs over the free cells (16 neighbours: steps of one
cell, one diagonal or one knight's move, whose lengths are within 3% of the straight line in any direction) from
the target's cell, and a position is looked up by bilinear interpolation. Blocked bands are many cells wide,
so no step jumps over a wall.
A position in a blocked or unreachable cell takes the value of the nearest reachable cell plus the straight
distance to it, so the field is defined everywhere the robot can be.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from srlcli.schema import BlockConfig, EnvConfig, WallConfig

# Each undirected grid edge once: the 8 neighbours and the 8 knight's moves, so that a path's length is within 3%
# of its Euclidean length in every direction (8 neighbours alone overestimate by up to 8%).
_NEIGHBOURS = ((0, 1), (1, 0), (1, 1), (1, -1), (1, 2), (2, 1), (2, -1), (1, -2))


class PathDistance:
    """``PathDistance(room, clearance_m)(x, y, target)``: the path length in metres from (x, y) to target."""

    def __init__(self, room: EnvConfig, clearance_m: float, cell_m: float = 0.05):
        if cell_m <= 0 or clearance_m < 0:
            raise ValueError(f"cell_m must be > 0 and clearance_m >= 0, got {cell_m}, {clearance_m}")
        points = [p for w in room.walls for p in (w.start, w.end)]
        points += [c for b in room.blocks if b.collision for c in _block_corners(b)]
        lo = np.min(np.asarray(points, dtype=float), axis=0) - cell_m
        hi = np.max(np.asarray(points, dtype=float), axis=0) + cell_m
        self.origin, self.cell, self.clearance_m = lo, cell_m, clearance_m
        nx, ny = (np.ceil((hi - lo) / cell_m).astype(int) + 1).tolist()
        xs, ys = np.meshgrid(lo[0] + cell_m * np.arange(nx), lo[1] + cell_m * np.arange(ny), indexing="ij")
        clearance = np.full(xs.shape, np.inf)
        for w in room.walls:
            clearance = np.minimum(clearance, _wall_distance(xs, ys, w))
        for b in room.blocks:
            if b.collision:
                clearance = np.minimum(clearance, _block_distance(xs, ys, b))
        self.free = clearance >= clearance_m
        self._fields: dict[tuple[float, float], tuple[np.ndarray, np.ndarray]] = {}  # target -> (field, reachable)

    def __call__(self, x: float, y: float, target: tuple[float, float] | np.ndarray) -> float:
        i, j = (x - self.origin[0]) / self.cell, (y - self.origin[1]) / self.cell
        return float(ndimage.map_coordinates(self.field(target), [[i], [j]], order=1, mode="nearest")[0])

    def field(self, target: tuple[float, float]) -> np.ndarray:
        """The distance of every grid cell to ``target`` (cell (i, j) is at origin + cell * (i, j))."""
        return self._cached(target)[0]

    def reachable(self, target: tuple[float, float]) -> np.ndarray:
        """The free cells a path from ``target`` reaches (not those outside the room's walls or in a pocket)."""
        return self._cached(target)[1]

    def downhill(self, target: tuple[float, float]) -> np.ndarray:
        """For every reachable cell (in ``cell_positions`` order), the heading (rad) of its first step along the
        shortest path: towards the reachable neighbour (of the 16) whose distance falls fastest per metre. At
        the target's own cells, where nothing falls, the heading is 0."""
        field, reachable = self._cached(target)
        cells = np.argwhere(reachable)
        best_rate, heading = np.zeros(len(cells)), np.zeros(len(cells))
        for di, dj in _NEIGHBOURS + tuple((-di, -dj) for di, dj in _NEIGHBOURS):
            ni, nj = cells[:, 0] + di, cells[:, 1] + dj
            ok = (ni >= 0) & (ni < field.shape[0]) & (nj >= 0) & (nj < field.shape[1])
            ok[ok] &= reachable[ni[ok], nj[ok]]
            rate = np.full(len(cells), -np.inf)
            rate[ok] = (field[cells[ok, 0], cells[ok, 1]] - field[ni[ok], nj[ok]]) / math.hypot(di, dj)
            better = rate > best_rate
            best_rate[better], heading[better] = rate[better], math.atan2(dj, di)
        return heading

    def joined(self, x: float, y: float, target: tuple[float, float]) -> bool:
        """Whether a path at this clearance joins (x, y) to ``target``: the free cell nearest to (x, y) (the
        position's own where it is free, else the nearest across the blocked band it stands in) is one a path from
        the target reaches. False where a passage narrower than twice the clearance cuts the two apart."""
        free = np.argwhere(self.free)
        if not len(free):
            return False
        here = (np.array([x, y]) - self.origin) / self.cell
        i, j = free[int(np.argmin(np.hypot(free[:, 0] - here[0], free[:, 1] - here[1])))]
        return bool(self.reachable(target)[i, j])

    def cell_positions(self, mask: np.ndarray) -> np.ndarray:
        """The (x, y) of the cells where ``mask`` holds, [n, 2]."""
        return self.origin + self.cell * np.argwhere(mask)

    def _cached(self, target: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        key = (float(target[0]), float(target[1]))
        if key not in self._fields:
            self._fields[key] = self._field(key)
        return self._fields[key]

    def _field(self, target: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
        shape = self.free.shape
        index = np.arange(self.free.size).reshape(shape)
        rows, cols, weights = [], [], []
        for di, dj in _NEIGHBOURS:
            a = (_shifted(-di, shape[0]), _shifted(-dj, shape[1]))  # cell (i, j)
            b = (_shifted(di, shape[0]), _shifted(dj, shape[1]))    # cell (i + di, j + dj)
            both = self.free[a] & self.free[b]
            rows.append(index[a][both])
            cols.append(index[b][both])
            weights.append(np.full(int(both.sum()), self.cell * math.hypot(di, dj)))
        # A virtual source joined to the free cells within 3 cells of the target by their exact straight distance,
        # so that the target need not sit on a cell centre.
        source = self.free.size
        ci, cj = np.rint((np.asarray(target) - self.origin) / self.cell).astype(int)
        near = [(i, j) for i in range(ci - 3, ci + 4) for j in range(cj - 3, cj + 4)
                if 0 <= i < shape[0] and 0 <= j < shape[1] and self.free[i, j]]
        if not near:
            raise ValueError(f"the target ({target[0]:g}, {target[1]:g}) lies in a wall or block at this clearance")
        rows.append(np.full(len(near), source))
        cols.append(np.array([index[i, j] for i, j in near]))
        weights.append(np.array([math.hypot(*(self.origin + self.cell * np.array([i, j]) - np.asarray(target)))
                                 for i, j in near]))
        graph = coo_matrix((np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(source + 1, source + 1)).tocsr()
        dist = dijkstra(graph, directed=False, indices=source)[:source].reshape(shape)
        reachable = np.isfinite(dist)
        # Blocked or unreachable cells: the nearest reachable cell's value plus the straight step to it.
        offset, (ni, nj) = ndimage.distance_transform_edt(~reachable, return_indices=True)
        return np.where(reachable, dist, dist[ni, nj] + self.cell * offset), reachable


def _shifted(d: int, n: int) -> slice:
    """The indices k in 0..n-1 with k - d also in 0..n-1: with _shifted(-d) it pairs cells d apart."""
    return slice(max(d, 0), n - max(-d, 0))


def _wall_distance(xs: np.ndarray, ys: np.ndarray, w: WallConfig) -> np.ndarray:
    """Distance of each point to the wall's surface (its centre line less half its thickness)."""
    (ax, ay), (bx, by) = w.start, w.end
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = np.clip(((xs - ax) * dx + (ys - ay) * dy) / length2, 0.0, 1.0) if length2 > 0 else 0.0
    return np.hypot(xs - (ax + t * dx), ys - (ay + t * dy)) - w.thickness_m / 2


def _block_distance(xs: np.ndarray, ys: np.ndarray, b: BlockConfig) -> np.ndarray:
    """Distance of each point to the block's footprint (0 inside), the box turned by its yaw."""
    c, s = math.cos(b.yaw_rad), math.sin(b.yaw_rad)
    u = (xs - b.center[0]) * c + (ys - b.center[1]) * s
    v = -(xs - b.center[0]) * s + (ys - b.center[1]) * c
    du = np.maximum(np.abs(u) - b.size_m[0] / 2, 0.0)
    dv = np.maximum(np.abs(v) - b.size_m[1] / 2, 0.0)
    return np.hypot(du, dv)


def _block_corners(b: BlockConfig) -> list[tuple[float, float]]:
    c, s = math.cos(b.yaw_rad), math.sin(b.yaw_rad)
    hx, hy = b.size_m[0] / 2, b.size_m[1] / 2
    return [(b.center[0] + u * c - v * s, b.center[1] + u * s + v * c)
            for u, v in ((-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy))]
