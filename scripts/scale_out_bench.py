#!/usr/bin/env python3
"""Dask batches against serial runs on this machine (docs/scale-out.md).

    python scripts/scale_out_bench.py [--levels 3] [--targets L,arc,s-curve,ring]

Times three ways of running the same work, in one run so that they are compared as ratios:
serial on one thread (jobs=1), serial on all cores (the library's own threads, jobs=None), and
one task per item on a LocalCluster of 2 worker processes of 1 thread each (jobs=1 in every
task). The work: the fold table of one magnet force (1.5 N) at `--levels` pressure constants per
cell, and the designs of `--targets`. Checks that every way gives the same results, and prints a
markdown table.
"""
import argparse
import json
import time

import softfold


def without_timing(text):
    report = json.loads(text)
    report.pop("timing", None)
    return report


def timed(call):
    started = time.perf_counter()
    result = call()
    return time.perf_counter() - started, result


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--levels", type=int, default=3)
    parser.add_argument("--targets", default="L,arc,s-curve,ring")
    args = parser.parse_args()
    targets = args.targets.split(",")
    from distributed import Client, LocalCluster

    rows = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None) as cluster, Client(cluster) as client:
        client.run(lambda: __import__("softfold"))  # workers import the package before timing
        runs = softfold._softfold.table_runs([1.5], args.levels)
        work = f"fold table, 1.5 N, {args.levels} levels ({runs} folds)"
        one, t1 = timed(lambda: softfold.characterize_table([1.5], args.levels, jobs=1))
        both, t2 = timed(lambda: softfold.characterize_table([1.5], args.levels))
        dask, t3 = timed(lambda: softfold.characterize_table([1.5], args.levels, client=client))
        assert t1 == t2 == t3, "the tables differ"
        rows.append((work, one, both, dask))
        work = f"design_many of {', '.join(targets)}"
        one, d1 = timed(lambda: softfold.design_many(targets, jobs=1))
        both, d2 = timed(lambda: softfold.design_many(targets))
        dask, d3 = timed(lambda: softfold.design_many(targets, client, jobs=1))
        same = [without_timing(d.to_json()) for d in d1]
        assert same == [without_timing(d.to_json()) for d in d2] == [without_timing(d.to_json()) for d in d3], "the designs differ"
        rows.append((work, one, both, dask))
    print("| work | serial, 1 thread (s) | serial, 2 threads (s) | Dask, 2 workers x 1 thread (s) | Dask vs 1 thread | Dask vs 2 threads |")
    print("|---|---|---|---|---|---|")
    for work, one, both, dask in rows:
        print(f"| {work} | {one:.1f} | {both:.1f} | {dask:.1f} | {one / dask:.2f} x | {both / dask:.2f} x |")
    print("results identical in all three ways: yes")


if __name__ == "__main__":
    main()
