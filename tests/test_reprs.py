"""Notebook display of the result records: the HTML parses as balanced tables that show the
record's numbers, and the pictures decode as PNG images."""
import cmath
import io
from html.parser import HTMLParser

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from continuation.atlas.sweep import SweepResult  # noqa: E402
from continuation.boundaries.tracer import BoundaryCurve  # noqa: E402
from continuation.branches.tracking import Branch  # noqa: E402
from continuation.dde.limit_cycle import analyse_time_series  # noqa: E402
from continuation.dde.simulation import Simulation  # noqa: E402
from continuation.equation.characteristic import from_callables  # noqa: E402
from continuation.records import Certificate, HopfPoint, html_table  # noqa: E402
from continuation.roots.box import roots_in_box  # noqa: E402

VOID = {"br", "img", "hr", "meta"}


class _Checker(HTMLParser):
    """Records the text and fails on a closing tag that does not match the open one."""

    def __init__(self):
        super().__init__()
        self.stack, self.text, self.tags = [], [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes <{self.stack[-1] if self.stack else None}>"
        self.stack.pop()

    def handle_data(self, data):
        self.text.append(data)


def parsed(markup: str) -> tuple[str, list]:
    checker = _Checker()
    checker.feed(markup)
    checker.close()
    assert not checker.stack, f"unclosed: {checker.stack}"
    return " ".join(checker.text), checker.tags


def decoded(png: bytes) -> np.ndarray:
    import matplotlib.image as mpimg
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    image = mpimg.imread(io.BytesIO(png), format="png")
    assert image.ndim == 3 and image.shape[0] > 50 and image.shape[1] > 50
    return image


def _stable_equation():
    """Δ = ω + 1 + 0.5 e^{−ω}: roots W_k(−e/2) − 1 (Lambert W)."""
    return from_callables(lambda w: w + 1 + 0.5 * cmath.exp(-w), lambda w: 1 - 0.5 * cmath.exp(-w), name="toy")


def _records():
    t = np.linspace(0.0, 60.0, 1201)
    values = np.linspace(0.0, 1.0, 6)
    roots = np.column_stack([-1.0 + values + 1j * (2 - values), -2.0 + 0.5j * values])
    theta = np.linspace(0, 2 * np.pi, 40)
    return {
        "HopfPoint": HopfPoint.from_crossing("y", 0.9930241, 0.12345, 2.5, (0.99, 0.995), certified=True),
        "Certificate": Certificate(2, "argument-principle", False, {"contour": "box", "winding": 2}),
        "RootSet": roots_in_box(_stable_equation().bind(), (-6.0, 1.0, -10.0, 10.0)),
        "Branch": Branch("a", values, roots),
        "BoundaryCurve": BoundaryCurve("tau_g", "ell_over_ell_c", 1 + np.cos(theta), 2 + np.sin(theta),
                                       0.86 + 0 * theta, 1e-12 + 0 * theta, ("closed",), 400),
        "SweepResult": SweepResult(("a", "b"), [{"a": 0.0, "b": 1.0, "unstable_roots": 0}], total=2,
                                   computed=1, errors=1),
        "Simulation": Simulation("toy", t, np.sin(t), "x (m)", analyse_time_series(t, np.sin(t))),
    }


RECORDS = _records()
SHOWN = {"HopfPoint": ["0.9930241", "0.12345", "to_unstable", "yes"],
         "Certificate": ["2", "argument-principle", "no"],
         "RootSet": ["winding count", "box (Re0, Re1, Im0, Im1)"],
         "Branch": ["a", "6", "completed"],
         "BoundaryCurve": ["tau_g × ell_over_ell_c", "40", "closed"],
         "SweepResult": ["a, b", "1 of 2", "no"],
         "Simulation": ["limit_cycle", "x (m)"]}


@pytest.mark.parametrize("name", sorted(RECORDS))
def test_html_repr_is_a_balanced_table_with_the_numbers(name):
    text, tags = parsed(RECORDS[name]._repr_html_())
    assert tags[0] == "table" and "tr" in tags and "td" in tags
    for shown in SHOWN[name]:
        assert shown in text, (shown, text)


def test_root_set_html_lists_each_root_computed():
    """The roots shown are those of ω + 1 + 0.5e^{−ω}: W_k(−e/2) − 1 for the branches k in the box."""
    from scipy.special import lambertw
    rootset = RECORDS["RootSet"]
    text, _ = parsed(rootset._repr_html_())
    assert f"{len(rootset)} root(s) in the box" in text
    expected = [complex(lambertw(-np.e / 2, k)) - 1 for k in (-1, 0, 1)]
    for w in expected:
        assert min(abs(r.omega - w) for r in rootset) < 1e-9
    assert text.count("multiplicity") == len(rootset) >= 3


@pytest.mark.parametrize("name", ["RootSet", "Branch", "BoundaryCurve", "Simulation"])
def test_png_repr_decodes(name):
    decoded(RECORDS[name]._repr_png_())


def test_empty_records_have_no_picture_rather_than_an_empty_one():
    assert Branch("a", np.array([]), np.zeros((0, 1), complex))._repr_png_() is None
    empty = BoundaryCurve("x", "y", np.array([]), np.array([]), np.array([]), np.array([]))
    assert empty._repr_png_() is None
    parsed(empty._repr_html_())


def test_html_table_escapes_and_shows_missing_values():
    text, _ = parsed(html_table("a <b>", [("x", None), ("y", "<script>")], note="n & m"))
    assert "a <b>" in text and "—" in text and "<script>" in text and "n & m" in text


def test_display_functions_for_other_result_types():
    """A result type without its own display code (e.g. a branch of periodic orbits) gets one
    from html_table and curves_figure + png_bytes."""
    from continuation.plotting import curves_figure, png_bytes
    values = np.linspace(0.99, 1.0, 11)
    fig = curves_figure(values, {"period": 2 * np.pi / (1 + values)}, xlabel="y (dimensionless)",
                        ylabel="period (τr)", marks={"Hopf point": 0.993})
    assert [line.get_label() for line in fig.axes[0].lines] == ["period", "Hopf point"]
    decoded(png_bytes(fig))
