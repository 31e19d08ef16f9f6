"""Vision bindings: the same corners as `avsa vision --json`, maps as float32 arrays without
copies, geometry of a drawn square, stereo as `avsa vision --stereo`, argument checks."""
from __future__ import annotations

import numpy as np
import pytest

import avsa
from conftest import ROOT, avsa_cli, read_json


def square_image(size=(120, 160), corners=((40, 30), (100, 90))):
    """A white axis-aligned square (corner pixels inclusive) on black, RGB."""
    img = np.zeros((*size, 3), np.uint8)
    (x0, y0), (x1, y1) = corners
    img[y0:y1 + 1, x0:x1 + 1] = 255
    return img


def test_corners_equal_the_cli(rendered, scratch):
    out = scratch / "v.json"
    r = avsa_cli("vision", rendered["left"], "--json", out)
    assert r.status == 0, r.output
    cli = read_json(out)["corners"]
    image = avsa.read_image(str(rendered["left"]))
    result = avsa.CellModel().process(image)
    corners = result.corners
    assert corners.dtype.names == ("x", "y", "strength", "scale")
    assert len(cli) > 0
    assert len(corners) == len(cli)
    for ours, theirs in zip(corners, cli):  # exact: the same doubles, written round-trip
        assert (ours["x"], ours["y"], ours["strength"], ours["scale"]) == (
            theirs["x"], theirs["y"], theirs["strength"], theirs["scale"])


def test_square_corners_maps_and_graph():
    img = square_image()
    model = avsa.CellModel()
    result = model.process(img, per_scale=True)
    h, w = img.shape[:2]
    for m in (result.c_avg, result.e_avg, *result.c_per_scale, *result.e_per_scale):
        assert m.dtype == np.float32 and m.shape == (h, w)
    assert len(result.c_per_scale) == 4 and len(result.e_per_scale) == 4
    # Maps are views of the C++ result, not copies: two reads share their memory.
    assert np.shares_memory(result.c_avg, result.c_avg)
    assert not result.c_avg.flags.owndata
    # One corner within 2 px of each of the square's four corners (the step between pixel
    # 40 and 39 lies at 39.5).
    expected = np.array([(39.5, 29.5), (100.5, 29.5), (100.5, 90.5), (39.5, 90.5)])
    pts = np.stack([result.corners["x"], result.corners["y"]], axis=1)
    assert np.all(result.corners["strength"] >= model.corner_threshold)
    for e in expected:
        assert np.min(np.linalg.norm(pts - e, axis=1)) < 2.0
    # C_avg is strongest on the edges: the middle of the top edge beats the square's centre.
    assert result.c_avg[30, 70] > 10 * max(result.c_avg[60, 70], 1e-3)
    graph = avsa.extract_graph(result, model)
    polys = graph.polygons
    assert len(polys) == 1 and polys[0].shape == (4, 2)
    for e in expected:
        assert np.min(np.linalg.norm(polys[0] - e, axis=1)) < 2.0


def test_grey_images_and_argument_errors():
    model = avsa.CellModel(colour=False)
    grey = square_image()[:, :, 0].copy()
    assert len(model.process(grey).corners) >= 4
    with pytest.raises(ValueError, match=r"^image: expected an \(h, w, 3\) or \(h, w\) uint8 array, got float32 array of shape \(120, 160, 3\)"):
        model.process(square_image().astype(np.float32))
    with pytest.raises(ValueError, match=r"^image: .*shape \(120, 160, 4\)"):
        model.process(np.zeros((120, 160, 4), np.uint8))
    with pytest.raises(ValueError, match=r"^image: .*got list"):
        model.process([[1, 2], [3, 4]])
    with pytest.raises(ValueError, match="unknown parameter 'sigma'"):
        avsa.CellModel(sigma=3)
    with pytest.raises(avsa.AvsaError, match="orientations"):
        avsa.CellModel(orientations=0)
    # A non-contiguous view is accepted (copied to C order first) and gives the same corners.
    wide = np.zeros((120, 320, 3), np.uint8)
    wide[:, ::2] = square_image()
    view = wide[:, ::2]
    assert not view.flags.c_contiguous
    a = avsa.CellModel().process(view).corners
    b = avsa.CellModel().process(square_image()).corners
    assert np.array_equal(a, b)


