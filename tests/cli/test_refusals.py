"""Inputs that crashed, hung, were silently ignored or gave unclear messages, each refused or
answered now: exit 2 with one line naming the parameter, or exit 3 for a numerical failure."""
from __future__ import annotations

import cmath
import math

import pytest

from continuation.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def refused(capsys, *argv, code=2):
    got, out, err = run(capsys, *argv)
    assert got == code, (argv, got, err)
    assert out == "" and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err
    return err.strip()


def test_alias_and_its_target_together_are_refused(capsys):
    """`check rod-gravi --set ell=5cm --set ell_over_ell_c=0.95` used ell_over_ell_c and
    dropped ell without a word."""
    err = refused(capsys, "check", "rod-gravi", "--set", "ell=5cm", "--set", "ell_over_ell_c=0.95")
    assert err == "motility: ell and ell_over_ell_c set the same parameter (ell); give one of them"


def test_a_parameter_given_twice_is_refused(capsys):
    err = refused(capsys, "check", "pendulum", "--set", "y=0.9", "--set", "y=0.95")
    assert err == "motility: --set: y given twice (y=0.9 and y=0.95); give it once"


def test_a_value_that_underflows_to_zero_is_refused(capsys):
    """`tau_rp=1e-400s` became 0.0 s, a value the user never gave."""
    err = refused(capsys, "check", "rod-micro", "--set", "tau_rp=1e-400s")
    assert err.startswith("motility: tau_rp: '1e-400s' is below the smallest positive double")
    # zero itself, where zero is outside the range, is refused by the range
    err = refused(capsys, "check", "rod-pg", "--set", "tau_mp=0")
    assert err == "motility: tau_mp must be in (0, inf) s; got 0"


@pytest.mark.parametrize("grid, message", [
    ("y=0.5:0.5:3", "--grid: need A < B for y with N = 3 points, got 'y=0.5:0.5:3'"),
    ("y=0.9:0.5:3", "--grid: need A < B for y with N = 3 points, got 'y=0.9:0.5:3'"),
    ("y=0.5:0.9:1", "--grid: N = 1 is a single point; give A = B (or N ≥ 2) for y, got 'y=0.5:0.9:1'"),
    ("y=0.5:0.9:100000000", "--grid: N must be an integer in [1, 100000] in 'y=0.5:0.9:100000000'"),
])
def test_sweep_ranges_refused_as_hopf_refuses_them(capsys, grid, message):
    assert refused(capsys, "sweep", "pendulum", "--grid", grid) == f"motility: {message}"


@pytest.fixture
def no_computation(monkeypatch):
    """Every route to the work itself raises: a refusal must come before any of it."""
    import continuation.atlas.sweep as sweep_module
    import continuation.boundaries.scan as scan
    import continuation.cli.simulate as simulate

    def started(*args, **kwargs):
        raise AssertionError("the computation was started before the input was checked")

    monkeypatch.setattr(scan, "stability_boundary", started)
    monkeypatch.setattr(sweep_module, "Sweep", started)
    monkeypatch.setattr(sweep_module, "grid", started)
    monkeypatch.setattr(simulate, "make_model", started)


def test_a_grid_too_large_in_all_is_refused_before_it_is_built(capsys, no_computation):
    err = refused(capsys, "sweep", "pendulum", "--grid", "y=0.5:0.9:3000", "--grid",
                  "tau2=0.001:0.01:3000")
    assert err == ("motility: --grid: at most 100000 points in all; got 9000000 (3000 x 3000); "
                   "split the sweep")


def test_report_only_names_the_valid_ids(capsys):
    err = refused(capsys, "report", "--only", "nosuch")
    assert err.startswith("motility: --only: unknown id nosuch; valid: alpha0, ")
    assert "fig3_1b" in err and "y_star" in err


@pytest.mark.parametrize("model", ["rod-3d", "shoot", "crawler", "growth"])
@pytest.mark.parametrize("argv", [["roots"], ["check"], ["hopf", "--param", "ell", "--range", "0:1"],
                                  ["boundary", "--x", "a", "--x-range", "0:1", "--y", "b",
                                   "--y-range", "0:1"],
                                  ["sweep", "--grid", "ell=0:1:2"]])
