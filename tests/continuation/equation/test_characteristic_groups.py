"""Evaluators grouped by arithmetic (continuation/equation/characteristic.py)."""
import cmath

import mpmath
import pytest

from continuation.equation.characteristic import from_callables


def _hayes():
    """Δ = ω − a − b e^{−ω} (Hayes' equation), no joint call: the groups fall back to the
    separate calls."""
    return from_callables(lambda w, a, b: w - a - b * cmath.exp(-w),
                          lambda w, a, b: 1 + b * cmath.exp(-w),
                          f_mp=lambda w, a, b: w - a - b * mpmath.exp(-w),
                          df_mp=lambda w, a, b: 1 + b * mpmath.exp(-w),
                          parameters=("a", "b"), values={"a": -1.0, "b": 0.5})


def test_groups_without_joint_call_fall_back_to_separate_calls():
    eq = _hayes()
    fn = eq.bind()
    w = 0.3 + 1.1j
    assert fn.f_and_df(w) == (fn.f(w), fn.df(w))
    assert eq.double.name == "double" and eq.mp.name == "mpmath"
    assert eq.log is None and eq.ball is None
    value, slope = fn.log_f_and_dlog(w)
    assert abs(value - cmath.log(fn.f(w))) < 1e-15 and abs(slope - fn.df(w) / fn.f(w)) < 1e-15
    with mpmath.workdps(30):
        F, dF = fn.f_and_df_mp(w)
        assert abs(F - fn.f_mp(w)) == 0 and abs(dF - fn.df_mp(w)) == 0


def test_joint_call_is_used_when_given():
    from dataclasses import replace
    eq = _hayes()
    calls = []

    def joint(w, a, b):
        calls.append(w)
        return eq.f(w, a, b), eq.df_domega(w, a, b)
    fn = replace(eq, f_and_df=joint).bind()
    assert fn.f_and_df(0.2j) == (fn.f(0.2j), fn.df(0.2j)) and calls == [0.2j]


def test_ball_group_has_no_derivative():
    from dataclasses import replace
    eq = replace(_hayes(), f_acb=lambda w, a, b: w)
    with pytest.raises(NotImplementedError, match="ball arithmetic: no derivative"):
        eq.ball.f_and_df(0.1, -1.0, 0.5)
