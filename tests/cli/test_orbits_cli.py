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


def test_every_multiplier_carries_an_error_estimate(pendulum_json):
    """Each multiplier entry has a finite ``error``; the trivial one's covers its known
    distance from 1."""
    for orbit in pendulum_json["branches"][0]["orbits"]:
        entries = orbit["multipliers"]
        assert entries and all(math.isfinite(e["error"]) and e["error"] > 0 for e in entries)
        trivial = min(entries, key=lambda e: abs(complex(e["re"], e["im"]) - 1))
        assert trivial["error"] >= abs(complex(trivial["re"], trivial["im"]) - 1)


# --- users' model files -------------------------------------------------------------------------

CUBIC_QUINTIC_FILE = '''
import sympy
from models.delay import t
from models.user import define_model

x = sympy.Function("x")
alpha = sympy.symbols("alpha", positive=True)
cubic_quintic = define_model("cubic-quintic", states=[x],
                             rhs=[-alpha * x(t - 1) + x(t) ** 3 - x(t) ** 5], values={"alpha": 1.2})
'''

MACKEY_GLASS_FILE = '''
import sympy
from models.delay import t
from models.user import define_model

x = sympy.Function("x")
n = sympy.symbols("n", positive=True)
mackey_glass = define_model("mackey-glass", states=[x],
                            rhs=[2 * x(t - 2) / (1 + x(t - 2) ** n) - x(t)],
                            values={"n": 6.0}, equilibrium={"x": 1})
'''


def _model_file(tmp_path, name, text):
    path = tmp_path / f"{name}.py"
    path.write_text(text)
    return str(path)


def _landed(branch, value):
    return [o for o in branch["orbits"] if o["landed"] and o[branch["parameter"]] == value]


def test_orbits_on_a_model_file_finds_the_fold_of_cycles(capsys, tmp_path):
    """x' = −αx(t−1) + x³ − x⁵ from a model file: the branch from the subcritical Hopf point
    at π/2 turns back at a fold of cycles (JSON kind "fold", refined, below the orbits that
    bracket it); at α = 1.5 the small orbit is unstable, the large one stable and the time
    stepper's cycle (an independent route) to 1e-6; just below the fold the stepper decays."""
    from tests.continuation.branches.periodic_reference import cubic_quintic, stepper_cycle
    path = _model_file(tmp_path, "cubic_quintic_model", CUBIC_QUINTIC_FILE)
    code, out, _ = run(capsys, "orbits", f"{path}:cubic_quintic", "--param", "alpha", "--range", "1.0:1.7",
                       "--at", "1.5", "--intervals", "30", "--max-points", "40", "--json")
    assert code == 0
    (branch,) = json.loads(out)["branches"]
    assert branch["origin"]["criticality"] == "subcritical"
    assert branch["origin"]["value"] == pytest.approx(math.pi / 2, rel=1e-10)
    folds = [p for p in branch["special_points"] if p["kind"] == "fold"]
    assert len(folds) == 1
    fold = folds[0]
    assert fold["refined"] and fold["value"] <= min(fold["bracket"])
    assert abs(complex(fold["multiplier"]["re"], fold["multiplier"]["im"]) - 1) < 1e-4
    small, large = sorted(_landed(branch, 1.5), key=lambda o: o["amplitude"]["x"])
    assert small["stable"] is False and large["stable"] is True
    period, amplitude, _, _ = stepper_cycle(cubic_quintic(1.5), np.array([1.2]), 300.0)
    assert abs(large["period_model"] / period - 1) < 1e-6
    assert abs(large["amplitude"]["x"] / amplitude - 1) < 1e-6
    run_below = stepper_cycle(cubic_quintic(fold["value"] - 0.02), np.array([1.2]), 200.0,
                              rtol=1e-9, atol=1e-12)[3]
    assert np.abs(run_below.sample(np.linspace(190, 200, 50))).max() < 1e-3


@pytest.mark.slow
def test_period_doubling_switch_on_a_model_file(capsys, tmp_path):
    """Mackey–Glass (β = 2, γ = 1, τ = 2) from a model file with ``--period-doubling``: the
    branch from the Hopf point doubles near n = 7.40; the doubled branch is listed on its own,
    born at that point, with period ≈ 2T there; at n = 7.45 its orbit is stable, the original
    one unstable, and the time stepper settles on a cycle of two unequal crossing intervals
    whose sum is the doubled orbit's period (1e-6)."""
    from tests.continuation.branches.periodic_reference import mackey_glass, stepper_cycle
    path = _model_file(tmp_path, "mackey_glass_model", MACKEY_GLASS_FILE)
    code, out, _ = run(capsys, "orbits", f"{path}:mackey_glass", "--param", "n", "--range", "5:7.5",
                       "--at", "7.45", "--max-points", "200", "--period-doubling", "--json")
    assert code == 0
    first, doubled = json.loads(out)["branches"]
    assert first["born_at"] is None
    (pd,) = [p for p in first["special_points"] if p["kind"] == "period_doubling"]
    assert pd["refined"] and abs(pd["multiplier"]["re"] + 1) < 1e-8 and 7.3 < pd["value"] < 7.45
    assert doubled["born_at"] == {"branch": 0, "kind": "period_doubling", "value": pd["value"]}
    assert doubled["origin"]["kind"] == "period_doubling"
    near = min(doubled["orbits"], key=lambda o: abs(o["n"] - pd["value"]))
    assert abs(near["period_model"] / (2 * pd["period"]) - 1) < 0.01
    (single,) = _landed(first, 7.45)
    (twice,) = _landed(doubled, 7.45)
    assert single["stable"] is False and twice["stable"] is True
    _, _, intervals, _ = stepper_cycle(mackey_glass(7.45), np.array([0.5]), 1500.0, level=1.0)
    assert abs(intervals[-1] - intervals[-2]) > 1e-4
    assert abs((intervals[-1] + intervals[-2]) / twice["period_model"] - 1) < 1e-6
