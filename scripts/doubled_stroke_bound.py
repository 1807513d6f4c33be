#!/usr/bin/env python3
"""How well a chain of equal discs can cover strokes it walks twice: the bound of
docs/experiments/2026-12-doubling-back-bound.md.

Run from the repository root after `cargo build --release`:

    python3 scripts/doubled_stroke_bound.py                   # the strip bound alone (numpy)
    python3 scripts/doubled_stroke_bound.py --corpus          # and every corpus target's doubled share
    python3 scripts/doubled_stroke_bound.py --several-chains  # and what one chain per branch covers

The strip: an infinitely long straight stroke of width w, covered by one row of discs (radius r,
centres one pitch p apart on its centreline) or, where the walk doubles back, by two rows half a
pitch to either side of it, staggered by half a pitch (as `ChainPath::separate_retraces` lays
them). A share f of the strokes doubled gives the IoU ((1 - f) I1 + f I2) / ((1 - f) U1 + f U2)
of the rows' intersections I and unions U with the stroke, best over w. The strip has no ends,
corners or junctions, so every glyph does worse.

With --corpus it reads docs/corpus.json and asks `target/release/softfold targets FILE --json` for
every designed target's chain path: the share of its centreline's length walked a second time,
with the target's best layout ceiling and verified IoU.

With --several-chains it estimates, for every corpus target whose walk doubles back, what chains
that walk no stroke twice would cover (Pillow too): the centreline's strokes split into trails
(from a stroke end, always on along the straightest unused stroke), each resampled one pitch
apart, chain ends closer than 0.75 pitch to another cell dropped (as `trim_revisited_ends`
does), discs of 0.51, 0.58 or 0.64 pitches on pitches of 0.8 to 1.2 stroke widths, the best IoU
with the target's pixels; against one chain along the design's walk (`softfold targets FILE
--cells N`, N from the design's count - 2 to + 2) measured the same way. Both are folded exactly
and not placed (the design's placement search adds about 0.02).
"""
import argparse
import json
import math
import statistics
import subprocess

import numpy as np

SOFTFOLD = "target/release/softfold"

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


def describe(png, cells=None):
    """`softfold targets PNG --json [--cells N]`."""
    args = [SOFTFOLD, "targets", png, "--json"] + (["--cells", str(cells)] if cells else [])
    return json.loads(subprocess.run(args, capture_output=True, text=True, check=True).stdout)


def pixel_iou(region, centres, radius):
    """IoU of the discs with the target's pixels (world x = column + 0.5, y = -(row + 0.5))."""
    rows, columns = np.mgrid[0:region.shape[0], 0:region.shape[1]]
    x, y = columns + 0.5, -(rows + 0.5)
    discs = np.zeros_like(region)
    for cx, cy in centres:
        discs |= (x - cx) ** 2 + (y - cy) ** 2 <= radius * radius
    return (discs & region).sum() / (discs | region).sum()


def resample(points, n):
    """`n` points of the polyline, equally far apart along it, its ends included."""
    cumulative = np.concatenate([[0.0], np.cumsum([math.dist(a, b) for a, b in zip(points, points[1:])])])
    result = []
    for s in np.linspace(0.0, cumulative[-1], n):
        i = int(min(len(points) - 2, max(0, np.searchsorted(cumulative, s) - 1)))
        t = (s - cumulative[i]) / max(1e-9, cumulative[i + 1] - cumulative[i])
        (ax, ay), (bx, by) = points[i], points[i + 1]
        result.append((ax + t * (bx - ax), ay + t * (by - ay)))
    return result


def trails(graph):
    """The centreline's strokes as trails that walk no stroke twice: each from a node of odd
    degree (or any) on along the straightest unused stroke until none is left at its node."""
    strokes = [(e["from"], e["to"], e["points"]) for e in graph["edges"]]
    unused = set(range(len(strokes)))

    def heading(points):
        (ax, ay), (bx, by) = points[-2], points[-1]
        return math.atan2(by - ay, bx - ax)

    def degree(node):
        return sum((a == node) + (b == node) for i, (a, b, _) in enumerate(strokes) if i in unused)

    result = []
    while unused:
        nodes = [n for i in sorted(unused) for n in strokes[i][:2]]
        node = next((n for n in nodes if degree(n) % 2 == 1), nodes[0])
        walk = None
        while True:
            here = [i for i in sorted(unused) if node in strokes[i][:2]]
            if not here:
                break
            oriented = {i: strokes[i][2] if strokes[i][0] == node else strokes[i][2][::-1] for i in here}
            if walk is None:
                i = here[0]
            else:
                h = heading(walk)
                i = min(here, key=lambda i: abs((heading(oriented[i][:2]) - h + math.pi) % (2 * math.pi) - math.pi))
            unused.discard(i)
            walk = oriented[i] if walk is None else walk + oriented[i][1:]
            node = strokes[i][1] if strokes[i][0] == node else strokes[i][0]
        result.append(walk)
    return result


