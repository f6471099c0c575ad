"""A picture of what bottom-up perception found: each object's outline,
name, cell and orientation on the colour image; partial clusters greyed."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont
from scipy.spatial import ConvexHull, QhullError

from seeplan.files import save_image  # noqa: E402
from seeplan.perception.perceive import Perception

PALETTE = [(230, 25, 75), (60, 180, 75), (255, 225, 25), (0, 130, 200), (245, 130, 48),
           (145, 30, 180), (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 212)]


def _pixels(p: Perception, indices: np.ndarray) -> np.ndarray:
    """(u, v) image coordinates of frame points."""
    if p.cloud.image_shape is not None:
        v, u = np.divmod(indices, p.cloud.image_shape[1])
        return np.stack([u, v], axis=1).astype(float)
    xyz = p.cloud.xyz[indices]
    return np.stack([525 * xyz[:, 0] / xyz[:, 2] + 319.5, 525 * xyz[:, 1] / xyz[:, 2] + 239.5], axis=1)


def _base_image(p: Perception) -> Image.Image:
    rgb = np.nan_to_num(p.cloud.rgb)
    if p.cloud.image_shape is not None:
        h, w = p.cloud.image_shape
        img = (rgb.reshape(h, w, 3) * 255).clip(0, 255).astype(np.uint8)
        return Image.fromarray(img)
    img = np.zeros((480, 640, 3), np.uint8)
    ok = p.cloud.valid()
    uv = _pixels(p, np.flatnonzero(ok)).round().astype(int)
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < 640) & (uv[:, 1] >= 0) & (uv[:, 1] < 480)
    img[uv[inside, 1], uv[inside, 0]] = (rgb[ok][inside] * 255).astype(np.uint8)
    return Image.fromarray(img)


def _outline(uv: np.ndarray) -> list[tuple[float, float]]:
    try:
        hull = ConvexHull(uv)
    except (QhullError, ValueError):
        return [tuple(x) for x in uv[:1]]
    return [tuple(uv[i]) for i in hull.vertices]


def _inside(d, font, text: str, at, size) -> tuple[float, float]:
    """``at``, moved so that the text centred there stays inside the image."""
    half = d.textlength(text, font=font) / 2 + 3
    return float(np.clip(at[0], half, size[0] - half)), float(np.clip(at[1], 14, size[1] - 4))


def _free(d, font, text: str, x: float, y: float, placed: list) -> float:
    """``y``, moved up a line at a time until the label's box overlaps none placed; records its box."""
    for _ in range(12):
        box = d.textbbox((x, y), text, font=font, anchor="mb", stroke_width=2)
        if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3] for b in placed):
            break
        y -= box[3] - box[1] + 2
    placed.append(d.textbbox((x, y), text, font=font, anchor="mb", stroke_width=2))
    return y


def draw(p: Perception, out: Path) -> None:
    img = _base_image(p).convert("RGBA")
    layer = Image.new("RGBA", img.size, (0, 0, 0, 0))
    d = ImageDraw.Draw(layer)
    font = ImageFont.load_default(size=12)
    for blob, why in p.partial:
        uv = _pixels(p, blob.indices)
        poly = _outline(uv)
        if len(poly) > 2:
            d.polygon(poly, fill=(128, 128, 128, 150), outline=(200, 200, 200, 255))
        text = f"partial: {why}"
        x, y = _inside(d, font, text, uv.mean(axis=0), img.size)
        d.text((x, y), text, fill=(220, 220, 220, 255), font=font, anchor="mm",
               stroke_width=1, stroke_fill=(40, 40, 40, 255))
    placed: list[tuple[float, float, float, float]] = []  # the labels' boxes so far: none overprints another
    for k, blob in enumerate(p.objects):
        colour = PALETTE[k % len(PALETTE)]
        uv = _pixels(p, blob.indices)
        poly = _outline(uv)
        if len(poly) > 2:
            d.polygon(poly, outline=(*colour, 255), width=2)
        label = " ".join(s for s in (blob.name, blob.cell, blob.orientation.value) if s)
        x, y = _inside(d, font, label, (uv[:, 0].mean(), uv[:, 1].min() - 10), img.size)
        y = _free(d, font, label, x, y, placed)
        d.text((x, y), label, fill=(*colour, 255), font=font, anchor="mb",
               stroke_width=2, stroke_fill=(0, 0, 0, 255))
    d.text((6, 6), f"{len(p.objects)} objects, {len(p.partial)} partial, {p.time_s * 1000:.0f} ms",
           fill=(255, 255, 255, 255), font=font, stroke_width=2, stroke_fill=(0, 0, 0, 255))
    save_image(Image.alpha_composite(img, layer).convert("RGB"), out)
