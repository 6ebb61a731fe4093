"""stiffness.Model / load_model against the command line's own outputs."""

import json
import subprocess

import numpy as np
import pytest

import stiffness


def test_gains_match_the_cli(cli, model_path, tmp_path):
    out = tmp_path / "gains"
    subprocess.run([str(cli), "gains", "--model", str(model_path), "--out", str(out)], check=True, capture_output=True)
    m = stiffness.load_model(model_path)
    grid = m.gains_grid()
    np.testing.assert_array_equal(grid["t"], np.load(out / "t.npy"))
    np.testing.assert_array_equal(grid["s"], np.load(out / "s.npy"))
    for name in ["kp_t", "kv_t", "kp_s", "kv_s"]:
        ref = np.load(out / f"{name}.npy")
        assert grid[name].shape == ref.shape
        np.testing.assert_array_equal(grid[name], ref)
    # gains_at at the grid points is the grid, and gains() is gains_at vectorised.
    i, j = 3, len(grid["s"]) - 1
    g = m.gains_at(grid["t"][i], grid["s"][j])
    for k, name in enumerate(["kp_t", "kv_t", "kp_s", "kv_s"]):
        np.testing.assert_array_equal(g[k], grid[name][i, j])
    rng = np.random.default_rng(0)
    t, s = rng.uniform(size=50), rng.uniform(size=50)
    many = m.gains(t, s)
    for q in [0, 17, 49]:
        one = m.gains_at(t[q], s[q])
        for k in range(4):
            np.testing.assert_array_equal(many[k][q], one[k])
    assert m.gains(0.5, s)[0].shape == (50, 4, 4)
    assert m.gains(t.reshape(5, 10), s.reshape(5, 10))[3].shape == (5, 10, 4, 4)


def test_summary_mean_std_and_sizes(learned_run, model_path):
    m = stiffness.load_model(model_path)
    summary = json.loads((learned_run / "summary.json").read_text())
    assert m.links == summary["links"]
    assert m.demos == summary["demos"]
    assert m.markers == summary["markers"]
    assert m.components == summary["components"]
    nt, ns = len(m.grid_t), len(m.grid_s)
    assert m.mean.shape == (nt, ns, 4) and m.std.shape == (nt, ns, 4)
    assert np.all(m.std >= 0) and np.all(np.isfinite(m.mean))
    q, dq = m.mean_at(m.grid_t[2], m.grid_s[1])
    np.testing.assert_allclose(q, m.mean[2, 1], rtol=1e-12, atol=1e-15)
    assert dq.shape == (4,)
    assert m.summary["links"] == m.links
    assert m.warnings == []
    assert "links" in repr(m)


def test_files_both_ways(cli, model_path, tmp_path):
    m = stiffness.load_model(model_path)
    assert m.to_bytes("cbor") == model_path.read_bytes()
    for fmt in ["cbor", "json"]:
        path = tmp_path / f"model.{fmt}"
        m.save(path, format=fmt)
        back = stiffness.load_model(path)
        for a, b in zip(back.gains_at(0.3, 0.7), m.gains_at(0.3, 0.7)):
            np.testing.assert_array_equal(a, b)
        # The CLI reads what Python wrote.
        out = tmp_path / f"gains-{fmt}"
        subprocess.run([str(cli), "gains", "--model", str(path), "--out", str(out)], check=True, capture_output=True)
        np.testing.assert_array_equal(np.load(out / "kp_t.npy"), m.gains_grid()["kp_t"])


def test_bad_inputs(model_path, tmp_path):
    m = stiffness.load_model(model_path)
    with pytest.raises(ValueError, match=r"t = 1.5: t must lie in \[0, 1\]"):
        m.gains_at(1.5, 0.5)
    with pytest.raises(ValueError, match="s must lie"):
        m.gains_at(0.5, float("nan"))
    with pytest.raises(ValueError, match="at index 2"):
        m.gains(np.array([0.1, 0.2, 2.0]), np.zeros(3))
    with pytest.raises(ValueError, match="same shape"):
        m.gains(np.zeros(3), np.zeros(4))
    with pytest.raises(TypeError):
        m.gains_at("a", 0.5)
    with pytest.raises(ValueError, match="format"):
        m.save(tmp_path / "x", format="yaml")
    with pytest.raises(FileNotFoundError):
        stiffness.load_model(tmp_path / "missing.cbor")
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2]")
    with pytest.raises(ValueError, match="not a stiffness model file"):
        stiffness.load_model(bad)
    cut = tmp_path / "cut.cbor"
    cut.write_bytes(model_path.read_bytes()[:200])
    with pytest.raises(ValueError, match="cut.cbor"):
        stiffness.load_model(cut)
