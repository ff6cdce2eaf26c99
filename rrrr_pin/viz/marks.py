"""Marks in a meshcat scene: spheres, and text labels (a PNG card drawn with Pillow, on a camera-facing sprite)."""

from __future__ import annotations

import io

import meshcat.geometry as mg
import meshcat.transformations as mtf
import numpy as np

__all__ = ["label", "label_png", "sphere", "rgb_int"]


class _Sprite(mg.Object):
    """A three.js ``Sprite``: a picture that always faces the camera (no geometry)."""

    _type = "Sprite"

    def __init__(self, material) -> None:
        super().__init__(mg.Box([1, 1, 1]), material)

    def lower(self):  # noqa: D102
        data = super().lower()
        data["geometries"] = []
        del data["object"]["geometry"]
        return data


class _SpriteMaterial(mg.GenericMaterial):
    _type = "SpriteMaterial"


def label_png(text: str, rgb) -> tuple[bytes, float]:
    """The label as a PNG (dark text on a light, tinted card) and its width/height ratio."""
    from PIL import Image, ImageDraw, ImageFont

    try:
        font = ImageFont.load_default(size=40)
    except TypeError:  # Pillow < 10.1
        font = ImageFont.load_default()
    left, top, right, bottom = font.getbbox(text)
    pad = 12
    size = (right - left + 2 * pad, bottom - top + 2 * pad)
    image = Image.new("RGBA", size, (255, 255, 255, 0))
    paint = ImageDraw.Draw(image)
    tint = tuple(int(200 + 55 * c) for c in rgb[:3])
    paint.rounded_rectangle([0, 0, size[0] - 1, size[1] - 1], radius=10, fill=(*tint, 230),
                            outline=tuple(int(255 * c) for c in rgb[:3]), width=4)
    paint.text((pad - left, pad - top), text, fill=(20, 20, 20, 255), font=font)
    out = io.BytesIO()
    image.save(out, format="PNG")
    return out.getvalue(), size[0] / size[1]


def label(vis, path: str, text: str, position, rgb, *, height: float) -> None:
    """A label ``text`` at ``position`` [m], ``height`` [m] tall, on a card tinted ``rgb``, always facing the camera."""
    png, ratio = label_png(text, rgb)
    texture = mg.ImageTexture(mg.PngImage(png))
    material = _SpriteMaterial(map=texture, transparent=True, depthTest=False)
    vis[path].set_object(_Sprite(material))
    matrix = mtf.translation_matrix(np.asarray(position, dtype=float))
    matrix[:3, :3] = np.diag([height * ratio, height, 1.0])
    vis[path].set_transform(matrix)


def rgb_int(rgb) -> int:
    """An RGB triple [0..1] as meshcat's 0xRRGGBB integer."""
    r, g, b = (int(round(255 * float(c))) for c in rgb[:3])
    return (r << 16) + (g << 8) + b


def sphere(vis, path: str, centre, radius: float, rgb, *, opacity: float = 1.0) -> None:
    """A sphere of ``radius`` [m] at ``centre`` [m], colour ``rgb`` [0..1]."""
    material = mg.MeshPhongMaterial(color=rgb_int(rgb), opacity=opacity)
    vis[path].set_object(mg.Sphere(radius), material)
    vis[path].set_transform(mtf.translation_matrix(np.asarray(centre, dtype=float)))
