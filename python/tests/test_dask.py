"""Batches on Dask: a 2-worker LocalCluster (processes, loopback only) gives the serial results
in the serial order."""
import json

import numpy as np
import pytest

import softfold
from conftest import ROOT, SMALL, without_timing

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as cluster, distributed.Client(cluster) as client:
        yield client


def arc(n: int = 20) -> np.ndarray:
    theta = np.linspace(0.0, np.pi, n)
    return np.column_stack([30 * np.cos(theta), 30 * np.sin(theta)])


def test_design_many_on_a_cluster_equals_the_serial_results(client):
    targets = ["L", arc()]
    kw = dict(config=SMALL, cells=8, jobs=1)
    serial = softfold.design_many(targets, **kw)
    done = []
    on_cluster = softfold.design_many(targets, client, progress=lambda *p: done.append(p), **kw)
    assert [without_timing(d.to_json()) for d in on_cluster] == [
        without_timing(d.to_json()) for d in serial
    ]
    assert [d.report["target"]["name"] for d in on_cluster] == ["L", "points"]
    assert done[-1] == ("designs", 2, 2)


def test_simulate_many_on_a_cluster_equals_the_serial_results(client):
    prediction = softfold.predict("L", config=SMALL)
    sequences = [prediction.sequence(), prediction]
    serial = softfold.simulate_many(sequences, substeps=1, membrane_bodies=32)
    on_cluster = softfold.simulate_many(sequences, client, substeps=1, membrane_bodies=32)
    assert [without_timing(f.to_json()) for f in on_cluster] == [
        without_timing(f.to_json()) for f in serial
    ]


def test_the_fold_table_on_a_cluster_is_the_clis(client, cli, tmp_path):
    # The smallest table: one force, two levels, 16 three-cell folds.
    cli("characterize", "table", "--forces", "1.5", "--levels", "2", "--out", str(tmp_path / "cli.json"))
    text = softfold.characterize_table([1.5], 2, client=client, out=str(tmp_path / "dask.json"))
    assert text == (tmp_path / "cli.json").read_text() == (tmp_path / "dask.json").read_text()


def test_the_default_table_forces_are_the_shipped_tables():
    # characterize_table() with no forces makes the table the design reads, not a part of it.
    shipped = json.loads((ROOT / "data" / "fold_table.json").read_text())["magnet_forces_n"]
    assert list(softfold.scale.TABLE_FORCES_N) == shipped
