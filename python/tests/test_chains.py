"""Several chains from Python: a picture of two shapes designed a chain each equals the command
line's design.json of several chains, as a path and as a boolean image, and `chains=K` is
`--chains K`; simulating the design folds every chain as `softfold simulate design.json` does."""
import json

import numpy as np
import pytest

import softfold
from conftest import ROOT, SMALL


def two_bars() -> np.ndarray:
    """Two bars, 20 px thick, on a 160 x 120 image (True is the shape): two shapes."""
    image = np.zeros((120, 160), dtype=bool)
    image[10:30, 10:100] = True
    image[80:100, 40:130] = True
    return image


def without_timing(text: str):
    """A report of several chains without its timing, the assembly's and every chain's."""

    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in ("timing", "wall_s")}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return strip(json.loads(text))


@pytest.fixture(scope="module")
def two_png(tmp_path_factory):
    plt = pytest.importorskip("matplotlib.pyplot")
    path = tmp_path_factory.mktemp("two") / "two.png"
    # Black on white: True is 0 (black) under the grey colour map.
    plt.imsave(path, (~two_bars()).astype(float), cmap="gray", vmin=0.0, vmax=1.0)
    return path


def test_two_shapes_are_designed_as_the_cli_designs_them(two_png, cli, tmp_path):
    stages = []
    config = dict(SMALL, max_cells=8)
    design = softfold.design(
        str(two_png), config=config, progress=lambda *report: stages.append(report)
    )
    small = tmp_path / "small.json"
    small.write_text(json.dumps(config))
    cli("design", str(two_png), "--config", str(small), "--out", str(tmp_path / "cli"))
    written = (tmp_path / "cli" / "design.json").read_text()
    assert isinstance(design, softfold.Assembly)
    assert without_timing(design.to_json()) == without_timing(written)
    assert len(design.chains) == 2 and design.report["chains_max"] == 2
    assert design.cells == sum(len(c["cells"]) for c in design.chains)
    assert design.iou == design.report["verification"]["iou"]
    assert [s["cells"] for s in design.sequences()] == [c["cells"] for c in design.chains]
    # Both chains were searched and verified, one after the other.
    assert [s[0] for s in stages].count("verification") >= 2
    # A chain's own sequence folds.
    fold = softfold.simulate(design.sequences()[0], membrane_bodies=32, substeps=1)
    assert fold.centers.shape == (len(design.chains[0]["cells"]), 2)


def test_a_boolean_image_of_two_shapes_is_its_png(two_png, cli, tmp_path):
    cli("design", str(two_png), "--predict-only", "--out", str(tmp_path / "cli"))
    from_png = (tmp_path / "cli" / "prediction.json").read_text()
    from_array = softfold.predict(two_bars(), name=str(two_png))
    assert isinstance(from_array, softfold.Assembly) and from_array.predicted_only
    assert without_timing(from_array.to_json()) == without_timing(from_png)


def test_chains_k_is_the_cli_chains_k(cli, tmp_path):
    # The corpus's sans H, cut into at most three chains by the fold table alone: three (two, at
    # 3 N, would overlap by half a pitch).
    h = str(ROOT / "targets" / "corpus" / "sans-H.png")
    cli("design", h, "--chains", "3", "--predict-only", "--out", str(tmp_path / "cli"))
    prediction = softfold.predict(h, chains=3)
    written = (tmp_path / "cli" / "prediction.json").read_text()
    assert without_timing(prediction.to_json()) == without_timing(written)
    assert len(prediction.chains) == 3 and prediction.report["chains_max"] == 3
    # One chain asked of a one-shape target stays the one-chain format.
    assert isinstance(softfold.predict(h), softfold.Prediction)


