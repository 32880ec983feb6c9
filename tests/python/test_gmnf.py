"""Tests of the Python module gmnf (modules/python), run by ctest (python_module).

Environment: PYTHONPATH with build/python, GMNF_BIN the gmnf executable."""
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import gmnf

GMNF_BIN = os.environ.get("GMNF_BIN", "gmnf")


def run_cli(*args):
    subprocess.run([GMNF_BIN, *map(str, args)], check=True, capture_output=True)


@pytest.fixture(scope="module")
def meshes(tmp_path_factory):
    """A generated fandisk (the truth) and a noisy copy, as files and arrays."""
    folder = tmp_path_factory.mktemp("meshes")
    truth = folder / "truth.ply"
    run_cli("generate", "fandisk", truth, "--faces", "3000")
    V, F = gmnf.read_mesh(str(truth))
    noisy_V, report = gmnf.add_noise(V, F, level=0.3, seed=5)
    noisy = folder / "noisy.ply"
    gmnf.write_mesh(str(noisy), noisy_V, F)
    return {"folder": folder, "truth": truth, "noisy": noisy, "V": V, "F": F, "noisy_V": noisy_V}


def test_denoise_equals_the_cli(meshes):
    out = meshes["folder"] / "cli_denoised.ply"
    run_cli("denoise", meshes["noisy"], out, "--normal-iterations", 5, "--sigma-r", 0.3, "--threads", 2)
    cli_V, cli_F = gmnf.read_mesh(str(out))
    V, F = gmnf.read_mesh(str(meshes["noisy"]))
    V2, report = gmnf.denoise(V, F, normal_iterations=5, sigma_r=0.3, threads=2)
    assert report["method"] == "guided"
    assert report["iterations"] == 5
    assert report["parameters"]["sigma_r"] == pytest.approx(0.3)
    np.testing.assert_array_equal(cli_F, F)
    difference = np.abs(V2 - cli_V).max()
    print(f"max |python - cli| = {difference:.3g}")
    assert difference <= 1e-12
    assert np.abs(V2 - V).max() > 1e-4  # it did something


def test_comparison_method_equals_the_cli(meshes):
    out = meshes["folder"] / "cli_sun07.ply"
    run_cli("denoise", meshes["noisy"], out, "--method", "sun07", "--set", "threshold=0.6", "--set", "threads=1")
    cli_V, _ = gmnf.read_mesh(str(out))
    V, F = gmnf.read_mesh(str(meshes["noisy"]))
    V2, report = gmnf.denoise(V, F, method="sun07", threshold=0.6, threads=1)
    assert report["method"] == "sun07"
    assert np.abs(V2 - cli_V).max() <= 1e-12


def test_denoise_reduces_the_error_and_int32_faces_give_the_same_result(meshes):
    V, F, noisy_V = meshes["V"], meshes["F"], meshes["noisy_V"]
    V64, _ = gmnf.denoise(noisy_V, F, threads=1)
    V32, _ = gmnf.denoise(noisy_V, F.astype(np.int32), threads=1)
    np.testing.assert_array_equal(V64, V32)
    before = gmnf.evaluate(noisy_V, F, V, F)
    after = gmnf.evaluate(V64, F, V, F)
    assert after["mean_angle_deg"] < 0.7 * before["mean_angle_deg"]
    assert gmnf.evaluate(V, F, V, F)["mean_angle_deg"] == pytest.approx(0.0, abs=1e-9)
    # The input arrays are not modified.
    assert not np.array_equal(noisy_V, V64)


def test_guided_auto_equals_the_cli_auto(meshes):
    """'guided-auto' is `gmnf denoise --auto`: the same choice, the same result."""
    out = meshes["folder"] / "cli_auto.ply"
    run_cli("denoise", meshes["noisy"], out, "--auto", "--threads", 2)
    cli_V, _ = gmnf.read_mesh(str(out))
    V, F = gmnf.read_mesh(str(meshes["noisy"]))
    V2, report = gmnf.denoise(V, F, "guided-auto", threads=2)
    assert report["method"] == "guided-auto"
    assert 1 <= report["iterations"] <= report["parameters"]["normal_iterations"] == 75
    assert np.abs(V2 - cli_V).max() <= 1e-12


