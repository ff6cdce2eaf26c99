"""Marks in a meshcat scene: spheres, and meshcat's 0xRRGGBB colours."""

from __future__ import annotations

import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np

__all__ = ["sphere", "rgb_int"]


def rgb_int(rgb) -> int:
    """An RGB triple [0..1] as meshcat's 0xRRGGBB integer."""
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) + (g << 8) + b


def sphere(vis, path: str, centre, radius: float, rgb, *, opacity: float = 1.0) -> None:
    """A sphere of ``radius`` [m] at ``centre`` [m], colour ``rgb`` [0..1]."""
    material = mg.MeshPhongMaterial(color=rgb_int(rgb), opacity=opacity)
    vis[path].set_object(mg.Sphere(radius), material)
    vis[path].set_transform(mtf.translation_matrix(np.asarray(centre, dtype=float)))
