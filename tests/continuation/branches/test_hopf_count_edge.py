"""A root with Re ω > 0 that leaves the Hopf box through its lower edge Im ω = im0.

That changes the number of roots with Re ω > 0 in the count strip without any crossing of the
imaginary axis, which no bisection of the parameter interval can explain: the search must fail,
at once and saying so, and must not fail when the root leaves on the left of the axis.

Δ(ω; p) = (ω − a)(ω − ā), a = c + i(3/2 − p): the root a moves straight down and meets the
lower edge Im ω = 1 of the box at p = 1/2 with Re ω = c.
"""
import mpmath
import pytest

from continuation.branches.hopf import hopf_points
from continuation.equation.characteristic import CharacteristicEquation
from continuation.errors import NumericalFailure

BOX = (-1.0, 1.0, 1.0, 3.0)


def descending_pair(c: float) -> CharacteristicEquation:
    def f(w, p):
        return w * w - 2 * c * w + c * c + (1.5 - p) ** 2

    def df(w, p):
        return 2 * w - 2 * c

    def df_dp(w, p):
        return -2 * (1.5 - p)

    def f_mp(w, p):
        return w * w - 2 * c * w + c * c + (mpmath.mpf(1.5) - p) ** 2

    def df_mp(w, p):
        return 2 * w - 2 * c

    return CharacteristicEquation(f"descending pair, Re = {c}", ("p",), {"p": 0.0}, f, df,
                                  {"p": df_dp}, f_mp, df_mp, kind="quasi-polynomial")


def test_root_leaving_through_the_lower_edge_on_the_right_fails_naming_it():
    with pytest.raises(NumericalFailure) as failure:
        hopf_points(descending_pair(0.3), "p", (0.0, 1.0), box=BOX)
    message = str(failure.value)
    assert "went from 1 to 0" in message
    assert "leaves through its bottom edge with Re ω > 0" in message
    # reported on the checkpoint interval holding p = 1/2 (the first, [0, 1/4], explains itself)
    assert "between p=0.5 and 0.75" in message
    p_exit = float(message.split("at p≈")[1].split(" ")[0])
    assert 0.5 <= p_exit <= 0.75


def test_root_leaving_through_the_lower_edge_on_the_left_is_no_failure():
    assert hopf_points(descending_pair(-0.3), "p", (0.0, 1.0), box=BOX) == []