@pytest.mark.parametrize(
    "V, F, message",
    [
        (np.zeros((4, 2)), np.array([[0, 1, 2]]), "N x 3"),
        (np.zeros(12), np.array([[0, 1, 2]]), "N x 3"),
        (np.zeros((4, 3), dtype=np.float32), np.array([[0, 1, 2]]), "float64"),
        ([[0.0, 0, 0]] * 4, np.array([[0, 1, 2]]), "numpy array"),
        (np.zeros((4, 3)), np.array([[0, 1, 2]], dtype=np.uint32), "int32 or int64"),
        (np.zeros((4, 3)), np.array([[0.0, 1, 2]]), "int32 or int64"),
        (np.zeros((4, 3)), np.array([0, 1, 2]), "M x 3"),
        (np.zeros((4, 3)), np.array([[0, 1, 4]]), "refers to vertex 4, but there are 4 vertices"),
        (np.zeros((4, 3)), np.array([[0, -1, 2]]), "refers to vertex -1"),
        (np.array([[0, 0, 0], [1, 0, 0], [0, np.nan, 0], [0, 0, 1.0]]), np.array([[0, 1, 2]]), "row 2 is not finite"),
        (np.array([[0, 0, 0], [np.inf, 0, 0], [0, 1, 0], [0, 0, 1.0]]), np.array([[0, 1, 2]]), "row 1 is not finite"),
    ],
)
def test_bad_arrays_raise_value_error(V, F, message):
    with pytest.raises(ValueError, match=message):
        gmnf.denoise(V, F)


def test_bad_methods_and_parameters_raise_gmnf_error(meshes):
    V, F = meshes["V"], meshes["F"]
    with pytest.raises(gmnf.Error, match="sun08"):
        gmnf.denoise(V, F, method="sun08")
    with pytest.raises(gmnf.Error, match="sigma_q"):
        gmnf.denoise(V, F, sigma_q=1.0)
    with pytest.raises(gmnf.Error, match="sigma_r"):
        gmnf.denoise(V, F, sigma_r=-1.0)
    with pytest.raises(ValueError, match="bool, int, float or str"):
        gmnf.denoise(V, F, sigma_r=[1.0])
    with pytest.raises(ValueError, match="finite"):
        gmnf.denoise(V, F, sigma_r=float("nan"))
    assert issubclass(gmnf.Error, ValueError)
    # A mesh without faces is the filter's error, not a crash.
    with pytest.raises(gmnf.Error):
        gmnf.denoise(V, np.zeros((0, 3), dtype=np.int64))
    # numpy scalars are accepted as parameters.
    V2, report = gmnf.denoise(V, F, normal_iterations=np.int64(1), sigma_r=np.float64(0.4), threads=1)
    assert report["iterations"] == 1


def test_methods_lists_the_registry():
    methods = gmnf.methods()
    assert "guided" in methods and "sun07" in methods
    assert methods["guided"]["parameters"]["sigma_r"]["default"] == pytest.approx(0.35)


def test_the_gil_is_released_while_filtering(tmp_path):
    run_cli("generate", "fandisk", tmp_path / "big.ply", "--faces", "60000")
    V, F = gmnf.read_mesh(str(tmp_path / "big.ply"))
    done = {}

    def work():
        start = time.perf_counter()
        done["V"], _ = gmnf.denoise(V, F, normal_iterations=10, threads=1)
        done["seconds"] = time.perf_counter() - start

    worker = threading.Thread(target=work)
    ticks = 0
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.002)
    worker.join()
    print(f"denoise {done['seconds']:.2f} s, main thread ticks {ticks}")
    if done["seconds"] < 0.2:
        pytest.skip("the filter was too fast to tell")
    assert ticks >= 20  # held GIL: the main thread would not have run at all


