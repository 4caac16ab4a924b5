"""A sweep over (τg, ℓ/ℓc) for rod-gravi agrees with `motility boundary`: a grid edge
changes unstable-root count (0 ↔ 2) exactly when the Hopf boundary crosses it."""
import functools

import numpy as np

from continuation.cli.atlas import sweep_point
from continuation.boundaries.scan import stability_boundary
from continuation.atlas.sweep import grid, sweep
from models.rods.gravi import RodGravi

HOUR = 3600.0


def _crosses(p, q, xs, ys):
    """Does segment p–q cross the polyline (xs, ys)?"""
    def orient(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
    for a, b in zip(zip(xs[:-1], ys[:-1]), zip(xs[1:], ys[1:])):
        if orient(p, q, a) != orient(p, q, b) and orient(a, b, p) != orient(a, b, q):
            return True
    return False


def test_sweep_cells_change_count_exactly_where_the_boundary_crosses(tmp_path):
    taus = (10 * HOUR, 50 * HOUR, 4)
    ells = (0.8, 0.97, 4)
    points = grid(tau_g=taus, ell_over_ell_c=ells)
    analysis = functools.partial(sweep_point, "rod-gravi", (), (("tau_g", "tau_g"), ("ell_over_ell_c", "ell_over_ell_c")))
    result = sweep(points, analysis, out=tmp_path / "atlas.jsonl")
    counts = {(r["tau_g"], r["ell_over_ell_c"]): r["unstable_roots"] for r in result.rows}
    assert set(counts.values()) == {0, 2}
    (curve,) = stability_boundary(RodGravi().characteristic(), ("tau_g", taus[0], taus[1]),
                                  ("ell_over_ell_c", ells[0], ells[1]), box=RodGravi.hopf_box, points=40)
    xs, ys = np.linspace(*taus), np.linspace(*ells)
    scale = (taus[1] - taus[0], ells[1] - ells[0])
    cx, cy = curve.x / scale[0], curve.y / scale[1]
    edges = 0
    for i, x in enumerate(xs):
        for j, yv in enumerate(ys):
            for di, dj in ((1, 0), (0, 1)):
                if i + di >= len(xs) or j + dj >= len(ys):
                    continue
                x2, y2 = xs[i + di], ys[j + dj]
                changed = counts[(x, yv)] != counts[(x2, y2)]
                crossed = _crosses((x / scale[0], yv / scale[1]), (x2 / scale[0], y2 / scale[1]), cx, cy)
                assert changed == crossed, ((x / HOUR, yv), (x2 / HOUR, y2), changed, crossed)
                edges += crossed
    assert edges >= 3


def test_rod_sweep_identical_across_executors(tmp_path):
    import pytest
    points = grid(tau_g=(15 * HOUR, 40 * HOUR, 2), ell_over_ell_c=(0.85, 0.95, 2))
    analysis = functools.partial(sweep_point, "rod-gravi", (), (("tau_g", "tau_g"), ("ell_over_ell_c", "ell_over_ell_c")))
    serial = sweep(points, analysis, executor="serial").rows
    processes = sweep(points, analysis, executor="processes", max_workers=2).rows
    assert processes == serial
    pytest.importorskip("dask.distributed")
    dask_rows = sweep(points, analysis, executor="dask", cluster_kwargs={"processes": False, "n_workers": 1}).rows
    assert dask_rows == serial


def test_exact_sweep_certifies_every_point_and_agrees_with_the_double_counts(tmp_path, capsys):
    """`motility sweep --exact`: every row is a proof (ball arithmetic with the rods' proven
    notch and radius), with the counts of the double-precision sweep; the results file names
    the exact analysis, so a double-precision file is not resumed as an exact one."""
    import json
    import pytest
    pytest.importorskip("flint", reason="python-flint (motility[certified]) is not installed")
    from continuation.cli import main
    out = tmp_path / "exact.jsonl"
    args = ["sweep", "rod-gravi", "--grid", "tau_g=10h:30h:2", "--grid", "ell_over_ell_c=0.7:0.95:2"]
    assert main(args + ["--out", str(tmp_path / "double.jsonl")]) == 0
    assert main(args + ["--exact", "--out", str(out)]) == 0
    capsys.readouterr()
    read = lambda path: [json.loads(line) for line in path.read_text().splitlines()[1:]]
    exact, double = read(out), read(tmp_path / "double.jsonl")
    assert all(row["certified"] and not row["unstable_roots_lower_bound"] for row in exact)
    assert [r["unstable_roots"] for r in exact] == [r["unstable_roots"] for r in double] == [0, 2, 0, 2]
    assert main(args + ["--exact", "--out", str(tmp_path / "double.jsonl")]) == 2
