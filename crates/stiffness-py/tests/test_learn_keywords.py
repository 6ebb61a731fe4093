"""The keywords of stiffness.learn that concern the recordings and the run
(drop_markers, drop_demos, markers, units, threads, max_memory): the same
model as the command line's options give, the same words when refused."""

import pathlib
import subprocess

import pytest

import stiffness

from test_learn import DEMOS, SETTINGS, cli_args
from test_reproduce_report import keywords

ROOT = pathlib.Path(__file__).resolve().parents[3]
C3D = sorted((ROOT / "fixtures/c3d/planar").glob("demo*.c3d"))
MARKERS = "m0,m1,m2,m3,m4,m5"


def cli_learn(cli, out, demos, *args):
    return subprocess.run(
        [str(cli), "learn", "--out", str(out), "--no-report", "--quiet", *args, "--demos", *map(str, demos)],
        capture_output=True,
        text=True,
    )


def cli_model(cli, tmp_path, demos, *args):
    out = tmp_path / "cli"
    p = cli_learn(cli, out, demos, *args, *cli_args(SETTINGS))
    assert p.returncode == 0, p.stderr
    return (out / "model.cbor").read_bytes()


def test_dropped_rows_are_the_clis(cli, tmp_path):
    ref = cli_model(cli, tmp_path, [DEMOS], "--drop-markers", "3", "--drop-demos", "2,4")
    m = stiffness.learn(DEMOS, drop_markers=[3], drop_demos="4,2", **SETTINGS)
    assert m.to_bytes() == ref
    assert m.summary["dropped_markers"] == [3]
    assert m.summary["dropped_demos"] == [2, 4]
    assert stiffness.learn(DEMOS, **SETTINGS).summary["dropped_markers"] == []


def test_motion_capture_files_with_markers_are_the_clis(cli, tmp_path):
    ref = cli_model(cli, tmp_path, C3D, "--markers", MARKERS)
    assert stiffness.learn(C3D, markers=MARKERS, **SETTINGS).to_bytes() == ref
    assert stiffness.learn(tuple(map(str, C3D)), markers=MARKERS.split(","), units="m", **SETTINGS).to_bytes() != b""


def test_threads_and_max_memory_give_the_same_model(cli, tmp_path):
    ref = cli_model(cli, tmp_path, [DEMOS])
    assert stiffness.learn(DEMOS, threads=1, max_memory="4G", **SETTINGS).to_bytes() == ref
    assert stiffness.learn(DEMOS, threads=2, max_memory=4 << 30, **SETTINGS).to_bytes() == ref


@pytest.mark.parametrize(
    "args,kwargs",
    [
        (["--drop-markers", "0"], dict(drop_markers=[0])),
        (["--drop-markers", "9"], dict(drop_markers="9")),
        (["--drop-demos", "1,2,3,4,5,6,7,8"], dict(drop_demos=range(1, 9))),
        (["--drop-markers", "1,x"], dict(drop_markers="1,x")),
        (["--markers", "a,b,c"], dict(markers="a,b,c")),
        (["--units", "mm"], dict(units="mm")),
        (["--max-memory", "2M"], dict(max_memory="2M")),
        (["--threads", "0"], dict(threads=0)),
        (["--threads", "100000"], dict(threads=100000)),
    ],
)
def test_refused_in_the_clis_words(cli, tmp_path, args, kwargs):
    p = cli_learn(cli, tmp_path / "out", [DEMOS], *args)
    assert p.returncode == 2
    line = p.stderr.strip().splitlines()[0].removeprefix("error: ")
    with pytest.raises(ValueError) as e:
        stiffness.learn(DEMOS, **kwargs)
    assert str(e.value) == keywords(line).replace("max_memory SIZE", "max_memory=SIZE")
    assert not (tmp_path / "out").exists()


def test_refused_keywords_of_python_only():
    with pytest.raises(ValueError, match=r"^max_memory: '12' is out of range: must be between 1M and 1024T$"):
        stiffness.learn(DEMOS, max_memory="12")
    with pytest.raises(ValueError, match=r"^max_memory: 12 bytes is out of range"):
        stiffness.learn(DEMOS, max_memory=12)
    with pytest.raises(ValueError, match=r"^threads -1 is out of range: must be an integer from 1 to"):
        stiffness.learn(DEMOS, threads=-1)
    with pytest.raises(TypeError, match="drop_demos must be a sequence of ints"):
        stiffness.learn(DEMOS, drop_demos=3)
    with pytest.raises(ValueError, match=r"^units: unknown unit 'km' \(expected mm, cm or m\)$"):
        stiffness.learn(C3D, units="km")
    import numpy as np

    columns = np.genfromtxt(DEMOS, delimiter=",", names=True)
    with pytest.raises(ValueError, match="^markers applies to motion-capture files"):
        stiffness.learn(columns, markers="a,b,c")
    with pytest.raises(ValueError, match="^demos: .*DEMOS.csv is a DEMOS.csv, which holds every demonstration"):
        stiffness.learn([DEMOS, DEMOS])
