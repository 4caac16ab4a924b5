"""Simulation summaries and plots (JSON summary and plots of the thesis' kind)."""
import json

import matplotlib
import numpy as np

matplotlib.use("Agg")

from continuation.dde.limit_cycle import analyse_time_series  # noqa: E402
from continuation.records import to_jsonable  # noqa: E402
from continuation.dde.simulation import Simulation  # noqa: E402


def _run(**extra_and_measurements):
    t = np.linspace(0.0, 60.0, 1201)
    x = np.sin(t)
    measurements = extra_and_measurements.pop("measurements", {})
    return Simulation(model="toy", t=t, observable=x, observable_name="x",
                      analysis=analyse_time_series(t, x), extra=extra_and_measurements,
                      measurements=measurements)


def _titles(fig):
    return [ax.get_title() for ax in fig.axes]


def test_panels_follow_the_extra_series(tmp_path):
    import matplotlib.pyplot as plt
    t = np.linspace(0.0, 60.0, 1201)
    fig = _run().figure()
    assert _titles(fig) == ["toy: limit_cycle"]
    plt.close(fig)
    planar = [np.column_stack([np.linspace(0, a, 5), np.linspace(0, 1, 5), np.zeros(5)])
              for a in (-0.2, 0.0, 0.2)]
    fig = _run(phase={"x": np.sin(t), "y": np.cos(t), "xlabel": "x", "ylabel": "x'"},
               shapes=planar).figure()
    assert _titles(fig) == ["toy: limit_cycle", "phase portrait", "superposed shapes"]
    plt.close(fig)
    spatial = [s + np.array([0.0, 0.0, 0.1]) * s[:, [1]] for s in planar]
    tip = np.column_stack([np.cos(t), np.ones_like(t), np.sin(t)])
    fig = _run(shapes=spatial, tip=tip, orbit={"x": tip[:, 0], "y": tip[:, 2], "xlabel": "x1 (m)",
                                               "ylabel": "x3 (m)"}).figure()
    titles = _titles(fig)
    assert titles[1] == "shapes and tip trajectory" and titles[2].startswith("orbit:")
    assert fig.axes[1].name == "3d"
    plt.close(fig)
    path = tmp_path / "run.png"
    _run(shapes=spatial, tip=tip).plot(str(path))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_flat_data_are_not_drawn_to_an_equal_scale():
    import matplotlib.pyplot as plt
    t = np.linspace(0.0, 60.0, 1201)
    fig = _run(orbit={"x": np.cos(t), "y": 1e-6 * np.sin(t), "xlabel": "x1 (m)", "ylabel": "x3 (m)"}).figure()
    assert fig.axes[1].get_title().endswith("(axes not to scale)")
    plt.close(fig)


def test_measurements_go_into_the_json_summary():
    summary = _run(measurements={"window_periods_s": [1.0, 2.0]}).summary()
    assert summary["window_periods_s"] == [1.0, 2.0] and summary["verdict"] == "limit_cycle"
    json.dumps(to_jsonable(summary))


def test_a_measurement_may_not_shadow_a_summary_key():
    import pytest
    summary = _run(measurements={"window_periods_s": [1.0]}).summary()
    assert summary["window_periods_s"] == [1.0] and summary["period"] == pytest.approx(2 * np.pi, rel=1e-3)
    with pytest.raises(ValueError, match=r"measurements: names \['period'\] are summary keys"):
        _run(measurements={"period": 2.0}).summary()
