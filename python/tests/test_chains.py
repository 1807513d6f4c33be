"""Several chains from Python: a picture of two shapes designed a chain each equals the command
line's design.json of several chains, as a path and as a boolean image, and `chains=K` is
`--chains K`."""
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
    """A report of several chains without its timing blocks, the assembly's and every chain's."""

    def strip(value):
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k != "timing"}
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
    # The corpus's sans H, cut into at most three chains by the fold table alone.
    h = str(ROOT / "targets" / "corpus" / "sans-H.png")
    cli("design", h, "--chains", "3", "--predict-only", "--out", str(tmp_path / "cli"))
    prediction = softfold.predict(h, chains=3)
    written = (tmp_path / "cli" / "prediction.json").read_text()
    assert without_timing(prediction.to_json()) == without_timing(written)
    assert len(prediction.chains) == 3 and prediction.report["chains_max"] == 3
    # One chain asked of a one-shape target stays the one-chain format.
    assert isinstance(softfold.predict(h), softfold.Prediction)


def test_what_several_chains_refuse_is_a_value_error():
    with pytest.raises(ValueError, match="1 to 32"):
        softfold.predict("L", chains=33)
    with pytest.raises(ValueError, match="robustness"):
        softfold.design("EPFL", robustness=2)
    with pytest.raises(ValueError, match="paper model"):
        softfold.predict("EPFL", model="hardware")
    assert "EPFL" in softfold.targets()
