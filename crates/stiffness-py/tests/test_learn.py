"""stiffness.learn against `stiffness learn`: the same model from the same
recordings and settings, the same checks in the same words."""

import json
import re
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import stiffness

ROOT = pathlib.Path(__file__).resolve().parents[3]
DEMOS = ROOT / "fixtures/arm/planar/DEMOS.csv"

# Small but not default: every keyword below must reach the method as its
# option does.
SETTINGS = {
    "links": 8,
    "components": 6,
    "grid_t": 30,
    "train_s": 4,
    "r": 0.05,
    "seed": 3,
    "n_init": 2,
    "segments_t": 20,
    "max_iter": 50,
}


def cli_args(settings):
    out = []
    for k, v in settings.items():
        out += [f"--{k.replace('_', '-')}", str(v)]
    return out


def cli_learn(cli, out, demos=DEMOS, settings=SETTINGS):
    return subprocess.run(
        [str(cli), "learn", "--demos", str(demos), "--out", str(out), "--no-report", "--quiet", *cli_args(settings)],
        capture_output=True,
        text=True,
    )


@pytest.fixture(scope="module")
def cli_run(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    p = cli_learn(cli, out)
    assert p.returncode == 0, p.stderr
    return out


@pytest.fixture(scope="module")
def py_model():
    return stiffness.learn(DEMOS, **SETTINGS)


@pytest.fixture(scope="module")
def columns():
    a = np.genfromtxt(DEMOS, delimiter=",", names=True)
    return a


def test_model_bytes_are_the_clis(cli_run, py_model):
    ref = (cli_run / "model.cbor").read_bytes()
    assert py_model.to_bytes("cbor") == ref
    m = stiffness.load_model(cli_run / "model.cbor")
    for t, s in [(0.0, 0.0), (0.37, 0.81), (1.0, 1.0)]:
        for a, b in zip(py_model.gains_at(t, s), m.gains_at(t, s)):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)
    assert py_model.links == SETTINGS["links"]
    assert len(py_model.grid_t) == SETTINGS["grid_t"]


def test_summary_and_warnings_are_the_clis(cli_run, py_model):
    ref = json.loads((cli_run / "summary.json").read_text())
    mine = py_model.summary
    # Timings differ from run to run; the files' own keys are not the model's.
    timing = {"stage_seconds", "learn_seconds"}
    for key in ["fit_rmse", "components", "kp_t_contrast_distal", "em_starts", "alignment", "warnings"]:
        assert key in mine
    for key, value in mine.items():
        assert key in ref, key
        if key not in timing:
            assert value == ref[key], key
    assert set(mine["stage_seconds"]) == set(ref["stage_seconds"])
    assert py_model.warnings == ref["warnings"]
    # The summary is a copy.
    py_model.summary["links"] = -1
    assert py_model.summary["links"] == SETTINGS["links"]


def test_str_path_and_pathlike_give_the_same_model(py_model):
    assert stiffness.learn(str(DEMOS), **SETTINGS).to_bytes() == py_model.to_bytes()


def test_dict_of_columns_is_the_path(columns, py_model):
    d = {name: columns[name] for name in ["demo", "time", "marker", "x", "y", "z"]}
    d["marker"] = d["marker"].astype(np.int64)
    assert stiffness.learn(d, **SETTINGS).to_bytes() == py_model.to_bytes()


def test_structured_array_and_a_frame_like_object(columns, py_model):
    assert stiffness.learn(columns, **SETTINGS).to_bytes() == py_model.to_bytes()

    class Frame:
        """Column access only, as a pandas DataFrame has (lists, not arrays)."""

        def __init__(self, a):
            self.a = a
            self.columns = list(a.dtype.names) + ["extra"]

        def __getitem__(self, name):
            return list(self.a[name])

    assert stiffness.learn(Frame(columns), **SETTINGS).to_bytes() == py_model.to_bytes()


def test_unknown_keyword_is_a_type_error_naming_it():
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        stiffness.learn(DEMOS, colour="red")
    with pytest.raises(TypeError, match="'no_report'.*writes no report"):
        stiffness.learn(DEMOS, no_report=True)
    with pytest.raises(TypeError, match="links must be an integer, got float"):
        stiffness.learn(DEMOS, links=5.0)
    with pytest.raises(TypeError, match="r must be a number, got str"):
        stiffness.learn(DEMOS, r="1")


