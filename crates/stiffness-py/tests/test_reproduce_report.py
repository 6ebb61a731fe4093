"""Model.reproduce against `stiffness reproduce` (the CSV's numbers, exactly)
and Model.report against the report.html of `stiffness learn` (byte for
byte, but for the rows of timings and of the command line's model file)."""

import re
import subprocess

import numpy as np
import pytest

import stiffness

from test_learn import DEMOS, SETTINGS, cli_args

COLUMNS = ["time", "marker", "x", "y", "z"]


def cli_reproduce(cli, model, out, *args):
    return subprocess.run(
        [str(cli), "reproduce", "--model", str(model), "--out", str(out), *args],
        capture_output=True,
        text=True,
    )


def error_line(p):
    assert p.returncode == 2, p.stderr
    return p.stderr.strip().splitlines()[0].removeprefix("error: ")


def keywords(line):
    """The command line's words with the keywords for its options."""
    return re.sub(r"--([a-z][a-z-]*)", lambda m: m.group(1).replace("-", "_"), line)


@pytest.mark.parametrize(
    "perturb,system",
    [
        ("", "time"),
        ("theta_y=0.2@0.5:1@t=0.5", "time"),
        ("theta_x=-0.1,dl=0.001", "arm-index"),
        ("theta_z=0.3", "arm-index"),
    ],
)
def test_reproduce_is_the_clis_csv(cli, model_path, tmp_path, perturb, system):
    out = tmp_path / "traj.csv"
    p = cli_reproduce(cli, model_path, out, "--perturb", perturb, "--system", system)
    assert p.returncode == 0, p.stderr
    ref = np.genfromtxt(out, delimiter=",", names=True)
    assert list(ref.dtype.names) == COLUMNS
    got = stiffness.load_model(model_path).reproduce(perturb=perturb, system=system)
    assert list(got) == COLUMNS
    assert got["marker"].dtype == np.int64
    for c in COLUMNS:
        assert got[c].shape == ref[c].shape
        # The CSV holds every float in its shortest exact form: equal, not close.
        np.testing.assert_array_equal(got[c], ref[c], err_msg=c)


def test_reproduce_of_a_learned_model_is_the_loaded_ones(model_path):
    m = stiffness.learn(DEMOS)
    a = m.reproduce(perturb="theta_y=0.1")
    b = stiffness.load_model(model_path).reproduce(perturb="theta_y=0.1")
    for c in COLUMNS:
        np.testing.assert_array_equal(a[c], b[c])


@pytest.mark.parametrize(
    "perturb,system",
    [
        ("theta_x=4", "time"),
        ("dl=1", "time"),
        ("theta_q=1", "time"),
        ("theta_y=0.2@0.5:1", "arm-index"),
        ("theta_y=0.2@t=2", "time"),
    ],
)
def test_reproduce_refuses_what_the_cli_refuses(cli, model_path, tmp_path, perturb, system):
    p = cli_reproduce(cli, model_path, tmp_path / "t.csv", "--perturb", perturb, "--system", system)
    line = error_line(p)
    with pytest.raises(ValueError) as e:
        stiffness.load_model(model_path).reproduce(perturb=perturb, system=system)
    # Messages of the library's perturbation parser keep the option's name.
    assert str(e.value) in (line, keywords(line))


def test_reproduce_options():
    m = stiffness.learn(DEMOS, **SETTINGS)
    with pytest.raises(ValueError, match='system = "static" is invalid'):
        m.reproduce(system="static")
    with pytest.raises(ValueError, match="^the model's 30 grid times with .* needs an estimated .* set by max_memory$"):
        m.reproduce(max_memory=1 << 20)
    with pytest.raises(TypeError):
        m.reproduce("theta_x=0.1")  # keyword-only, as the CLI's options


# The summary rows that differ between two runs (timings) and the one
# only the command line has (the name of the model file it wrote).
VOLATILE = re.compile(r"^<tr><td>(learn_seconds|stage_seconds\.[a-z_]+|model_file)</td>.*\n", re.M)


def test_report_is_the_clis(cli, tmp_path):
    out = tmp_path / "cli"
    p = subprocess.run(
        [str(cli), "learn", "--demos", str(DEMOS), "--out", str(out), "--quiet", *cli_args(SETTINGS)],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    ref = (out / "report.html").read_text()
    m = stiffness.learn(DEMOS, **SETTINGS)
    page = tmp_path / "py" / "page.html"
    page.parent.mkdir()
    m.report(page)
    mine = page.read_text()
    assert not (page.parent / "figures").exists()
    assert len(VOLATILE.findall(ref)) == len(VOLATILE.findall(mine)) + 1
    assert VOLATILE.sub("", mine) == VOLATILE.sub("", ref)
    m.report(page, figures=True)
    for svg in (out / "figures").iterdir():
        assert (page.parent / "figures" / svg.name).read_bytes() == svg.read_bytes(), svg.name


def test_report_needs_the_learning_run(model_path, tmp_path):
    with pytest.raises(ValueError, match="report needs the learning run"):
        stiffness.load_model(model_path).report(tmp_path / "r.html")
    assert not (tmp_path / "r.html").exists()
