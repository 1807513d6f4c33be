#!/usr/bin/env python3
"""How many corpus targets any layout could meet, folded exactly (docs/corpus.md).

Run from the repository root after `cargo build --release`:

    python3 scripts/layout_ceilings.py [--most 20] [--softfold target/release/softfold]

For every PNG of targets/corpus/ it runs `softfold targets FILE --ceilings MOST --json` (the
layouts `softfold design` would plan for 3 to MOST cells, each scored as if the chain folded
exactly onto it) and prints how many targets have a layout meeting both tolerances among the
counts the design tries, among 3 to 16 cells and among 3 to MOST, and the targets with none
among the counts the design tries. Deterministic; about a minute.
"""
import argparse
import glob
import json
import subprocess


def ceilings(softfold, png, most):
    out = subprocess.run(
        [softfold, "targets", png, "--ceilings", str(most), "--json"],
        capture_output=True,
        check=True,
    ).stdout
    return json.loads(out)["layout_ceilings"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--most", type=int, default=20, help="most cells scored (default 20)")
    parser.add_argument("--softfold", default="target/release/softfold")
    args = parser.parse_args()
    files = sorted(glob.glob("targets/corpus/*.png"))
    tried_meet, most16_meet, most_meet, none_tried = 0, 0, 0, []
    for png in files:
        c = ceilings(args.softfold, png, args.most)
        tried = c["design_cell_counts"] or []
        meeting = [b["cells"] for b in c["by_count"] if b["meets_tolerances"]]
        name = png.rsplit("/", 1)[-1][: -len(".png")]
        if any(n in tried for n in meeting):
            tried_meet += 1
        else:
            none_tried.append(name)
        most16_meet += any(n <= 16 for n in meeting)
        most_meet += bool(meeting)
    total = len(files)
    print(f"targets with a layout meeting both tolerances, folded exactly, of {total}:")
    print(f"  among the cell counts the design tries: {tried_meet}")
    print(f"  among 3 to 16 cells: {most16_meet}")
    print(f"  among 3 to {args.most} cells: {most_meet}")
    print(f"none among the counts the design tries ({len(none_tried)}): {' '.join(none_tried)}")


if __name__ == "__main__":
    main()
