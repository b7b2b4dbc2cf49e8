"""Support polygons: the sole rectangle of a foot, the convex hull of both in double support,
and the signed distance of a point to them (positive inside) [m]."""

from __future__ import annotations

import numpy as np

from tdcflc.robot.dimensions import DARWIN_LEG, LegGeometry

MAX_EDGES = 8
"""A hull of two rectangles has at most 8 edges; polygons are padded to this many half-planes."""


def sole_corners(sole_centre_xy_m: np.ndarray, *, geometry: LegGeometry = DARWIN_LEG) -> np.ndarray:
    """The 4 corners (4, 2) of a flat, unyawed sole centred at ``sole_centre_xy_m`` [m]."""
    hx, hy = 0.5 * geometry.foot_size_m[0], 0.5 * geometry.foot_size_m[1]
    c = np.asarray(sole_centre_xy_m, dtype=float)[:2]
    return c + np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])


def convex_hull(points_xy: np.ndarray) -> np.ndarray:
    """Vertices of the convex hull of 2-D points, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted({(float(x), float(y)) for x, y in np.asarray(points_xy, dtype=float)})
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, float]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def halfplanes(vertices_ccw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit outward normals (MAX_EDGES, 2) and offsets (MAX_EDGES,) with n·p <= b inside.

    Padded by repeating the last edge, so every polygon has the same array shape.
    """
    v = np.asarray(vertices_ccw, dtype=float)
    e = np.roll(v, -1, axis=0) - v
    n = np.stack([e[:, 1], -e[:, 0]], axis=1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    b = np.einsum("ij,ij->i", n, v)
    pad = MAX_EDGES - len(b)
    if pad > 0:
        n = np.vstack([n, np.repeat(n[-1:], pad, axis=0)])
        b = np.concatenate([b, np.repeat(b[-1:], pad)])
    return n, b


def signed_distance(points_xy: np.ndarray, normals: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """min_i (b_i − n_i·p) per point [m]: the distance to the boundary inside (> 0), and a
    lower bound of minus the distance outside (< 0). Shapes (T, 2), (T, E, 2), (T, E)."""
    return np.min(offsets - np.einsum("tej,tj->te", normals, points_xy), axis=1)


def polygon_centroid(vertices_ccw: np.ndarray) -> np.ndarray:
    """Area centroid of a convex polygon (2,)."""
    v = np.asarray(vertices_ccw, dtype=float)
    w = np.roll(v, -1, axis=0)
    c = v[:, 0] * w[:, 1] - w[:, 0] * v[:, 1]
    area = 0.5 * c.sum()
    return np.array([((v[:, 0] + w[:, 0]) * c).sum(), ((v[:, 1] + w[:, 1]) * c).sum()]) / (
        6.0 * area
    )