@pytest.mark.parametrize(
    "name,value,option",
    [
        ("links", 1, "1"),
        ("links", 100000, "100000"),
        ("reg", 1e-9, "1e-9"),
        ("r", float("inf"), "inf"),
        ("grid_t", 1, "1"),
        ("explore_end", 0.9, "0.9"),
        ("align_band", 0, "0"),
        ("n_init", 101, "101"),
        ("components", 1001, "1001"),
        ("components", "auto:9-2", "auto:9-2"),
        ("components", "auto:1-2000", "auto:1-2000"),
        ("degree", 5, "5"),
    ],
)
def test_out_of_range_in_the_clis_words(cli, tmp_path, name, value, option):
    extra = {"links": 5} if name == "degree" else {}
    with pytest.raises(ValueError) as e:
        stiffness.learn(DEMOS, **extra, **{name: value})
    p = cli_learn(cli, tmp_path / "out", settings={**extra, name: option})
    assert p.returncode == 2
    cli_line = p.stderr.strip().splitlines()[0].removeprefix("error: ")
    # The same words, with the keywords for the options.
    expected = re.sub(r"--([a-z][a-z-]*)", lambda m: m.group(1).replace("-", "_"), cli_line)
    assert str(e.value) == expected
    assert not (tmp_path / "out").exists()


def test_out_of_range_message():
    with pytest.raises(ValueError, match=r"^links 1 is out of range: must be an integer from 3 to 1000 \(see docs/limits.md\)$"):
        stiffness.learn(DEMOS, links=1)
    with pytest.raises(ValueError, match="^rest_length 100 is out of range for"):
        stiffness.learn(DEMOS, rest_length=100.0)


BAD = """demo,time,marker,x,y,z
1,0.0,0,0,0,0
1,0.0,1,0.1,0,0
1,0.0,1.5,0.2,0,0
"""


def test_bad_demos_name_the_line(cli, tmp_path):
    path = tmp_path / "DEMOS.csv"
    path.write_text(BAD)
    with pytest.raises(ValueError, match="line 4, column 'marker': 1.5 is not a non-negative integer id") as e:
        stiffness.learn(path)
    p = cli_learn(cli, tmp_path / "out", demos=path, settings={})
    assert p.returncode == 2
    assert str(e.value) == p.stderr.strip().splitlines()[0].removeprefix("error: ")
    # The same rows as columns: the same words, source "demos".
    a = np.genfromtxt(path, delimiter=",", names=True)
    with pytest.raises(ValueError, match=r"^demos: line 4, column 'marker': 1.5 is not"):
        stiffness.learn(a)
    d = {n: a[n] for n in a.dtype.names}
    d["x"] = d["x"].copy()
    d["x"][1] = np.nan
    with pytest.raises(ValueError, match=r"^demos: line 3, column 'x': NaN where a finite number is needed"):
        stiffness.learn(d)
    del d["z"]
    with pytest.raises(ValueError, match=r"^demos: no column named 'z' \(columns: demo, time, marker, x, y\)"):
        stiffness.learn(d)
    with pytest.raises(FileNotFoundError):
        stiffness.learn(tmp_path / "missing.csv")
    with pytest.raises(TypeError, match="demos must be"):
        stiffness.learn(3.0)


def test_help_reads_like_the_clis(cli):
    doc = stiffness.learn.__doc__
    help_text = subprocess.run([str(cli), "learn", "--help"], capture_output=True, text=True, check=True).stdout
    for line in help_text.splitlines():
        line = line.strip()
        if not line.startswith("--") or line.split()[0] in {
            "--demos", "--markers", "--units", "--out", "--drop-markers", "--drop-demos",
            "--quiet", "--no-report", "--model-format", "--help", "--version",
            "--threads", "--max-memory",
        }:
            continue
        name = line.split()[0][2:].replace("-", "_")
        assert f"\n{name} : " in doc, name
    assert "links : int, default " in doc
    assert "Range: 3 to 1000." in doc
    assert "Range: 1e-8 to 1e6." in doc
    import inspect

    sig = inspect.signature(stiffness.learn)
    assert sig.parameters["grid_t"].default == 100
    assert sig.parameters["rest_length"].default is None
    assert sig.parameters["horizon"].kind is inspect.Parameter.KEYWORD_ONLY


def test_learn_releases_the_gil():
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.005)

    th = threading.Thread(target=tick)
    th.start()
    t0 = time.monotonic()
    try:
        stiffness.learn(DEMOS, **SETTINGS)
    finally:
        t1 = time.monotonic()
        done.set()
        th.join()
    during = [t for t in ticks if t0 < t < t1]
    # With the GIL held the other thread could not tick at all.
    assert len(during) >= min(10, (t1 - t0) / 0.05)


def test_defaults_are_the_clis(model_path):
    """With no keyword, the model of `stiffness learn` with no option."""
    assert stiffness.learn(DEMOS).to_bytes("cbor") == model_path.read_bytes()