def test_models_without_a_characteristic_equation_name_what_they_support(capsys, model, argv):
    """These 20 cases raised a NotImplementedError traceback."""
    err = refused(capsys, argv[0], model, *argv[1:])
    assert f"model: {model} has no characteristic equation" in err
    supported = "derive, crawler gait" if model == "crawler" else "derive, simulate"
    assert err.endswith(f"{model} supports: {supported}")


@pytest.mark.parametrize("argv, message", [
    (["check", "pendulum", "--set", "tau1=1e300"], "motility: tau1 must be in (0, 50]; got 1e+300"),
    (["check", "rod-micro", "--set", "tau_mp=1e-300"], "motility: tau_mp must be in [14.4, 7.2e+08] s"),
])
def test_extreme_values_are_outside_the_certified_ranges(capsys, argv, message):
    """ArithmeticError tracebacks from the radius bound: these values are outside the ranges
    the stability certificates handle, and refused as such (exit 2, one line)."""
    assert refused(capsys, *argv).startswith(message)


def test_crawler_overflow_and_eigen_failures_are_numerical_failures(capsys):
    """`--ell 1e200` raised OverflowError; `--w 1e308` was reported as bad input (exit 2);
    `--T 1e-308` printed a NaN euler_lagrange_residual with exit 0."""
    assert "OverflowError" in refused(capsys, "crawler", "gait", "--N", "5", "--p", "2", "--w", "1",
                                      "--ell", "1e200", code=3)
    assert "Eigenvalues did not converge" in refused(capsys, "crawler", "gait", "--N", "5", "--p", "2",
                                                     "--w", "1e308", code=3)
    assert "euler_lagrange_residual not finite" in refused(capsys, "crawler", "gait", "--N", "5", "--p",
                                                           "2", "--w", "1", "--T", "1e-308", code=3)


def test_crawler_size_is_bounded(capsys):
    """`--N 100000` tried to allocate 74.5 GiB."""
    assert refused(capsys, "crawler", "gait", "--N", "100000", "--p", "2", "--w", "1") == \
        "motility: N must be an integer in [2, 2000]; got 100000"


@pytest.mark.parametrize("argv, message", [
    (["boundary", "pendulum", "--x", "tau2", "--x-range", "0.001:0.05", "--y", "y", "--y-range",
      "0.9:0.999", "--csv", "."], "--csv: . is a directory; give a file name"),
    (["boundary", "pendulum", "--x", "tau2", "--x-range", "0.001:0.05", "--y", "y", "--y-range",
      "0.9:0.999", "--csv", "/proc/x/b.csv"], "--csv: folder /proc/x of /proc/x/b.csv does not exist"),
    (["boundary", "pendulum", "--x", "tau2", "--x-range", "0.001:0.05", "--y", "y", "--y-range",
      "0.9:0.999", "--regions", "-3"], "--regions must be an integer in [0, 200] (0: no regions); got -3"),
    (["sweep", "pendulum", "--grid", "y=0.9:0.99:3", "--plot", "/proc/x/p.png"],
     "--plot: folder /proc/x of /proc/x/p.png does not exist"),
    (["simulate", "pendulum", "--plot", "/proc/x/p.png"], "--plot: folder /proc/x of /proc/x/p.png does not exist"),
])
def test_outputs_and_sizes_checked_before_the_computation(capsys, no_computation, argv, message):
    """`--csv .` and `/proc/x/b.csv` crashed after minutes of work; `--regions -3` ended in
    numpy's "Number of samples, -3, must be non-negative" after the whole computation."""
    assert refused(capsys, *argv) == f"motility: {message}"


def test_simulate_t_end_is_bounded(capsys):
    """`simulate --t-end 1e9` ran without end."""
    assert refused(capsys, "simulate", "pendulum", "--t-end", "1e9") == \
        "motility: t_end must be in (0, 100000]; got 1e+09"
    assert refused(capsys, "simulate", "growth", "--t-end", "2000h") == \
        "motility: t_end must be in (0, 3.6e+06] s; got 7.2e+06"


