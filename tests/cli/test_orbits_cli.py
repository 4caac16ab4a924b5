"""``motility orbits``: the JSON contract, landed orbits, and refusals of bad input."""
import json
import math

import numpy as np
import pytest

from continuation.cli import main
from models.pendulum.model import hopf_closed_form


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def pendulum_run(tmp_path_factory):
    import contextlib
    import io
    plot = tmp_path_factory.mktemp("orbits") / "branch.png"
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(["orbits", "pendulum", "--param", "y", "--range", "0.99:0.995",
                     "--at", "0.994,0.995", "--intervals", "30", "--json", "--plot", str(plot)])
    assert code == 0
    return json.loads(buffer.getvalue()), plot


@pytest.fixture(scope="module")
def pendulum_json(pendulum_run):
    return pendulum_run[0]


def test_orbits_plot_is_written(pendulum_run):
    assert pendulum_run[1].stat().st_size > 1000


def test_orbits_json_lists_one_branch_from_the_hopf_point(pendulum_json):
    y_star, xi_star = hopf_closed_form(1.0, 0.01, 0.8)
    assert pendulum_json["parameter"] == "y"
    (branch,) = pendulum_json["branches"]
    assert abs(branch["origin"]["value"] - y_star) < 1e-9
    assert branch["origin"]["criticality"] == "supercritical"
    orbits = branch["orbits"]
    assert len(orbits) >= 4
    first = orbits[0]
    # near the Hopf point the period is 2π/ξ* (model units, t/τr) and τr = 720 s in SI
    assert abs(first["period_model"] - 2 * math.pi / xi_star) < 1e-3 * first["period_model"]
    for orbit in orbits:
        assert y_star < orbit["y"] <= 0.995 + 1e-12
        assert math.isclose(orbit["period"], 720.0 * orbit["period_model"], rel_tol=1e-12)
        assert set(orbit["amplitude"]) == {"theta", "memory_0"}
        moduli = [math.hypot(m["re"], m["im"]) for m in orbit["multipliers"]]
        assert moduli == sorted(moduli, reverse=True)
        assert orbit["stable"] is True
        assert orbit["trivial_multiplier_error"] < 1e-6
    # amplitudes grow along the branch away from the (supercritical) Hopf point
    amps = [o["amplitude"]["theta"] for o in orbits if not o["landed"]]
    assert np.all(np.diff(amps) > 0)


def test_orbits_at_lands_exactly_on_the_values(pendulum_json):
    landed = [o for o in pendulum_json["branches"][0]["orbits"] if o["landed"]]
    assert sorted(o["y"] for o in landed) == [0.994, 0.995]


def test_special_points_are_listed_even_when_there_are_none(pendulum_json):
    assert pendulum_json["branches"][0]["special_points"] == []


@pytest.mark.parametrize("argv, needle", [
    (["orbits", "pendulum", "--param", "y", "--range", "0.99:0.995", "--at", "0.999"],
     "--at: 0.999 is outside --range [0.99, 0.995]"),
    (["orbits", "pendulum", "--param", "y", "--range", "0.995:0.99"], "--range: need A < B"),
    (["orbits", "pendulum", "--param", "nope", "--range", "0:1"], "--param: 'nope' is not a parameter"),
    (["orbits", "pendulum", "--param", "y", "--range", "0.99:0.995", "--degree", "9"],
     "degree must be an integer in [3, 7]; got 9"),
    (["orbits", "pendulum", "--param", "y", "--range", "0.99:0.995", "--at", "0.994,"], "--at: expected V1,V2"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1
    assert out == ""
