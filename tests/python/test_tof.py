"""The Python module (python/tof): run by ctest with /usr/bin/python3 -m pytest (tests/CMakeLists.txt).

Expected values come from the CLI (an independent path to the same files: same bytes), from the
forward model (phasors of known returns), and from the files numpy reads itself.
"""
import json
import os
import subprocess

import numpy as np
import pytest

import tof

SRC = os.environ["TOF_SOURCE_DIR"]
BIN = os.environ["TOF_BIN"]
C = 299792458.0


def scene(name):
    return os.path.join(SRC, "scenes", name)


def rig(name):
    return os.path.join(SRC, "scenes", "rigs", name)


def test_help_is_useful():
    assert "render" in tof.__doc__ and "Dataset" in tof.__doc__
    assert "spp" in tof.render.__doc__
    assert "mpencil" in tof.methods() and "slo" in tof.methods()


def test_render_equals_the_cli_bytes(tmp_path):
    """tof.render and `tof render` with the same options write identical arrays."""
    opts = dict(width=24, height=18, spp=4, seed=3, threads=2)
    cap = tof.render(scene("default.gltf"), rig=rig("default.json"), out=tmp_path / "py", **opts)
    cli = tmp_path / "cli"
    subprocess.run([BIN, "render", scene("default.gltf"), "--rig", rig("default.json"), "--width", "24",
                    "--height", "18", "--spp", "4", "--seed", "3", "--threads", "1", "--no-exr", "--out", str(cli)],
                   check=True, capture_output=True)
    with open(cli / "meta.json") as f:
        cli_arrays = sorted(json.load(f)["arrays"])
    assert sorted(n + ".npy" for n in cap.arrays.keys()) == cli_arrays
    for name in cli_arrays:
        assert (cli / name).read_bytes() == (tmp_path / "py" / name).read_bytes(), name
    # The arrays as numpy sees them, memory-mapped from the folder.
    ph = np.load(cli / "phasors.npy")
    assert cap["phasors"].shape == ph.shape and np.array_equal(cap["phasors"], ph)
    assert cap.channels[0] == "total"
    m = cap.measurement
    assert m.kind == "phasor" and m.values.shape == (18, 24, 2)


def test_render_in_a_temporary_folder_and_transient_formats():
    cap = tof.render(scene("plane.gltf"), width=8, height=6, spp=2, transient=True, transient_format="both")
    dense = np.asarray(cap["transient"])
    assert np.array_equal(cap.transient(), dense)  # expanded from either format
    sparse_only = tof.render(scene("plane.gltf"), width=8, height=6, spp=2, transient=True, transient_format="sparse")
    assert "transient" not in sparse_only.arrays
    assert np.array_equal(sparse_only.transient(), dense)
    folder = cap.folder
    assert os.path.isdir(folder)
    del cap
    assert not os.path.exists(folder)  # the temporary folder lives as long as the Capture


def test_bad_input_raises_with_the_cli_message():
    with pytest.raises(ValueError, match="--width"):
        tof.render(scene("plane.gltf"), width=0)
    with pytest.raises(ValueError, match="unknown option 'widht'"):
        tof.render(scene("plane.gltf"), widht=8)
    with pytest.raises((ValueError, RuntimeError), match="nonexistent.gltf"):
        tof.render(scene("nonexistent.gltf"), width=8, height=6)
    m = tof.Measurement.phasor(np.ones((1, 1, 4), np.complex64), [1e7, 2e7, 3e7, 4e7])
    with pytest.raises(ValueError, match="--method"):
        tof.solve(m, method="no-such-method")
    with pytest.raises(ValueError, match="--K"):
        tof.solve(m, K="two")


def test_solve_a_numpy_array_made_here():
    """Two returns, noise-free: the matrix pencil recovers them exactly (forward model of
    docs/conventions.md: M(f) = sum_k a_k exp(-j 4 pi f r_k / c))."""
    f = np.arange(1, 11) * 10e6
    r = np.array([1.2, 3.1])
    a = np.array([1.0, 0.5])
    M = (a[None, :] * np.exp(-1j * 4 * np.pi * f[:, None] * r[None, :] / C)).sum(axis=1)
    values = np.broadcast_to(M, (2, 3, f.size)).astype(np.complex64)
    sol = tof.solve(tof.Measurement.phasor(values, f), method="mpencil", K=2)
    assert sol.ranges.shape == (2, 3, 2)
    assert np.all(sol.k == 2)
    np.testing.assert_allclose(sol.ranges, np.broadcast_to(r, (2, 3, 2)), atol=1e-4)
    np.testing.assert_allclose(np.abs(sol.amplitudes), np.broadcast_to(a, (2, 3, 2)), atol=1e-4)
    assert sol.reasons[0]  # every pixel says what its status means


def test_capture_solve_and_eval_like_the_cli(tmp_path):
    cap = tof.render(scene("default.gltf"), rig=rig("default.json"), width=24, height=18, spp=4, seed=2,
                     out=tmp_path / "r")
    sol = tof.solve(cap, method="four-bucket", out=tmp_path / "s")
    cli = tmp_path / "cli"
    subprocess.run([BIN, "solve", str(tmp_path / "r"), "--method", "four-bucket", "--out", str(cli)], check=True,
                   capture_output=True)
    for name in ("ranges.npy", "status.npy", "k.npy"):
        assert (cli / name).read_bytes() == (tmp_path / "s" / name).read_bytes(), name
    # The in-memory arrays are the written ones (float32 on disk).
    np.testing.assert_array_equal(sol.ranges.astype(np.float32), np.load(cli / "ranges.npy"))
    rep = tof.eval(sol, cap)
    assert "RMSE" in rep.table or "layer" in rep.table
    assert rep.layers and rep.layers[0]["pixels"] > 0
    with pytest.raises(ValueError, match="no folder"):
        tof.eval(tof.solve(cap.measurement, method="four-bucket"), cap)


def test_dataset_reads_every_item_in_index_order(tmp_path):
    manifest = tmp_path / "manifest.json"
    manifest.write_text(json.dumps({
        "name": "py", "seed": 5, "items": 3, "scenes": [scene("plane.gltf"), scene("corner.gltf")],
        "rigs": [rig("quick.json")], "quality_spp": {"preview": 2, "final": 4}}))
    out = tmp_path / "ds"
    subprocess.run([BIN, "dataset", str(manifest), "--out", str(out), "--threads", "2"], check=True,
                   capture_output=True)
    ds = tof.Dataset(out)
    assert len(ds) == 3
    items = list(ds)
    assert [it["meta"]["index"] for it in items] == [0, 1, 2]
    for i, it in enumerate(items):
        folder = out / it["meta"]["name"]
        for name in it["meta"]["files"]:
            key = name[:-4]
            assert np.array_equal(it[key], np.load(folder / name)), (i, name)
    assert np.array_equal(ds[-1]["frames"], items[2]["frames"])
    with pytest.raises(IndexError):
        ds[3]
    only = tof.Dataset(out, arrays=["frames", "depth_gt"])
    assert sorted(only[0]) == ["depth_gt", "frames", "meta"]