def drop_crowded_ends(chains, pitch):
    """Drops chain ends closer than 0.75 pitch to a cell of another chain or a non-neighbour of
    their own: two cells cannot share a place."""
    dropped = True
    while dropped:
        dropped = False
        for c, chain in enumerate(chains):
            for end in (0, len(chain) - 1):
                if len(chain) < 2:
                    continue
                others = [q for d, other in enumerate(chains) if d != c for q in other]
                others += [q for k, q in enumerate(chain) if abs(k - end) > 1]
                if any(math.dist(chain[end], q) < 0.75 * pitch for q in others):
                    chain.pop(end)
                    dropped = True
                    break
    return chains


PITCHES_STROKE_WIDTHS = (0.8, 0.9, 1.0, 1.1, 1.2)


def several_chains(png, region, stroke_width):
    """(best IoU, chains, cells) of one chain per trail."""
    walks = trails(describe(png)["centreline"])
    best = (0.0, len(walks), 0)
    for widths in PITCHES_STROKE_WIDTHS:
        pitch = widths * stroke_width
        chains = [resample(w, max(2, round(polyline_length(w) / pitch) + 1)) for w in walks]
        cells = [c for chain in drop_crowded_ends(chains, pitch) for c in chain]
        for radius in RADII_PITCH:
            best = max(best, (pixel_iou(region, cells, radius * pitch), len(walks), len(cells)))
    return best


def one_chain(png, region, counts):
    """(best IoU, cells) of one chain along the design's walk, at each of `counts` cells."""
    best = (0.0, 0)
    for n in counts:
        cells = describe(png, n)["cells"]
        for radius in RADII_PITCH:
            best = max(best, (pixel_iou(region, cells["centers"], radius * cells["pitch"]), n))
    return best


def doubled_shares():
    """(target, doubled share, best layout ceiling IoU, verified IoU, met) of every designed
    target of docs/corpus.json."""
    corpus = json.load(open("docs/corpus.json"))
    result = []
    for row in corpus["rows"]:
        if row["outcome"] != "designed":
            continue
        png = f"targets/corpus/{row['target']}.png"
        target = describe(png)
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


def several_chains_table():
    from PIL import Image

    corpus = json.load(open("docs/corpus.json"))
    print("\n| target | one chain: IoU, cells | one chain per trail: IoU, chains, cells |")
    print("|---|---|---|")
    results = []
    for row in corpus["rows"]:
        if row["outcome"] != "designed" or not row["path"]["retraced_strokes"]:
            continue
        png = f"targets/corpus/{row['target']}.png"
        region = np.array(Image.open(png).convert("L")) < 128
        n = row["cells"]
        one = one_chain(png, region, range(max(3, n - 2), n + 3))
        several = several_chains(png, region, describe(png)["stroke_width"])
        results.append((one[0], several[0]))
        print(f"| {row['target']} | {one[0]:.3f}, {one[1]} | {several[0]:.3f}, {several[1]}, {several[2]} |")
    for label, k in (("one chain", 0), ("one chain per trail", 1)):
        values = [r[k] for r in results]
        print(f"\n{label}: median IoU {statistics.median(values):.3f}; at least 0.75: "
              f"{sum(v >= 0.75 for v in values)}, at least 0.70: {sum(v >= 0.7 for v in values)} "
              f"of {len(values)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--corpus", action="store_true", help="also the corpus's doubled shares")
    parser.add_argument(
        "--several-chains", action="store_true", help="also one chain per trail (Pillow)"
    )
    args = parser.parse_args()
    print("| cell radius (pitches) | share of the strokes doubled | best IoU | at stroke width (pitches) |")
    print("|---|---|---|---|")
    for radius, share, iou, width in strip_bound():
        print(f"| {radius} | {share:.1f} | {iou:.3f} | {width:.2f} |")
    if args.several_chains:
        several_chains_table()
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
