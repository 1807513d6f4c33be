#!/usr/bin/env python3
"""Renders softfold's design corpus (docs/corpus.md) into targets/corpus/ as 1-bit PNGs.

Run from the repository root:

    python3 scripts/render_corpus.py            # writes targets/corpus/*.png
    python3 scripts/render_corpus.py --out DIR  # somewhere else
    python3 scripts/render_corpus.py --held-out --out DIR  # a third face, not in the corpus

Needs Python 3 and Pillow, and two fonts at the usual Debian paths (packages fonts-dejavu-core
and fonts-liberation): DejaVu Sans Bold and Liberation Serif Bold. The output is deterministic:
the same Pillow and fonts give the same files, byte for byte.

What it draws, black on white, thresholded at 50 % grey like tests/data/dejavu-sans-bold-*.png:

* sans-X.png: every uppercase letter and digit X of DejaVu Sans Bold at 240 pt.
* serif-X.png: the same of Liberation Serif Bold at 240 pt, emboldened by a 10 px outline
  (Pillow's stroke_width). A design puts one cell per stroke width along the glyph's centreline,
  so the cell count is the centreline's length over the stroke width, a property of the face,
  not of the size: the serif face's hairlines and serifs are so thin that its glyphs would need
  9 to 72 cells (median 24); emboldened they need 3 to 18, the sans face, untouched, 3 to 19
  (`softfold targets FILE` prints the count).
* shape-NAME.png: filled silhouettes (a heart, a five-pointed star, a crescent).
* hand-N.png: hand-drawn-like strokes, smooth random curves of constant width (a random walk of
  the heading, seeded per stroke, drawn with round ends), 6.5 to 12.5 stroke widths long.

With --held-out it draws instead glyphs the design was never tuned on, to check that the
corpus's success rate is a property of the method and not of its pictures
(docs/experiments/2026-12-held-out-face.md): mono-X.png, the same characters of DejaVu Sans Mono
Bold at 240 pt (package fonts-dejavu-core), and lower-x.png, the lowercase letters of the sans
face.
"""
import argparse
import math
import random
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

FONTS = {
    # prefix: (font file, size in pt = px, emboldening outline in px)
    "sans": ("/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf", 240, 0),
    "serif": ("/usr/share/fonts/truetype/liberation/LiberationSerif-Bold.ttf", 240, 10),
}
CHARACTERS = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
HELD_OUT = {
    # prefix: (font, characters)
    "mono": (("/usr/share/fonts/truetype/dejavu/DejaVuSansMono-Bold.ttf", 240, 0), CHARACTERS),
    "lower": (FONTS["sans"], "abcdefghijklmnopqrstuvwxyz"),
}
# White border around every shape, px: the loader takes the border's colour as the background.
MARGIN_PX = 24
# Hand-drawn strokes: width and length (px) and the seed of each stroke's random walk.
STROKE_WIDTH_PX = 40
HAND_STROKES = list(zip(range(1, 7), [260, 320, 380, 420, 460, 500]))


def threshold(img):
    """A grey image as 1 bit: black below 50 % grey."""
    return img.point(lambda v: 255 if v >= 128 else 0).convert("1")


def glyph(font, character, outline_px):
    """One character on a white canvas with MARGIN_PX around its ink."""
    left, top, right, bottom = font.getbbox(character, stroke_width=outline_px)
    size = (right - left + 2 * MARGIN_PX, bottom - top + 2 * MARGIN_PX)
    img = Image.new("L", size, 255)
    ImageDraw.Draw(img).text(
        (MARGIN_PX - left, MARGIN_PX - top),
        character,
        font=font,
        fill=0,
        stroke_width=outline_px,
        stroke_fill=0,
    )
    return threshold(img)


def canvas_for(points, pad):
    """A white canvas holding `points` (px) with `pad` px around, and the points moved onto it."""
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    x0, y0 = min(xs) - pad, min(ys) - pad
    size = (math.ceil(max(xs) - x0 + pad), math.ceil(max(ys) - y0 + pad))
    return Image.new("L", size, 255), [(x - x0, y - y0) for x, y in points]


