#!/usr/bin/env python3
"""How well a chain of equal discs can cover strokes it walks twice: the bound of
docs/experiments/2026-12-doubling-back-bound.md.

Run from the repository root after `cargo build --release`:

    python3 scripts/doubled_stroke_bound.py            # the strip bound alone (numpy)
    python3 scripts/doubled_stroke_bound.py --corpus   # and every corpus target's doubled share

The strip: an infinitely long straight stroke of width w, covered by one row of discs (radius r,
centres one pitch p apart on its centreline) or, where the walk doubles back, by two rows half a
pitch to either side of it, staggered by half a pitch (as `ChainPath::separate_retraces` lays
them). A share f of the strokes doubled gives the IoU ((1 - f) I1 + f I2) / ((1 - f) U1 + f U2)
of the rows' intersections I and unions U with the stroke, best over w. The strip has no ends,
corners or junctions, so every glyph does worse.

With --corpus it reads docs/corpus.json and asks `target/release/softfold targets FILE --json` for
every designed target's chain path: the share of its centreline's length walked a second time,
with the target's best layout ceiling and verified IoU.
"""
import argparse
import json
import math
import statistics
import subprocess

import numpy as np

RADII_PITCH = (0.51, 0.58, 0.64)  # the loosest, middle and tightest packing of the fold table
SHARES = (0.0, 0.1, 0.2, 0.3, 0.4)


def rows_of_discs(x, y, radius, rows):
    """Samples (x, y) inside discs of `radius` along rows (offset, phase): centres at
    (k + phase, offset) for whole k, one pitch apart."""
    inside = np.zeros_like(x, bool)
    for offset, phase in rows:
        for k in range(-2, 5):
            inside |= (x - (k + phase)) ** 2 + (y - offset) ** 2 <= radius * radius
    return inside


def strip_bound():
    """Rows of (radius, doubled share, best IoU, stroke width at it), in pitches."""
    x, y = np.meshgrid(np.linspace(0, 2, 400, endpoint=False), np.linspace(-3, 3, 2400))
    table = []
    for radius in RADII_PITCH:
        single = rows_of_discs(x, y, radius, [(0.0, 0.0)])
        double = rows_of_discs(x, y, radius, [(0.5, 0.0), (-0.5, 0.5)])
        for share in SHARES:
            best = (0.0, 0.0)
            for width in np.linspace(0.6, 2.6, 201):
                stroke = np.abs(y) <= width / 2
                inter = (1 - share) * (single & stroke).sum() + share * (double & stroke).sum()
                union = (1 - share) * (single | stroke).sum() + share * (double | stroke).sum()
                best = max(best, (inter / union, width))
            table.append((radius, share, *best))
    return table


def polyline_length(points):
    return sum(math.dist(a, b) for a, b in zip(points, points[1:]))


def doubled_shares():
    """(target, doubled share, best layout ceiling IoU, verified IoU, met) of every designed
    target of docs/corpus.json."""
    corpus = json.load(open("docs/corpus.json"))
    result = []
    for row in corpus["rows"]:
        if row["outcome"] != "designed":
            continue
        png = f"targets/corpus/{row['target']}.png"
        described = subprocess.run(
            ["target/release/softfold", "targets", png, "--json"],
            capture_output=True, text=True, check=True,
        ).stdout
        target = json.loads(described)
        path = target["chain_path"]
        total = sum(polyline_length(e["points"]) for e in target["centreline"]["edges"])
        doubled = sum(
            polyline_length(path["points"][t["range"]["start"]:t["range"]["end"]])
            for t in path["traversals"]
            if t["retrace"]
        )
        result.append((row["target"], doubled / total, row["best_layout_ceiling"]["iou"],
                       row["iou"], row["success"]))
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--corpus", action="store_true", help="also the corpus's doubled shares")
    args = parser.parse_args()
    print("| cell radius (pitches) | share of the strokes doubled | best IoU | at stroke width (pitches) |")
    print("|---|---|---|---|")
    for radius, share, iou, width in strip_bound():
        print(f"| {radius} | {share:.1f} | {iou:.3f} | {width:.2f} |")
    if not args.corpus:
        return
    shares = doubled_shares()
    for label, rows in (("doubles back", [s for s in shares if s[1] > 0]),
                        ("no stroke doubled", [s for s in shares if s[1] == 0])):
        median = lambda k: statistics.median(s[k] for s in rows)
        print(f"\n{label}: {len(rows)} targets, {sum(s[4] for s in rows)} met; doubled share median "
              f"{median(1):.2f}; best layout ceiling median {median(2):.3f}; verified IoU median "
              f"{median(3):.3f}")
    print("\n| target | share doubled | best layout ceiling IoU | verified IoU |")
    print("|---|---|---|---|")
    for name, share, ceiling, verified, _ in sorted(shares, key=lambda s: s[1]):
        if share > 0:
            print(f"| {name} | {share:.2f} | {ceiling:.3f} | {verified:.3f} |")


if __name__ == "__main__":
    main()