def test_add_noise_is_reproducible(meshes):
    V, F = meshes["V"], meshes["F"]
    a, report = gmnf.add_noise(V, F, level=0.2, seed=3)
    b, _ = gmnf.add_noise(V, F, level=0.2, seed=3)
    c, _ = gmnf.add_noise(V, F, level=0.2, seed=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert report["sigma"] == pytest.approx(0.2 * report["mean_edge_length"])
    assert report["vertices_moved"] == len(V)
    with pytest.raises(gmnf.Error, match="kind"):
        gmnf.add_noise(V, F, kind="pink")


def test_triangulate_a_sampled_sphere():
    n = 3000
    i = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * i / n)
    theta = np.pi * (1 + 5**0.5) * i
    points = np.column_stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)])
    V, F, report = gmnf.triangulate(points, normals=points.copy())
    assert F.shape[1] == 3 and len(F) > 1.5 * n
    assert report["faces"] == len(F)
    assert np.allclose(np.linalg.norm(V, axis=1), 1.0)
    # Non-finite points are dropped, not an error.
    with_nan = np.vstack([points, [[np.nan, 0, 0]]])
    V2, F2, _ = gmnf.triangulate(with_nan, search_radius=0.2)
    assert len(V2) <= n
    with pytest.raises(gmnf.Error, match="normal_kk.*normal_k"):
        gmnf.triangulate(points, normal_kk=5)
    for viewpoint in ([1, 2], "abc", [0, np.inf, 0]):
        with pytest.raises(ValueError, match="viewpoint must be three finite numbers"):
            gmnf.triangulate(points, viewpoint=viewpoint)
    V3, F3, report = gmnf.triangulate(points, viewpoint=[0, 0, 5], orientation="viewpoint")
    assert report["orientation"] == "viewpoint" and len(F3) > 0
    with pytest.raises(ValueError, match="rows for"):
        gmnf.triangulate(points, normals=points[:10])


def test_read_and_write_meshes(meshes, tmp_path):
    V, F = meshes["V"], meshes["F"]
    for extension in ["ply", "obj", "off"]:
        path = str(tmp_path / f"mesh.{extension}")
        gmnf.write_mesh(path, V, F)
        V2, F2 = gmnf.read_mesh(path)
        np.testing.assert_array_equal(F2, F)
        assert np.abs(V2 - V).max() <= 1e-12 * max(1.0, np.abs(V).max())
    other = str(tmp_path / "other.ply")
    gmnf.write_mesh(other, V, F)
    with pytest.raises(gmnf.Error, match="exists"):
        gmnf.write_mesh(other, V, F)
    gmnf.write_mesh(other, V + 1, F, overwrite=True)
    assert np.abs(gmnf.read_mesh(other)[0] - (V + 1)).max() <= 1e-12
    with pytest.raises(gmnf.Error, match="input"):  # a file this process read is never replaced
        gmnf.write_mesh(other, V, F, overwrite=True)
    with pytest.raises(gmnf.Error):
        gmnf.read_mesh(str(tmp_path / "missing.ply"))


def test_run_pipeline_from_text_and_file(meshes, tmp_path):
    text = """
pipeline:
  - type: readers.mesh
    filename: ${MESH}
  - type: filters.guided
    normal_iterations: 3
  - type: writers.mesh
    filename: ${OUT}/p.ply
"""
    report = gmnf.run_pipeline(text, {"MESH": str(meshes["noisy"]), "OUT": str(tmp_path)})
    assert [s["type"] for s in report["stages"]] == ["readers.mesh", "filters.guided", "writers.mesh"]
    assert (tmp_path / "p.ply").exists()
    path = tmp_path / "p.yaml"
    path.write_text(text)
    report = gmnf.run_pipeline(str(path), {"MESH": str(meshes["noisy"]), "OUT": str(tmp_path)}, overwrite=True)
    assert report["stages"][1]["parameters"]["radius"] > 0
    with pytest.raises(gmnf.Error, match="filters.guidd"):
        gmnf.run_pipeline("pipeline:\n  - type: filters.guidd\n")
    with pytest.raises(ValueError, match="no pipeline file"):
        gmnf.run_pipeline(str(tmp_path / "none.yaml"))