def test_an_assemblys_copies_are_the_clis(two_png, cli, tmp_path):
    config = dict(SMALL, max_cells=8)
    design = softfold.design(str(two_png), config=config, robustness=2)
    small = tmp_path / "small.json"
    small.write_text(json.dumps(config))
    out = tmp_path / "cli"
    cli("design", str(two_png), "--config", str(small), "--robustness", "2", "--out", str(out))
    written = json.loads((out / "design.json").read_text())["robustness"]
    assert design.report["robustness"] == written
    simulated = written["simulated"]
    assert len(simulated["per_copy"]) == 2 and len(simulated["per_copy"][0]["draws"]) == 2
    assert design.robustness_fraction == simulated["within_fraction"]
    assert design.success_estimate == written["estimate"]["within_fraction"]


def test_what_several_chains_refuse_is_a_value_error():
    with pytest.raises(ValueError, match="1 to 32"):
        softfold.predict("L", chains=33)
    with pytest.raises(ValueError, match="perturbed copies"):
        softfold.design("EPFL", robustness=10**9)
    with pytest.raises(ValueError, match="paper model"):
        softfold.predict("EPFL", model="hardware")
    assert "EPFL" in softfold.targets()


@pytest.fixture(scope="module")
def two_design(two_png, cli, tmp_path_factory):
    """The command line's small design of the two bars (a chain each, of at most 8 cells)."""
    work = tmp_path_factory.mktemp("two-design")
    small = work / "small.json"
    small.write_text(json.dumps(dict(SMALL, max_cells=8)))
    cli("design", str(two_png), "--config", str(small), "--out", str(work / "cli"))
    return work / "cli" / "design.json"


def test_an_assembly_folds_as_the_cli_folds_it(two_design, cli, tmp_path):
    written = tmp_path / "sim.json"
    cli("simulate", str(two_design), "--out", str(written))
    stages = []
    folded = softfold.simulate(
        str(two_design), jobs=2, progress=lambda *report: stages.append(report)
    )
    assert isinstance(folded, softfold.AssemblyFold)
    assert without_timing(folded.to_json()) == without_timing(written.read_text())
    design = softfold.Assembly(two_design.read_text())
    # Every chain folded, each into its own cells, and laid where the assembly lays it.
    assert len(folded.folds) == len(design.chains) == 2
    assert folded.pieces == [c["piece"] for c in design.chains]
    for fold, chain, centres in zip(folded.folds, design.chains, folded.centers_target):
        assert fold.settled and fold.centers.shape == (len(chain["cells"]), 2)
        assert fold.steps == chain["verification"]["steps"], "folds as designed"
        assert np.abs(centres - np.array(chain["placed"]["centers_target"])).max() < 1e-6
    # Folded as designed, the assembly scores as the design's verification did.
    assert folded.not_scored is None
    assert folded.iou == pytest.approx(design.iou, abs=1e-9)
    assert folded.hausdorff_pitch == pytest.approx(design.hausdorff_pitch, abs=1e-9)
    assert folded.within_tolerances == design.within_tolerances
    assert [s[0] for s in stages] and {s[0] for s in stages} == {"fold"}
    # The Assembly object and its dict fold alike, named for what they are; one job alike too.
    from_object = without_timing(softfold.simulate(design, jobs=1).to_json())
    from_dict = without_timing(softfold.simulate(design.report).to_json())
    assert from_object.pop("input") == "<assembly of " + design.report["target"]["name"] + ">"
    assert from_dict.pop("input") == "<sequence>"
    expected = without_timing(folded.to_json())
    expected.pop("input")
    assert from_object == expected and from_dict == expected


def test_a_prediction_of_two_unnamed_shapes_folds_unscored():
    # A boolean image is named "image", which names no target to load again and score against.
    prediction = softfold.predict(two_bars(), config=dict(SMALL, max_cells=8))
    folded = softfold.simulate(prediction, membrane_bodies=32, substeps=1)
    assert len(folded.folds) == 2 and folded.iou is None
    assert "cannot be loaded" in folded.not_scored and folded.centers_target == []


def test_a_chain_missing_its_cells_is_a_value_error(two_design):
    design = json.loads(two_design.read_text())
    del design["chains"][1]["cells"]
    with pytest.raises(ValueError, match="chain 2: .*missing field `cells`"):
        softfold.simulate(design)
    with pytest.raises(ValueError, match="jobs must be"):
        softfold.simulate(two_design, jobs=0)
