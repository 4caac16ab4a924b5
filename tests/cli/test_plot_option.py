"""``--plot F`` of ``motility roots``, ``check`` and ``hopf``: the picture shows what the
command computed (roots against Lambert W, the unstable count, the Hopf point against (3.10))."""
import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import continuation.plotting as plotting  # noqa: E402
from continuation.cli import main  # noqa: E402


@pytest.fixture
def drawn(monkeypatch):
    """Figures the command saved (and the files written)."""
    figures = []
    save = plotting.save

    def keep(fig, path, dpi=120):
        figures.append(fig)
        save(fig, path, dpi)
    monkeypatch.setattr(plotting, "save", keep)
    return figures


def _points(ax, marker):
    return np.concatenate([np.column_stack(line.get_data()) for line in ax.lines if line.get_marker() == marker
                           and len(line.get_xdata())] or [np.empty((0, 2))])


def test_roots_plot_shows_the_roots_and_the_box(tmp_path, drawn):
    from scipy.special import lambertw
    path = tmp_path / "roots.png"
    assert main(["roots", "--expr", "s + 1 + 0.5*exp(-s)", "--box=-6,1,-10,10", "--plot", str(path)]) == 0
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    ax = drawn[0].axes[0]
    shown = _points(ax, "o")
    expected = [complex(lambertw(-np.e / 2, k)) - 1 for k in (-1, 0, 1, -2)]   # |Im| < 10: four roots
    assert len(shown) == 4
    for w in expected:
        assert np.min(np.abs(shown[:, 0] + 1j * shown[:, 1] - w)) < 1e-9
    assert ax.patches[0].get_width() == 7.0 and ax.patches[0].get_height() == 20.0   # the contour


def test_check_plot_marks_the_unstable_roots(tmp_path, drawn):
    assert main(["check", "pendulum", "--set", "y=0.995", "--plot", str(tmp_path / "check.png")]) == 0
    ax = drawn[0].axes[0]
    unstable = _points(ax, "X")
    assert len(unstable) == 1 and unstable[0, 0] > 0        # the pair +-iξ: one drawn in Im ≥ 0
    assert (_points(ax, "o")[:, 0] <= 0).all()
    assert "certified 2 unstable root(s)" in ax.get_title()


def test_hopf_plot_marks_the_crossing(tmp_path, drawn):
    from models.pendulum.model import hopf_closed_form
    assert main(["hopf", "pendulum", "--param", "y", "--range", "0.9:0.999", "--plot", str(tmp_path / "h.png")]) == 0
    ax = drawn[0].axes[0]
    (mark,) = [line for line in ax.lines if line.get_label() == "Hopf point"]
    y_star = hopf_closed_form(1.0, 0.01, 0.8)[0]
    assert mark.get_xdata()[0] == pytest.approx(y_star, abs=1e-9) and mark.get_ydata()[0] == 0.0
    # the critical root is tracked from the crossing to both ends: its pieces share a colour
    colour = ax.lines[0].get_color()
    pieces = [line.get_data() for line in ax.lines if line.get_linestyle() == "-" and line.get_color() == colour]
    x = np.concatenate([np.asarray(px, float) for px, _ in pieces])
    re = np.concatenate([np.asarray(py, float) for _, py in pieces])
    away = np.abs(re) > 1e-9            # the crossing itself is Re ω = 0 to rounding, of either sign
    signs = np.sign(re[away][np.argsort(x[away])])
    assert (np.diff(signs) != 0).sum() == 1   # the tracked real part crosses zero once
