"""Marks in a meshcat scene: spheres, polylines drawn in a set order, and meshcat's 0xRRGGBB colours.

The see-through things (ghosts, the floor, the target, the lines) are drawn after the opaque arm, by
``renderOrder``: the floor, the ghosts and the target first (0), then a planned path
(:data:`ORDER_PATH`, which writes no depth) and last the trail (:data:`ORDER_TRAIL`), so that a
trail on its path is drawn over it instead of z-fighting with it.
"""

from __future__ import annotations

import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np

__all__ = ["sphere", "polyline", "rgb_int", "ORDER_PATH", "ORDER_TRAIL"]

ORDER_PATH = 1
ORDER_TRAIL = 2


def rgb_int(rgb) -> int:
    """An RGB triple [0..1] as meshcat's 0xRRGGBB integer."""
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) + (g << 8) + b


def sphere(vis, path: str, centre, radius: float, rgb, *, opacity: float = 1.0) -> None:
    """A sphere of ``radius`` [m] at ``centre`` [m], colour ``rgb`` [0..1]."""
    material = mg.MeshPhongMaterial(color=rgb_int(rgb), opacity=opacity)
    vis[path].set_object(mg.Sphere(radius), material)
    vis[path].set_transform(mtf.translation_matrix(np.asarray(centre, dtype=float)))


class _Ordered(mg.Object):
    """A meshcat object of another kind drawn at a given three.js ``renderOrder``."""

    def __init__(self, kind: str, geometry, material, order: int) -> None:
        super().__init__(geometry, material)
        self._type = kind
        self.order = int(order)

    def lower(self):
        data = super().lower()
        data["object"]["renderOrder"] = self.order
        return data


def polyline(vis, path: str, points, rgb, *, order: int = 0, depth_write: bool = True) -> None:
    """A polyline through ``points`` (n, 3) [m], colour ``rgb`` [0..1], drawn at ``renderOrder`` ``order``.

    Drawn with the see-through objects (after the opaque ones, in ``order``); ``depth_write=False``
    lets what is drawn after it (a trail) lie on it.
    """
    material = mg.LineBasicMaterial(color=rgb_int(rgb), linewidth=2, transparent=True, depthWrite=bool(depth_write))
    geometry = mg.PointsGeometry(np.asarray(points, dtype=np.float32).T)
    vis[path].set_object(_Ordered("Line", geometry, material, order))
