"""numpy targets: a boolean image and an (n, 2) array of points are the targets of the same
picture saved as a PNG and the same points saved as a JSON polyline."""
import json

import numpy as np
import pytest

import softfold
from conftest import without_timing


def l_image() -> np.ndarray:
    """An L, strokes 12 px wide, on a 64 x 72 image (True is the shape)."""
    image = np.zeros((72, 64), dtype=bool)
    image[6:66, 8:20] = True
    image[54:66, 8:58] = True
    return image


def test_a_boolean_image_is_the_target_of_its_png(cli, tmp_path):
    plt = pytest.importorskip("matplotlib.pyplot")
    png = tmp_path / "l.png"
    # Black on white: True is 0 (black) under the grey colour map.
    plt.imsave(png, (~l_image()).astype(float), cmap="gray", vmin=0.0, vmax=1.0)
    cli("design", str(png), "--predict-only", "--out", str(tmp_path / "cli"))
    from_png = (tmp_path / "cli" / "prediction.json").read_text()
    from_array = softfold.predict(l_image(), name=str(png))
    assert without_timing(from_array.to_json()) == without_timing(from_png)
    # The design found an L: a chain that turns once, by about a right angle.
    turning = [t["predicted_deg"] for t in from_array.report["turning"]]
    assert 60 < max(abs(t) for t in turning) < 120


def test_points_are_the_target_of_their_json_polyline(cli, tmp_path):
    # An open arc of a quarter circle, 40 units in radius.
    theta = np.linspace(0.0, np.pi / 2, 30)
    points = np.column_stack([40 * np.cos(theta), 40 * np.sin(theta)])
    path = tmp_path / "arc.json"
    path.write_text(json.dumps({"points": points.tolist()}))
    cli("design", str(path), "--predict-only", "--cells", "8", "--out", str(tmp_path / "cli"))
    from_file = (tmp_path / "cli" / "prediction.json").read_text()
    from_array = softfold.predict(points, cells=8, name=str(path))
    assert without_timing(from_array.to_json()) == without_timing(from_file)
    assert from_array.centers_target.shape == (from_array.cells, 2)


def test_a_boolean_image_of_two_shapes_is_a_chain_each():
    image = np.zeros((40, 40), dtype=bool)
    image[5:15, 5:35] = True
    image[25:35, 5:35] = True
    prediction = softfold.predict(image)
    assert isinstance(prediction, softfold.Assembly)
    assert [c["shape"] for c in prediction.chains] == ["image#1", "image#2"]
