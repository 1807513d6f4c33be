"""Batches on a Dask cluster: one task per design, fold or fold-table entry.

Without a client every item runs here, one after the other; with a ``dask.distributed`` client
(a LocalCluster on a laptop, dask-jobqueue on a Slurm cluster) every item is one task. Either
way the results are the same, in the same order: each item is the same library call with the
same inputs and seed, whose results do not depend on where or on how many threads it runs.
"""
from __future__ import annotations

import functools
import os
import tempfile
from typing import Any, Callable, Iterable, List, Optional, Sequence

from . import _softfold
from .api import Design, Fold, Progress, SequenceLike, design, simulate

#: The fold table's default magnet forces, N: those ``softfold characterize table`` sweeps and
#: the shipped table holds (the design's forces and 10 % either side of each).
TABLE_FORCES_N = tuple(_softfold.TABLE_FORCES_N)
#: The fold table's default pressure-constant levels per cell.
TABLE_LEVELS = 8


def _map(
    call: Callable[[Any], Any],
    items: Sequence[Any],
    client: Any,
    progress: Optional[Progress],
    stage: str,
) -> List[Any]:
    """`call` on every item, here or one task each on `client`, results in the items' order."""
    total = len(items)
    if client is None:
        results = []
        for done, item in enumerate(items, 1):
            results.append(call(item))
            if progress is not None:
                progress(stage, done, total)
        return results
    # Not pure: two equal items are two tasks, as they are two calls without a client.
    futures = client.map(call, items, pure=False)
    if progress is not None:
        from distributed import as_completed

        for done, _ in enumerate(as_completed(futures), 1):
            progress(stage, done, total)
    return client.gather(futures)


def design_many(
    targets: Iterable[Any],
    client: Any = None,
    *,
    progress: Optional[Progress] = None,
    **kw: Any,
) -> List[Design]:
    """Designs every target (``design``'s keywords apply to each), one task per target on
    `client` if given, here otherwise; the same Designs in the same order either way.
    ``progress(stage, done, total)`` is called as designs finish ("designs")."""
    return _map(functools.partial(design, **kw), list(targets), client, progress, "designs")


def simulate_many(
    sequences: Iterable[SequenceLike],
    client: Any = None,
    *,
    progress: Optional[Progress] = None,
    **kw: Any,
) -> List[Fold]:
    """Folds every sequence (``simulate``'s keywords apply to each), one task per sequence on
    `client` if given, here otherwise; the same Folds in the same order either way. A path is
    read where its task runs. ``progress(stage, done, total)`` is called as folds finish
    ("folds")."""
    return _map(functools.partial(simulate, **kw), list(sequences), client, progress, "folds")


def _table_fold(index: int, forces: List[float], levels: int, backend: str) -> tuple:
    return _softfold.table_fold_at(forces, levels, index, backend=backend)


def characterize_table(
    forces: Sequence[float] = TABLE_FORCES_N,
    levels: int = TABLE_LEVELS,
    *,
    backend: str = "fast",
    client: Any = None,
    out: Optional[str] = None,
    jobs: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> str:
    """The fold table (``softfold characterize table --forces F --levels L``): its three-cell
    folds run one task each on `client` if given, else on this machine's threads (``jobs``).
    Returns the table's JSON, the bytes the command writes, and writes it to `out` if given
    (whole or not at all). ``progress(stage, done, total)`` is called per fold ("table")."""
    forces = [float(f) for f in forces]
    if client is None:
        text = _softfold.table(forces, levels, backend=backend, jobs=jobs, progress=progress)
    else:
        runs = _softfold.table_runs(forces, levels)
        call = functools.partial(_table_fold, forces=forces, levels=levels, backend=backend)
        folds = _map(call, list(range(runs)), client, progress, "table")
        text = _softfold.table_assemble(forces, levels, folds, backend=backend)
    if out is not None:
        _write_whole(out, text)
    return text


def _write_whole(path: str, text: str) -> None:
    """Writes `text` to `path` through a temporary file beside it, so that a failure leaves no
    partial file."""
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix=".softfold-", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise
