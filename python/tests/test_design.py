"""softfold.design, predict and simulate against the command line, and their errors."""
import json
import os
import signal
import threading

import numpy as np
import pytest

import softfold
from conftest import SMALL, without_timing


@pytest.fixture(scope="module")
def designed_l():
    stages = []
    design = softfold.design(
        "L", config=SMALL, robustness=2, progress=lambda *report: stages.append(report)
    )
    return design, stages


def test_design_equals_the_cli_design_json(designed_l, cli, small_config, tmp_path):
    design, _ = designed_l
    cli("design", "L", "--config", str(small_config), "--robustness", "2", "--out", str(tmp_path))
    written = (tmp_path / "design.json").read_text()
    assert without_timing(design.to_json()) == without_timing(written)
    # Byte for byte too, once the timing block is set aside: the same serializer wrote both.
    strip = lambda text: text[: text.index('"timing"')]  # noqa: E731
    assert strip(design.to_json()) == strip(written)


def test_design_attributes_read_design_json(designed_l):
    design, stages = designed_l
    report = json.loads(design.to_json())
    assert design.iou == report["verification"]["iou"]
    assert design.hausdorff_pitch == report["verification"]["hausdorff_pitch"]
    assert 0.0 < design.iou <= 1.0 and design.hausdorff_pitch >= 0.0
    assert design.centers_target.shape == (design.cells, 2)
    assert design.softness_m_per_n.shape == (design.cells,)
    assert np.all(design.softness_m_per_n > 0)
    assert design.sequence() == {
        k: report[k] for k in ("cells", "magnet_force_n", "sim") if k in report
    }
    assert design.robustness_fraction == report["robustness"]["simulated"]["within_fraction"]
    assert design.success_estimate == report["robustness"]["estimate"]["fraction"]
    assert len(design.perturbed_sequences()) == 2
    # Progress: the search in generations, screening and verification in folds, then the
    # copies, each counted up to its total, in that order.
    order = [s[0] for s in stages]
    assert order.index("search") < order.index("screening") < order.index("verification")
    assert order.index("verification") < order.index("robustness")
    last = {stage: (done, total) for stage, done, total in stages}
    assert last["search"] == (SMALL["generations"], SMALL["generations"])
    assert last["verification"][0] == last["verification"][1] >= 1
    assert last["robustness"] == (2, 2)


def test_simulating_the_design_folds_it_as_the_cli_does(designed_l, cli, tmp_path):
    design, _ = designed_l
    seq = tmp_path / "seq.json"
    seq.write_text(json.dumps(design.sequence()))
    # A coarse membrane and one substep: the overrides of `softfold simulate`, and a quick fold.
    coarse = dict(membrane_bodies=32, substeps=1)
    cli("simulate", str(seq), "--membrane-bodies", "32", "--substeps", "1", "--out", str(tmp_path / "result.json"))
    fold = softfold.simulate(str(seq), **coarse)
    assert without_timing(fold.to_json()) == without_timing((tmp_path / "result.json").read_text())
    assert fold.report["sequence"]["sim"]["membrane_bodies"] == 32
    # In memory, the same fold: the design's sequence, read from design.json.
    in_memory = softfold.simulate(design, **coarse)
    assert np.array_equal(in_memory.centers, fold.centers)
    assert fold.turning_deg.shape == (design.cells - 2,)
    assert fold.contact_fraction.shape == (design.cells - 1,)
    assert np.all((fold.contact_fraction >= 0) & (fold.contact_fraction <= 1.5))


def test_a_design_pickles_to_itself(designed_l):
    import pickle

    design, _ = designed_l
    again = pickle.loads(pickle.dumps(design))
    assert again == design and again.to_json() == design.to_json()


def test_prediction_equals_the_cli_prediction_json(cli, tmp_path):
    prediction = softfold.predict("L")
    cli("design", "L", "--predict-only", "--out", str(tmp_path))
    assert without_timing(prediction.to_json()) == without_timing(
        (tmp_path / "prediction.json").read_text()
    )
    assert prediction.within_tolerances == prediction.report["within_tolerances"]


def test_a_hardware_prediction_equals_the_cli_one(cli, tmp_path):
    # The twin's own fold table predicts it: not the paper model's design of L.
    prediction = softfold.predict("L", model="hardware")
    cli("design", "L", "--predict-only", "--model", "hardware", "--out", str(tmp_path))
    assert without_timing(prediction.to_json()) == without_timing(
        (tmp_path / "prediction.json").read_text()
    )
    assert prediction.report["parameters"]["sim"]["model"] == "hardware"
    assert prediction.to_json() != softfold.predict("L").to_json()


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: softfold.design("no-such-target"), "unknown target"),
        (lambda: softfold.predict("L", cells=2), "max_cells must be at least 3"),
        (lambda: softfold.predict("L", softness="squishy"), "softness must be"),
        (lambda: softfold.predict("L", config={"generatoins": 3}), "unknown field"),
        (lambda: softfold.design("L", robustness=10**9), "perturbed copies"),
        (lambda: softfold.design(np.zeros((8, 8), dtype=bool)), "no shape"),
        (lambda: softfold.design(np.array([[0.0, 0.0], [np.nan, 1.0]])), "finite"),
        (lambda: softfold.design(np.zeros((3, 3, 3))), "a target is"),
        (lambda: softfold.simulate({"cells": []}), "no cells"),
        (lambda: softfold.simulate("/no/such/seq.json"), "/no/such/seq.json"),
        (lambda: softfold.entropy(np.zeros((4, 2)), bins_deg=0.0), "bins_deg"),
        (lambda: softfold.predict("L", jobs=0), "jobs must be"),
        (lambda: softfold.predict("L", model="wood"), "model must be"),
    ],
)
def test_bad_input_raises_value_error_with_the_librarys_message(call, message):
    with pytest.raises(ValueError) as error:
        call()
    assert message in str(error.value)
    assert "\n" not in str(error.value)


def test_progress_exception_stops_the_call():
    class Stop(Exception):
        pass

    def progress(stage, done, total):
        if done == 2:
            raise Stop(stage)

    with pytest.raises(Stop, match="search"):
        softfold.predict("L", progress=progress)


def test_ctrl_c_interrupts_a_design():
    # SIGINT to this process a moment into a full design of E (a minute's work): the call
    # raises KeyboardInterrupt instead of returning a design.
    # Python's own handler, whatever this process inherited: started in the background by a
    # shell without job control, it ignores SIGINT, and Ctrl-C would never reach it.
    inherited = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(1.0, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            softfold.design("E")
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, inherited)


def test_targets_and_entropy():
    builtins = softfold.targets()
    assert {"E", "P", "F", "L"} <= set(builtins) and all(builtins.values())
    # A closed square turns by 90 deg at each of its four corners: one bin, no entropy.
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    h = softfold.entropy(square, closed=True)
    assert h.bits == 0.0 and np.allclose(h.turning_angles_deg, 90.0)
    # Turns of +45 and -45 deg, equally often: one bit.
    zigzag = np.array([[0, 0], [1, 0], [2, 1], [3, 1], [4, 2], [5, 2]], dtype=float)
    assert softfold.entropy(zigzag).bits == pytest.approx(1.0)