def heart():
    """A heart: two lobes and a point, 240 px wide."""
    t = [2 * math.pi * i / 400 for i in range(400)]
    points = [
        (16 * math.sin(a) ** 3 * 7.5, -(13 * math.cos(a) - 5 * math.cos(2 * a)
                                        - 2 * math.cos(3 * a) - math.cos(4 * a)) * 7.5)
        for a in t
    ]
    img, points = canvas_for(points, MARGIN_PX)
    ImageDraw.Draw(img).polygon(points, fill=0)
    return threshold(img)


def star():
    """A five-pointed star: points 140 px and notches 75 px from its centre."""
    outer, inner = 140, 75
    points = [
        (r * math.sin(math.pi * k / 5), -r * math.cos(math.pi * k / 5))
        for k, r in ((k, outer if k % 2 == 0 else inner) for k in range(10))
    ]
    img, points = canvas_for(points, MARGIN_PX)
    ImageDraw.Draw(img).polygon(points, fill=0)
    return threshold(img)


def crescent():
    """A crescent: a disc of radius 130 px less a disc of radius 110 px moved 60 px aside."""
    r, r_cut, shift = 130, 110, 60
    img = Image.new("L", (2 * (r + MARGIN_PX),) * 2, 255)
    draw = ImageDraw.Draw(img)
    c = r + MARGIN_PX
    draw.ellipse((c - r, c - r, c + r, c + r), fill=0)
    draw.ellipse((c - r_cut + shift, c - r_cut, c + r_cut + shift, c + r_cut), fill=255)
    return threshold(img)


def hand_stroke(seed, length_px):
    """A smooth random curve `length_px` long, STROKE_WIDTH_PX wide with round ends: its heading
    is a random walk whose turning rate is itself smoothed, so it bends like a pen stroke, never
    sharper than a 1.5-stroke-width radius."""
    rng = random.Random(seed)
    step = 2.0
    heading, rate = rng.uniform(0, 2 * math.pi), 0.0
    max_rate = step / (1.5 * STROKE_WIDTH_PX)
    points = [(0.0, 0.0)]
    for _ in range(int(length_px / step)):
        rate = 0.97 * rate + rng.gauss(0.0, 0.007)
        rate = max(-max_rate, min(max_rate, rate))
        heading += rate
        x, y = points[-1]
        points.append((x + step * math.cos(heading), y + step * math.sin(heading)))
    half = STROKE_WIDTH_PX / 2
    img, points = canvas_for(points, half + MARGIN_PX)
    draw = ImageDraw.Draw(img)
    # A disc at every point: a pen of constant width (a wide polyline of short segments would
    # leave slivers at its joints).
    for x, y in points:
        draw.ellipse((x - half, y - half, x + half, y + half), fill=0)
    return threshold(img)


def glyphs(sets):
    """Every character of every set, named PREFIX-CHARACTER; `sets` maps a prefix to a face
    (font file, size, outline) and its characters."""
    images = {}
    for prefix, ((path, size, outline_px), characters) in sets.items():
        font = ImageFont.truetype(path, size)
        for character in characters:
            images[f"{prefix}-{character}"] = glyph(font, character, outline_px)
    return images


def corpus():
    """The corpus of docs/corpus.md: two faces, silhouettes and hand-drawn-like strokes."""
    images = glyphs({prefix: (face, CHARACTERS) for prefix, face in FONTS.items()})
    images["shape-heart"] = heart()
    images["shape-star"] = star()
    images["shape-crescent"] = crescent()
    for seed, length in HAND_STROKES:
        images[f"hand-{seed}"] = hand_stroke(seed, length)
    return images


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("targets/corpus"))
    parser.add_argument(
        "--held-out", action="store_true", help="draw the held-out face instead of the corpus"
    )
    args = parser.parse_args()
    if args.held_out and args.out == Path("targets/corpus"):
        parser.error("--held-out needs an --out other than the corpus's targets/corpus")
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    images = glyphs(HELD_OUT) if args.held_out else corpus()
    for name, img in images.items():
        img.save(out / f"{name}.png", optimize=True)
    print(f"wrote {len(images)} PNGs to {out}")


if __name__ == "__main__":
    main()
