"""Checks a screenshot of the Rerun viewer showing run.rrd's default layout: every view
shows data and no view header carries an error badge.

    python tools/screenshot_check.py SHOT.png [SHOT.png ...]

The layout (src/output/rerun_blueprint.rs) puts two 3D views side by side on top and two
plot tab groups below. A view "shows data" when enough of its pixels are strongly coloured:
the viewer's own chrome, grid lines, text and 3D background are grey or dark, while the
depth-coloured cage, the balls' meridians and the plot curves are saturated. Legends are left
out (their swatches are coloured even when a plot is empty). An error badge is a red circle in
a view's header. Reads the PNG through ImageMagick (`convert`), so it needs numpy only.
"""

import subprocess
import sys

import numpy as np

# Regions as fractions of the window, (x0, x1, y0, y1); the legend box is excluded from plots.
VIEWS = {
    "worn cage (top left)": ((0.01, 0.49), (0.07, 0.49), None),
    "bearing (top right)": ((0.51, 0.99), (0.07, 0.49), None),
    "wear-time plot (bottom left)": ((0.025, 0.49), (0.57, 0.94), (0.17, 0.16)),
    "fast-loop plot (bottom right)": ((0.525, 0.99), (0.57, 0.94), (0.17, 0.16)),
}
HEADERS = [(0.026, 0.056), (0.515, 0.552)]
# Strongly coloured pixels a view needs, and red pixels that make a badge.
MIN_COLOURED = 300
MAX_BADGE_RED = 12


def read(path):
    size = subprocess.run(
        ["identify", "-format", "%w %h", path], capture_output=True, text=True, check=True
    ).stdout.split()
    w, h = int(size[0]), int(size[1])
    raw = subprocess.run(
        ["convert", path, "-depth", "8", "rgb:-"], capture_output=True, check=True
    ).stdout
    return np.frombuffer(raw, dtype=np.uint8).reshape(h, w, 3).astype(np.int32)


def coloured(img):
    """Saturated, not dark: max - min channel over 50, brightest channel over 70 (thin plot
    curves are blended with the dark background)."""
    hi, lo = img.max(axis=2), img.min(axis=2)
    return (hi - lo > 50) & (hi > 70)


def check(path):
    img = read(path)
    h, w, _ = img.shape
    problems = []
    report = []
    for name, ((x0, x1), (y0, y1), legend) in VIEWS.items():
        region = img[int(y0 * h) : int(y1 * h), int(x0 * w) : int(x1 * w)]
        mask = coloured(region)
        if legend is not None:
            lw, lh = int(legend[0] * w), int(legend[1] * h)
            mask[:lh, :lw] = False
        n = int(mask.sum())
        report.append(f"{name}: {n} coloured px")
        if n < MIN_COLOURED:
            problems.append(f"{name} looks blank ({n} coloured pixels, fewer than {MIN_COLOURED})")
    for y0, y1 in HEADERS:
        strip = img[int(y0 * h) : int(y1 * h), :]
        r, g, b = strip[..., 0], strip[..., 1], strip[..., 2]
        red = int(((r > 190) & (g < 100) & (b < 100)).sum())
        if red > MAX_BADGE_RED:
            problems.append(f"an error badge in the view headers at y {y0:.3f}-{y1:.3f} ({red} red pixels)")
    print(f"{path}: " + "; ".join(report))
    return problems


def main():
    failed = False
    for path in sys.argv[1:]:
        for p in check(path):
            print(f"{path}: {p}", file=sys.stderr)
            failed = True
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