def test_stereo_equals_the_cli_and_recognises_the_violin(rendered, scratch):
    out = scratch / "stereo.json"
    r = avsa_cli("vision", "--stereo", rendered["left"], rendered["right"], "--cameras",
                 rendered["cameras"], "--json", out)
    assert r.status == 0, r.output
    cli = read_json(out)
    left = avsa.read_image(str(rendered["left"]))
    right = avsa.read_image(str(rendered["right"]))
    ours = avsa.stereo_objects(left, right, str(rendered["cameras"]))
    assert ours == cli
    # The violin's plate: centre (27, -38, 183) cm in the report frame, its face 0.5 cm nearer.
    (obj,) = ours["objects"]
    assert obj["has_depth"]
    x, y, z = obj["centre_report_cm"]
    assert abs(z - 182.5) < 0.02 * 182.5 and abs(x - 27) < 1 and abs(y + 38) < 1
    # The cameras given as a dict (the file's content) give the same result.
    assert avsa.stereo_objects(left, right, read_json(rendered["cameras"])) == cli
    with pytest.raises(avsa.AvsaError, match="cameras: expected a list"):
        avsa.stereo_objects(left, right, {"cameras": 3})
    with pytest.raises(ValueError, match=r"^right: expected"):
        avsa.stereo_objects(left, right[:, :, 0].copy(), str(rendered["cameras"]))


def test_graph_matching_against_a_learned_model(scratch):
    # A model learned from a clean square by the CLI is recognised in a larger, shifted square.
    import matplotlib.image

    matplotlib.image.imsave(scratch / "sq.png", square_image())
    r = avsa_cli("shape", "learn", scratch / "sq.png", "--name", "square", "--out",
                 scratch / "square.yaml")
    assert r.status == 0, r.output
    model = avsa.load_object_model(str(scratch / "square.yaml"))
    assert model.name == "square" and model.vertices.shape[1] == 2
    cm = avsa.CellModel()
    img = square_image(size=(160, 200), corners=((60, 40), (140, 120)))
    graph = avsa.extract_graph(cm.process(img), cm)
    found = avsa.recognise(graph, [model])
    assert len(found) == 1 and found[0]["model"] == "square"
    expected = np.array([(59.5, 39.5), (140.5, 39.5), (140.5, 120.5), (59.5, 120.5)])
    for e in expected:
        assert np.min(np.linalg.norm(found[0]["corners"] - e, axis=1)) < 2.0
    with pytest.raises(avsa.AvsaError, match="nonexistent"):
        avsa.load_object_model(str(ROOT / "nonexistent.yaml"))


def test_an_image_too_large_for_the_cell_model_is_refused_before_its_buffers():
    """10000 x 10000 needs tens of GB of buffers: refused from the size alone (docs/vision.md,
    "Limits"), in a fresh process whose peak memory stays that of the image and the start-up."""
    import subprocess
    import sys
    code = (
        "import numpy as np, avsa\n"
        "image = np.zeros((10000, 10000), np.uint8)\n"
        "try:\n"
        "    avsa.CellModel(colour=False).process(image)\n"
        "    print('accepted')\n"
        "except avsa.AvsaError as e:\n"
        "    print(e)\n"
        # VmHWM: this process image's peak (ru_maxrss would carry the forking parent's over exec)
        "print(next(l.split()[1] for l in open('/proc/self/status') if l.startswith('VmHWM')))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    message, peak_kb = r.stdout.strip().splitlines()
    assert message.startswith("vision: image 10000x10000: the cell model's buffers would take ")
    assert "expected an image whose buffers fit in 12 GB" in message
    # numpy's zeros are not touched; the interpreter, numpy and avsa take about 100 MB.
    assert int(peak_kb) < 600 * 1024