def test_short_growth_run_uses_a_step_that_fits(capsys):
    """`simulate growth --t-end 1` was refused with "h must be in (0, 1]" (h never set), and
    `--t-end 1h` printed nothing."""
    code, out, err = run(capsys, "simulate", "growth", "--t-end", "1h")
    assert code == 0, err
    lines = {k.strip(): v for k, v in (line.split(":", 1) for line in out.strip().splitlines())}
    assert float(lines["h"]) == 180.0 and float(lines["ell_v_final"]) > 0
    code, out, err = run(capsys, "simulate", "growth", "--t-end", "1", "--json")
    assert code == 0, err


def test_a_flat_sum_of_61_terms_is_not_nested_too_deeply():
    """A sum of 61 terms was refused as "nested too deeply": a chain of + is one level."""
    from continuation.equation.expr import parse_expression
    text = "s + " + " + ".join(f"{k}*exp(-{k}*s)" for k in range(1, 62))
    equation = parse_expression(text)
    z = 0.3 + 0.2j
    expected = z + sum(k * cmath.exp(-k * z) for k in range(1, 62))
    slope = 1 - sum(k * k * cmath.exp(-k * z) for k in range(1, 62))
    assert abs(equation.f(z) - expected) < 1e-12 * abs(expected)
    assert abs(equation.df_domega(z) - slope) < 1e-12 * abs(slope)
    with pytest.raises(ValueError, match=r"expr: expression nested too deeply \(more than 60"):
        parse_expression("(" * 70 + "s" + ")" * 70 + "+" + "exp(" * 70 + "s" + ")" * 70)


def test_expr_evaluations_have_a_time_bound(capsys, monkeypatch):
    """A 2000-character sum of airyai terms ran past 25 minutes within the evaluation budget;
    the evaluations are bounded in time and end with exit 3 naming the bound."""
    import continuation.equation.expr as expr
    monkeypatch.setattr(expr, "MAX_SECONDS", 1.0)
    text = "s + " + " + ".join(f"airyai({99 - k}*s - 1)" for k in range(90))
    err = refused(capsys, "roots", "--expr", text, "--box", "-0.5,0.5,-0.5,0.5", code=3)
    assert err.startswith("motility: numerical failure: expr: evaluating the expression took "
                          "more than 1 s")


def test_dask_address_without_scheduler_is_a_quick_exit_3(capsys):
    """`--executor dask:tcp://127.0.0.1:1` waited 30 s and ended in an OSError traceback."""
    pytest.importorskip("dask.distributed")
    err = refused(capsys, "sweep", "pendulum", "--grid", "y=0.9:0.99:2", "--executor",
                  "dask:tcp://127.0.0.1:1", code=3)
    assert "no dask scheduler answered at tcp://127.0.0.1:1 within" in err


def test_sweep_resume_with_other_settings_is_refused(capsys, tmp_path):
    """The same --out with --set beta=3 reused the beta = 0.8 rows ([0, 2, 2, 2] instead of
    [2, 2, 2, 2]); a pendulum-discrete run resumed rows of a pendulum file."""
    out = tmp_path / "a.jsonl"
    grid = ["--grid", "y=0.99:0.999:4", "--out", str(out)]
    assert run(capsys, "sweep", "pendulum", *grid)[0] == 0
    err = refused(capsys, "sweep", "pendulum", *grid, "--set", "beta=3")
    assert "fixed.beta: 0.8 in the file, 3.0 now" in err
    err = refused(capsys, "sweep", "pendulum-discrete", *grid)
    assert "model: 'pendulum' in the file, 'pendulum-discrete' now" in err
    fresh = tmp_path / "b.jsonl"
    code, out_text, _ = run(capsys, "sweep", "pendulum", "--grid", "y=0.99:0.999:4", "--out",
                            str(fresh), "--set", "beta=3", "--json")
    import json
    assert code == 0 and [r["unstable_roots"] for r in json.loads(out_text)["rows"]] == [2, 2, 2, 2]
    assert math.isfinite(json.loads(out_text)["seconds"])
