"""``python -m softfold table --dask SCHEDULER_ADDRESS``: the fold table on a Dask cluster.

The table is the one ``softfold characterize table`` makes serially, byte for byte.
"""
from __future__ import annotations

import argparse
import sys
import time
from typing import List, Optional

from .scale import TABLE_FORCES_N, TABLE_LEVELS, characterize_table


def _forces(text: str) -> List[float]:
    try:
        return [float(f) for f in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"magnet forces are numbers of N separated by commas, got {text!r}")


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m softfold", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    table = commands.add_parser("table", help="the fold table (softfold characterize table)")
    table.add_argument("--dask", metavar="SCHEDULER_ADDRESS", help="a Dask scheduler (tcp://host:8786); without it, this machine's threads")
    table.add_argument("--forces", type=_forces, default=list(TABLE_FORCES_N), help="magnet forces, N (default: the shipped table's, " + ",".join(f"{f:g}" for f in TABLE_FORCES_N) + ")")
    table.add_argument("--levels", type=int, default=TABLE_LEVELS, help="pressure-constant levels per cell (default 8)")
    table.add_argument("--backend", choices=["fast", "rapier"], default="fast")
    table.add_argument("--out", default="data/fold_table.json", help="where to write the table")
    args = parser.parse_args(argv)
    started = time.monotonic()
    client = None
    try:
        if args.dask:
            from distributed import Client

            client = Client(args.dask)
        characterize_table(args.forces, args.levels, backend=args.backend, client=client, out=args.out)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
    print(f"fold table written to {args.out} in {time.monotonic() - started:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
