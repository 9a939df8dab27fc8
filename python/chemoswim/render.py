"""A small rasteriser for ``rgb_array`` frames: the robot's links as thick segments, its nodes as
dots, and optional markers (the chemical sources), in a square view centred on the robot."""

import numpy as np

BACKGROUND = (250, 250, 247)
BODY = (40, 70, 160)
NODE = (20, 20, 30)
TARGET = (200, 40, 40)
OTHER_SOURCE = (230, 150, 30)


def _stamp(img, cx, cy, radius, color):
    h, w, _ = img.shape
    r = max(radius, 0.5)
    x0, x1 = int(np.floor(cx - r)), int(np.ceil(cx + r)) + 1
    y0, y1 = int(np.floor(cy - r)), int(np.ceil(cy + r)) + 1
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
    if x0 >= x1 or y0 >= y1:
        return
    yy, xx = np.mgrid[y0:y1, x0:x1]
    mask = (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r
    img[y0:y1, x0:x1][mask] = color


def draw(nodes, closed, markers=(), size=256, extent=1.6, center=None):
    """An RGB image ``(size, size, 3)`` of ``nodes`` (``(M, 2)``, in L) joined in order (and back
    to the first if ``closed``), ``extent`` L across, centred on ``center`` (default: the nodes'
    mean). ``markers`` are ``(position, color)`` pairs, clamped to the border when outside."""
    nodes = np.asarray(nodes, dtype=np.float64)
    if center is None:
        center = nodes.mean(axis=0)
    img = np.empty((size, size, 3), dtype=np.uint8)
    img[:] = BACKGROUND
    scale = size / extent

    def to_px(p):
        x = (p[0] - center[0]) * scale + size / 2
        y = size / 2 - (p[1] - center[1]) * scale
        return x, y

    pts = [to_px(p) for p in nodes]
    segs = list(zip(pts[:-1], pts[1:]))
    if closed and len(pts) > 2:
        segs.append((pts[-1], pts[0]))
    thick = max(1.5, size / 128)
    for (xa, ya), (xb, yb) in segs:
        n = int(np.hypot(xb - xa, yb - ya) / (0.5 * thick)) + 2
        for t in np.linspace(0.0, 1.0, n):
            _stamp(img, xa + t * (xb - xa), ya + t * (yb - ya), thick, BODY)
    for x, y in pts:
        _stamp(img, x, y, 1.25 * thick, NODE)
    for pos, color in markers:
        x, y = to_px(pos)
        _stamp(img, min(max(x, 3), size - 4), min(max(y, 3), size - 4), 3 * thick, color)
    return img
