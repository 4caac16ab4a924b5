"""The command-line contract (README, "Command line"), command by command (JSON shapes and exit codes)."""
import json
import math

import pytest

from continuation.cli import main
from models.pendulum.model import hopf_closed_form


def run_json(capsys, *argv):
    code = main(list(argv) + ["--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def test_models_lists_every_model(capsys):
    names = {m["name"] for m in run_json(capsys, "models")["models"]}
    assert {"pendulum", "pendulum-discrete", "rod-micro", "crawler", "growth"} <= names


def test_derive_passes_and_json(capsys):
    payload = run_json(capsys, "derive", "pendulum")
    assert payload["all_passed"] and len(payload["checks"]) >= 8


def test_roots_expr_qpmr_box(capsys):
    payload = run_json(capsys, "roots", "--expr", "s + (1+s)*exp(-s) + exp(-2*s)", "--box", "-6,1,0,60")
    assert len(payload["roots"]) == 20
    axis = [r for r in payload["roots"] if r["on_imaginary_axis"]]
    assert len(axis) == 10
    assert {"re", "im", "multiplicity"} <= set(payload["roots"][0])


def test_hopf_pendulum_json_contract(capsys):
    payload = run_json(capsys, "hopf", "pendulum", "--param", "y", "--range", "0.5:0.999")
    (point,) = payload["hopf_points"]
    y_star, xi = hopf_closed_form(1.0, 0.01, 0.8)
    assert point["value"] == pytest.approx(y_star, rel=1e-12)
    assert point["omega_hat"] == pytest.approx(xi, rel=1e-12)
    assert point["omega"] == pytest.approx(xi / 720.0, rel=1e-12)      # rad/s, τr = 12 min
    assert point["period"] == pytest.approx(2 * math.pi * 720.0 / xi, rel=1e-12)
    assert point["crossing"] == "to_unstable"
    assert point["criticality"] == "supercritical"
    assert point["certified"] is True
    assert point["transversality"] > 0


def test_hopf_rod_micro_in_hours(capsys):
    payload = run_json(capsys, "hopf", "rod-micro", "--param", "tau_g", "--range", "1h:50h")
    (point,) = payload["hopf_points"]
    assert point["value"] / 3600 == pytest.approx(3.5245, abs=1e-4)
    assert point["crossing"] == "to_stable" and point["certified"] is True


def test_check_counts(capsys):
    below = run_json(capsys, "check", "pendulum", "--set", "y=0.99")
    above = run_json(capsys, "check", "pendulum", "--set", "y=0.995")
    assert (below["unstable_roots"], above["unstable_roots"]) == (0, 2)
    assert below["certified"] and above["certified"]


def test_simulate_pendulum_limit_cycle(capsys):
    payload = run_json(capsys, "simulate", "pendulum", "--set", "y=0.995", "--t-end", "1500")
    assert payload["verdict"] == "limit_cycle"
    assert payload["period"] == pytest.approx(7.31, abs=0.02)       # dimensionless (t/τr)


def test_boundary_csv_and_closed_form(capsys, tmp_path):
    csv = tmp_path / "b.csv"
    payload = run_json(capsys, "boundary", "pendulum", "--x", "tau2", "--x-range", "0.001:0.05", "--y", "y",
                       "--y-range", "0.9:0.9999", "--points", "30", "--csv", str(csv))
    first = payload["curves"][0]["points"]
    for p in first:
        assert p["y"] == pytest.approx(hopf_closed_form(1.0, p["tau2"], 0.8)[0], abs=1e-10)
    assert csv.read_text().startswith("curve,tau2,y,xi")
    # every scan line searched, and the pendulum's roots with Re ω ≥ 0 proven below the box top
    assert payload["complete"] is True
    assert payload["failed_scan_lines"] == [] and payload["partial_scan_lines"] == []


def test_sweep_resumes(capsys, tmp_path):
    out = tmp_path / "s.jsonl"
    argv = ["sweep", "pendulum", "--grid", "tau2=0.001:0.05:3", "--grid", "y=0.9:0.999:3", "--out", str(out)]
    first = run_json(capsys, *argv)
    second = run_json(capsys, *argv)
    assert first["computed"] == 9 and second["computed"] == 0 and second["reused"] == 9
    header, *rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert header["parameters"] == ["tau2", "y"] and header["spec"]["model"] == "pendulum"
    assert header["spec"]["fixed"] == {"beta": 0.8, "tau1": 1.0}
    assert len(rows) == 9
    assert {"tau2", "y", "unstable_roots", "spectral_abscissa", "certified"} <= set(rows[0])


@pytest.mark.parametrize("N, w", [(15, 1.0), (20, 0.05), (12, 30.0)])
def test_crawler_gait_periodic(capsys, N, w):
    """The wavenumber is the integer k in 1..N/2 maximising sin θ/(a + b cos θ) at θ = 2πk/N,
    a = ℓ/3 + w/ℓ², b = ℓ/6 − w/ℓ² (the function whose stationary point gives (1.88)), and
    the gait is that travelling wave: consecutive phases differ by ±2πk/N."""
    payload = run_json(capsys, "crawler", "gait", "--N", str(N), "--p", "100", "--w", str(w), "--periodic")
    a, b = 1 / 3 + w, 1 / 6 - w
    ratio = [math.sin(2 * math.pi * k / N) / (a + b * math.cos(2 * math.pi * k / N))
             for k in range(1, N // 2 + 1)]
    expected = 1 + max(range(len(ratio)), key=ratio.__getitem__)
    assert payload["wavenumber"] == expected
    assert abs(payload["wavenumber_law"] - N / (2 * math.pi) * math.acos(0.5 * (6 * w - 1) / (3 * w + 1))) < 1e-12
    step = 2 * math.pi * expected / N
    for d in payload["phase_differences"]:
        assert min(abs(math.remainder(d - step, 2 * math.pi)),
                   abs(math.remainder(d + step, 2 * math.pi))) < 1e-8
    assert len(payload["moduli"]) == N and payload["mu_max"] > 0


def test_crawler_gait_bad_input(capsys):
    assert main(["crawler", "gait", "--N", "1", "--p", "100", "--w", "1"]) == 2
    assert "N must be" in capsys.readouterr().err


def test_simulate_rod_gravi_period_88_minutes(capsys):
    payload = run_json(capsys, "simulate", "rod-gravi", "--set", "ell_over_ell_c=0.91", "--t-end", "30h")
    assert payload["verdict"] == "limit_cycle"
    assert payload["period"] / 60 == pytest.approx(88, rel=0.01)      # thesis: ≈ 88 min


def test_simulate_rod_gravi_in_3d_goes_circular(capsys):
    """--dimension 3: the 3D rod (3.20) with η = 0 from a near-pendular start; the orbit turns
    circular at the planar flutter period (≈ 88 min)."""
    payload = run_json(capsys, "simulate", "rod-gravi", "--set", "ell_over_ell_c=0.91",
                       "--dimension", "3")
    assert payload["verdict"] == "limit_cycle" and payload["orbit"] == "circular"
    assert payload["period"] / 60 == pytest.approx(88, rel=0.01)
    assert payload["parameters"]["eta"] == 0.0 and payload["axis_ratio"] > 0.9


def test_simulate_shoot_reports_window_periods(capsys):
    """The growing shoot's JSON summary carries the window-by-window dominant period (τe =
    24 min in the first hours) and the length, which must follow the growth motion (B.56)."""
    payload = run_json(capsys, "simulate", "shoot", "--t-end", "3h")
    assert payload["window_periods_s"] and all(
        abs(p / 60 - 24.0) < 0.05 * 24.0 for p in payload["window_periods_s"])
    # (B.56) with ℓ0 = 6.8 cm < ℓg = 7 cm, τg = 40 h: exponential growth to ℓg at
    # t0 = τg ln(ℓg/ℓ0), then ℓ = ℓg (1 + (t − t0)/τg)
    tau_g = 40 * 3600.0
    t0 = tau_g * math.log(0.07 / 0.068)
    assert payload["length_start_m"] == pytest.approx(0.068, rel=1e-12)
    assert payload["length_end_m"] == pytest.approx(0.07 * (1 + (3 * 3600.0 - t0) / tau_g), rel=1e-12)


@pytest.mark.parametrize("argv, message", [
    (["simulate", "rod-gravi", "--dimension", "4"], "dimension must be one of 2, 3 for rod-gravi; got 4"),
    (["simulate", "rod-gravi", "--dimension", "3.5"], "dimension must be one of 2, 3 for rod-gravi; got 3.5"),
    (["simulate", "pendulum", "--dimension", "3"], "dimension: pendulum has a single simulation"),
])
def test_simulate_dimension_bad_input(capsys, argv, message):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_hopf_rod_gravi_contract(capsys):
    payload = run_json(capsys, "hopf", "rod-gravi", "--param", "ell_over_ell_c", "--range", "0.5:0.97")
    (point,) = payload["hopf_points"]
    assert round(point["ell_over_ell_c"], 3) == 0.895                  # thesis Fig. 3.3b
    assert point["ell"] == pytest.approx(0.071, abs=5e-4)               # ≈ 7.1 cm
    assert point["crossing"] == "to_unstable" and point["certified"] is True


def test_check_rod_gravi_counts(capsys):
    below = run_json(capsys, "check", "rod-gravi", "--set", "ell_over_ell_c=0.85")
    above = run_json(capsys, "check", "rod-gravi", "--set", "ell_over_ell_c=0.95")
    assert (below["unstable_roots"], above["unstable_roots"]) == (0, 2)
    assert below["certified"] is False     # notched contour around ω = 0 and an estimated radius: not a proof
