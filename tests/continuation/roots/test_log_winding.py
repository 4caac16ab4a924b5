"""Argument principle in logarithmic mode (continuation/certificates/argument.py, log_f) and
the log accessors of BoundCharacteristic (continuation/equation/characteristic.py)."""
import cmath
import math

import numpy as np
import pytest

from continuation.certificates.argument import count_unstable, log_arg_change, rectangle, winding_number
from continuation.equation.characteristic import CharacteristicEquation, from_callables
from continuation.errors import NumericalFailure

ROOTS = (0.5 + 0.7j, 0.5 - 0.7j, 1.2 + 0.1j)


def _log(z, big=2000.0, jump=0):
    """log of e^{big + ω} Π(ω − r) (|·| ~ e^{2000} for the default), on a shifted branch
    (Im + 2π·jump)."""
    if any(z == r for r in ROOTS):
        raise NumericalFailure(f"log of zero at {z}")    # the contract of log_f
    out = big + z + sum(cmath.log(z - r) for r in ROOTS)
    return out + 2j * cmath.pi * jump


def _dlog(z, big=2000.0):
    return 1 + sum(1 / (z - r) for r in ROOTS)


def test_counts_roots_where_f_overflows():
    box = rectangle(0.0, 2.0, -2.0, 2.0)
    with pytest.raises(NumericalFailure, match="OverflowError"):
        winding_number(lambda z: cmath.exp(_log(z)), box)
    wind = winding_number(None, box, log_f=_log, dlog_f=_dlog)
    assert wind.count == 3 and wind.log_values is not None
    assert wind.log_min_abs > 1990 and np.isinf(wind.values).all()


def test_log_mode_matches_plain_mode_and_ignores_the_branch():
    box = rectangle(0.0, 2.0, -2.0, 2.0)
    f = lambda z: cmath.exp(_log(z, big=0.0))
    plain = winding_number(f, box, df=lambda z: _dlog(z, 0.0) * f(z))
    logged = winding_number(None, box, log_f=lambda z: _log(z, 0.0, jump=int(10 * z.real) - 3),
                            dlog_f=lambda z: _dlog(z, 0.0))
    assert plain.count == logged.count == 3
    assert len(plain.points) == len(logged.points)
    assert abs(plain.raw - logged.raw) < 1e-9
    secant = winding_number(None, box, log_f=lambda z: _log(z, 0.0))
    assert secant.count == 3


def test_log_mode_refuses_a_root_on_the_contour():
    box = rectangle(0.0, 1.2, -2.0, 2.0)          # Re 1.2 + 0.1i lies on the right edge
    with pytest.raises(NumericalFailure):
        winding_number(None, box, log_f=_log, dlog_f=_dlog, max_points=5000)


def _equation(with_log):
    kwargs = {}
    if with_log:
        kwargs = {"log_f": lambda z, big: _log(z, big), "dlog_f_domega": lambda z, big: _dlog(z, big)}
    return CharacteristicEquation(
        name="test", parameters=("big",), values={"big": 2000.0},
        f=lambda z, big: cmath.exp(_log(z, big)),
        df_domega=lambda z, big: _dlog(z, big) * cmath.exp(_log(z, big)),
        unstable_radius=lambda big: 2.0, **kwargs)


def test_bound_accessors_and_fallback():
    fn = _equation(True).bind()
    assert fn.has_log and abs(fn.log_f(0.3 + 0.2j) - _log(0.3 + 0.2j)) < 1e-12
    plain = _equation(False).bind(big=0.0)
    assert not plain.has_log
    z = 0.3 + 0.2j
    assert abs(cmath.exp(plain.log_f(z)) - plain.f(z)) < 1e-12 * abs(plain.f(z))
    assert abs(plain.dlog_f(z) - _dlog(z, 0.0)) < 1e-10
    assert from_callables(lambda z: z, lambda z: 1).log_f is None      # default None
    with pytest.raises(NumericalFailure):
        from_callables(lambda z: 0j, lambda z: 1).bind().log_f(0.5)


def test_count_unstable_uses_log_route():
    cert = count_unstable(_equation(True).bind(), radius=2.0)
    assert cert.unstable_roots == 3 and cert.evidence["evaluation"].startswith("log")
    with pytest.raises(NumericalFailure, match="OverflowError.*supply log_f"):
        count_unstable(_equation(False).bind(), radius=2.0)   # exit 3 on the command line


def test_array_pair_gives_the_same_partition_and_evaluates_each_point_once():
    """log_f_and_dlog (one array call for log Δ and Δ'/Δ) gives the partition, the count and
    the winding of the scalar log_f/dlog_f route; no point is evaluated twice, though each
    judged segment's middle is sampled before the segment is bisected there."""
    box = rectangle(0.0, 2.0, -2.0, 2.0)
    scalar_calls = []

    def log_f(z):
        scalar_calls.append(z)
        return _log(z)

    plain = winding_number(None, box, log_f=log_f, dlog_f=_dlog)
    seen = []

    def pair(z):
        seen.extend(z.tolist())
        return (np.array([_log(w) for w in z.tolist()]), np.array([_dlog(w) for w in z.tolist()]))

    paired = winding_number(None, box, log_f=_log, dlog_f=_dlog, log_f_and_dlog=pair)
    assert paired.count == plain.count == 3
    assert np.array_equal(paired.points, plain.points)
    assert paired.raw == plain.raw
    assert len(seen) == len(set(seen))
    # the scalar route too evaluates each point once (the middles were evaluated twice)
    scalar = [z for z in scalar_calls if isinstance(z, complex)]
    assert len(scalar) == len(set(scalar)) and set(scalar) == set(seen)


def test_array_pair_falls_back_to_the_scalar_forms_on_an_arithmetic_error():
    """An array form that cannot take a point (OverflowError, ZeroDivisionError) hands the
    batch to the scalar forms, whose failure is the NumericalFailure of the contract."""
    box = rectangle(0.0, 1.2, -2.0, 2.0)          # 1.2 + 0.1i lies on the right edge

    def pair(z):
        raise ZeroDivisionError("complex division by zero")

    ok = winding_number(None, rectangle(0.0, 2.0, -2.0, 2.0), log_f=_log, dlog_f=_dlog,
                        log_f_and_dlog=pair)
    assert ok.count == 3
    with pytest.raises(NumericalFailure):
        winding_number(None, box, log_f=_log, dlog_f=_dlog, log_f_and_dlog=pair, max_points=5000)


def test_array_pair_needs_the_scalar_derivative():
    with pytest.raises(ValueError, match="dlog_f"):
        winding_number(None, rectangle(0.0, 2.0, -2.0, 2.0), log_f=_log,
                       log_f_and_dlog=lambda z: (z, z))


MIRRORED = (0.5 + 0.7j, 0.5 - 0.7j, 1.2 + 0.1j, 1.2 - 0.1j, 0.9)


def _log_mirrored(z, shift=0.0):
    """log of e^{2000 + ω} Π(ω − r) over roots symmetric about the real axis (Δ(ω̄) =
    conj Δ(ω)), or with every root moved by ``shift`` (not symmetric for complex shift)."""
    return 2000.0 + z + sum(cmath.log(z - r - shift) for r in MIRRORED)


def _dlog_mirrored(z, shift=0.0):
    return 1 + sum(1 / (z - r - shift) for r in MIRRORED)


@pytest.mark.parametrize("shift, mirrored", [(0.0, True), (0.05j, False)])
def test_a_conjugate_symmetric_function_is_evaluated_on_one_half_of_the_contour(shift, mirrored):
    """With Δ(ω̄) = conj Δ(ω) declared (``mirror``) the array route evaluates the points of
    the upper half of a symmetric contour only, the lower half's values being their
    conjugates; the count and the winding are those of evaluating every point.  A function
    without the symmetry (roots moved by 0.05i), not declared, is evaluated everywhere."""
    box = rectangle(0.0, 2.0, -2.0, 2.0)
    seen = []

    def pair(z):
        seen.extend(z.tolist())
        return (np.array([_log_mirrored(w, shift) for w in z.tolist()]),
                np.array([_dlog_mirrored(w, shift) for w in z.tolist()]))

    everywhere = set()

    def log_f(z):
        everywhere.add(z)
        return _log_mirrored(z, shift)

    scalar = winding_number(None, box, log_f=log_f, dlog_f=lambda z: _dlog_mirrored(z, shift))
    paired = winding_number(None, box, log_f=lambda z: _log_mirrored(z, shift),
                            dlog_f=lambda z: _dlog_mirrored(z, shift), log_f_and_dlog=pair,
                            mirror=mirrored)
    expected = sum(1 for r in MIRRORED if 0 < (r + shift).real < 2 and abs((r + shift).imag) < 2)
    assert paired.count == scalar.count == expected == 5
    assert abs(paired.raw - scalar.raw) < 1e-9
    evaluated = seen
    below = [w for w in evaluated if w.imag < 0]
    if mirrored:
        assert not below
        assert len(evaluated) < 0.6 * len(everywhere)
        assert {w if w.imag >= 0 else w.conjugate() for w in paired.points.tolist()} <= set(evaluated)
    else:
        assert len(below) > 0.4 * len(everywhere)


def test_an_open_symmetric_path_is_evaluated_on_its_upper_half():
    """``log_arg_change`` with ``mirror``: the open path −2i → 2 − 2i → 2 + 2i → 2i (the
    outer part of a contour whose axis piece is followed otherwise) is evaluated above the
    real axis only; arg Δ changes by the same amount as without the mirror, and the path
    closed along the imaginary axis winds once per root inside (5)."""
    path = np.array([-2j, 2 - 2j, 2 + 2j, 2j])
    seen = []

    def pair(z):
        seen.extend(z.tolist())
        return (np.array([_log_mirrored(w) for w in z.tolist()]),
                np.array([_dlog_mirrored(w) for w in z.tolist()]))

    route = {"log_f": _log_mirrored, "dlog_f": _dlog_mirrored, "log_f_and_dlog": pair}
    plain, _ = log_arg_change(path, **route)
    everywhere = len(seen)
    seen.clear()
    mirrored, points = log_arg_change(path, **route, mirror=True)
    assert not [w for w in seen if w.imag < 0] and len(seen) < 0.6 * everywhere
    assert abs(mirrored - plain) < 1e-9
    axis, _ = log_arg_change(np.array([2j, -2j]), log_f=_log_mirrored, dlog_f=_dlog_mirrored)
    assert round((mirrored + axis) / (2 * math.pi)) == 5
