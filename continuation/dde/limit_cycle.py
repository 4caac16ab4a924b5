"""Limit-cycle analysis of a simulated time series: verdict, period, amplitude, growth rate.

Rules (all thresholds are parameters of :func:`analyse_time_series`):

- The signal u = x − equilibrium is cut at its upward zero crossings; a *cycle* is the
  interval between two consecutive ones.  The *envelope* is the sequence of extrema of |u|
  on each half-cycle (parabolic refinement of the sampled maximum).
- With the stepper's dense output (``solution``), crossings and extrema are roots of the
  step polynomials and of their derivatives (:func:`dense_crossings`, :func:`dense_extrema`),
  so period and amplitude carry the integration error only; from samples alone the
  crossings are linearly interpolated and the amplitude is the sampled max − min (biased
  low by ~(ω Δt)²/8 of the amplitude).
- ``oscillates``: at least two sign changes of u whose half-cycle extrema stand above the
  noise floor ``noise * max|u|``.
- Verdict
    * "diverges" if u is not finite or max|u| over the last cycles exceeds ``blowup`` times
      the initial amplitude;
    * "decays" if the final amplitude is below ``decay_fraction`` times the initial one;
    * "limit_cycle" (``settled``) if the relative change of the amplitude per cycle over the
      last ``cycles`` cycles stays below ``cycle_tol`` *and* the amplitude has settled: the
      cycle amplitudes of the last three windows of ``cycles`` cycles, extrapolated
      geometrically (A_n = A* + c ρ^n; linearly over ``LINEAR_HORIZON`` windows when the
      changes do not shrink), leave less than ``cycle_tol`` (relative) to go;
    * otherwise, by the trend of the amplitude over the last windows: "growing" (still
      increasing), "decays" (decreasing towards zero) or "not_settled" (decreasing towards
      a cycle, or changes of either sign), with ``settled = False``: run longer.
      ``amplitude_trend`` is the relative change per cycle over the last window and
      ``projected_change`` the relative distance left to the extrapolated amplitude.
- Period: mean of the last ``cycles`` cycle lengths, ``period_spread`` their standard
  deviation.  Amplitude: half the peak-to-peak range of the last cycle.
- Growth rate: least-squares slope of log(envelope) against time in an early window, to be
  compared with Re ω of the rightmost characteristic root (linear theory).
- Orbit of a 3D tip (projection on the (e1, e3) plane): ratio of the principal axes
  (sqrt of the covariance eigenvalue ratio) over the last cycles; < 0.1 "pendular",
  > 0.9 "circular", otherwise "elliptic".
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

from continuation.records import to_jsonable

PENDULAR_BELOW = 0.1
#: windows over which an amplitude change that does not shrink is extrapolated (_settling)
LINEAR_HORIZON = 100
CIRCULAR_ABOVE = 0.9


@dataclass(frozen=True)
class LimitCycleAnalysis:
    """What a time series does in the long run, with the numbers needed to judge it.

    Times and rates are in the units of the ``t`` given (the model's time unit).
    """

    verdict: str                      # "decays" | "limit_cycle" | "diverges" | "growing" | "not_settled"
    settled: bool                     # False when the run was too short to be sure
    oscillates: bool
    period: float                     # nan when fewer than two cycles
    period_spread: float
    amplitude: float                  # half peak-to-peak over the last cycles
    initial_amplitude: float
    amplitude_change_per_cycle: float  # max |relative change| over the last cycles
    growth_rate: float                # slope of log envelope in the early window
    growth_window: tuple[float, float]
    cycles_used: int
    n_cycles: int
    orbit: Optional[str] = None       # "pendular" | "elliptic" | "circular" (3D only)
    axis_ratio: Optional[float] = None
    message: str = ""
    amplitude_trend: float = math.nan     # relative amplitude change per cycle, last window
    projected_change: float = math.nan    # relative distance to the extrapolated amplitude
    dense: bool = False               # crossings and extrema from the dense output

    def to_json(self) -> dict:
        return to_jsonable(self)


def _check_series(t, x):
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or x.shape != t.shape:
        raise ValueError(f"t and x must be 1-D arrays of equal length; got shapes "
                         f"{t.shape} and {x.shape}")
    if len(t) < 8:
        raise ValueError(f"time series must have at least 8 samples; got {len(t)}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return t, x


#: step polynomials are searched on [−η, 1 + η]: a root on a step boundary (the stepper
#: hits the delay's discontinuity points, where extrema of periodic solutions often lie) is
#: then seen by one of the two neighbouring polynomials at least; duplicates are merged
_STEP_MARGIN = 1e-6


def _unit_roots(coef: np.ndarray, iterations: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """Roots in [−η, 1 + η] of the polynomials Σ_j coef[i, j] θ^j, all rows at once.

    Each interval is cut into 2d + 2 pieces (d the degree); a sign change on a piece is
    bisected ``iterations`` times (to the rounding of θ).  Two roots on one piece (a double
    root or two within 1/(2d + 2) of a step) are not seen: the steps of an accurate run are
    short against the period.  Returns (row index, θ) of every root found."""
    m, d1 = coef.shape
    if m == 0 or d1 < 2:
        return np.empty(0, dtype=int), np.empty(0)
    grid = np.linspace(-_STEP_MARGIN, 1.0 + _STEP_MARGIN, 2 * d1 + 1)
    powers = grid[:, None] ** np.arange(d1)
    values = coef @ powers.T                                   # (m, pieces + 1)
    lo_v, hi_v = values[:, :-1], values[:, 1:]
    rows, piece = np.nonzero((np.signbit(lo_v) != np.signbit(hi_v)) & (hi_v != 0))
    a, b = grid[piece], grid[piece + 1]
    c = coef[rows]
    fa = lo_v[rows, piece]
    exps = np.arange(d1)
    for _ in range(iterations):
        mid = 0.5 * (a + b)
        fm = np.einsum("ij,ij->i", c, mid[:, None] ** exps)
        left = np.signbit(fm) != np.signbit(fa)
        b = np.where(left, mid, b)
        a = np.where(left, a, mid)
        fa = np.where(left, fa, fm)
    return rows, 0.5 * (a + b)


def dense_crossings(solution, component: int, level: float, t_from: float, t_to: float,
                    upward: bool = True) -> np.ndarray:
    """Times in [t_from, t_to] where x_component crosses ``level`` (upwards, or both ways),
    as roots of the dense output's step polynomials (``solution``: a
    :class:`continuation.dde.solution.Solution`), sorted."""
    t_start, h, coef = solution.component_polynomials(component, t_from, t_to)
    coef = coef.copy()
    coef[:, 0] -= level
    rows, theta = _unit_roots(coef)
    if upward:
        slope = np.einsum("ij,ij->i", coef[rows, 1:],
                          np.arange(1, coef.shape[1]) * theta[:, None] ** np.arange(coef.shape[1] - 1))
        rows, theta = rows[slope > 0], theta[slope > 0]
    times = t_start[rows] + theta * h[rows]
    keep = (times >= t_from) & (times <= t_to)
    times, steps = times[keep], h[rows][keep]
    order = np.argsort(times)
    return _merge(times[order], steps[order])[0]


def _merge(times: np.ndarray, steps: np.ndarray, *values: np.ndarray):
    """Drop a root that follows the previous one by less than 10η of its step: the same
    root seen by two neighbouring step polynomials."""
    if len(times) < 2:
        return (times, *values)
    fresh = np.concatenate(([True], np.diff(times) > 10 * _STEP_MARGIN * steps[1:]))
    return (times[fresh], *(v[fresh] for v in values))


def dense_extrema(solution, component: int, t_from: float, t_to: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of the local extrema of x_component in [t_from, t_to]: roots of the
    derivative of the dense output's step polynomials, values from the polynomials."""
    t_start, h, coef = solution.component_polynomials(component, t_from, t_to)
    d1 = coef.shape[1]
    derivative = coef[:, 1:] * np.arange(1, d1)
    rows, theta = _unit_roots(derivative)
    values = np.einsum("ij,ij->i", coef[rows], theta[:, None] ** np.arange(d1))
    times = t_start[rows] + theta * h[rows]
    keep = (times >= t_from) & (times <= t_to)
    times, steps, values = times[keep], h[rows][keep], values[keep]
    order = np.argsort(times)
    return _merge(times[order], steps[order], values[order])


def _settling(amps: np.ndarray, window: int) -> tuple[float, float]:
    """(trend per cycle, projected relative change) from the cycle amplitudes ``amps``.

    The last three windows of ``window`` cycles give means M1, M2, M3; with d1 = M2 − M1,
    d2 = M3 − M2 of one sign and |d2| < |d1| the approach is taken as geometric, ratio
    ρ = d2/d1 per window, and what is left is |d2| ρ/(1 − ρ); changes of either sign leave
    max(|d1|, |d2|); a change that does not shrink is extrapolated linearly over
    ``LINEAR_HORIZON`` windows (a drift at the level of the integration error, as on a
    neutral cycle, then still counts as settled).  Fewer than 3 ``window`` cycles: windows of
    len(amps) // 3 cycles; fewer than three cycles: only the last change is known (inf unless
    it is 0)."""
    last = amps[-1]
    if len(amps) < 2 or not last > 0:
        return math.nan, math.inf
    if len(amps) < 3:
        trend = (amps[-1] - amps[-2]) / last
        return trend, (0.0 if amps[-1] == amps[-2] else math.inf)
    window = min(window, len(amps) // 3)     # a short run: shorter windows
    m1, m2, m3 = (float(np.mean(amps[len(amps) - (3 - i) * window:
                                     len(amps) - (2 - i) * window or None])) for i in range(3))
    d1, d2 = m2 - m1, m3 - m2
    trend = d2 / window / last
    if d2 == 0:
        return trend, 0.0
    if d1 * d2 < 0:
        return trend, max(abs(d1), abs(d2)) / last
    if abs(d2) < abs(d1):
        rho = d2 / d1
        return trend, abs(d2) * rho / (1 - rho) / last
    return trend, LINEAR_HORIZON * abs(d2) / last


def upward_crossings(t: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Times where u crosses zero upwards, linearly interpolated."""
    i = np.flatnonzero((u[:-1] < 0) & (u[1:] >= 0))
    return t[i] - u[i] * (t[i + 1] - t[i]) / (u[i + 1] - u[i])


def _all_crossings(u: np.ndarray) -> np.ndarray:
    return np.flatnonzero(np.signbit(u[:-1]) != np.signbit(u[1:]))


def envelope(t: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of the extrema of |u| on each half-cycle between sign changes.

    The sampled maximum is refined by a parabola through it and its neighbours.  A
    non-oscillating signal yields its single extremum.
    """
    cuts = np.concatenate(([0], _all_crossings(u) + 1, [len(u)]))
    times, values = [], []
    a = np.abs(u)
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        if hi - lo < 3:
            continue
        j = lo + int(np.argmax(a[lo:hi]))
        if j in (lo, hi - 1) and lo != 0:
            continue
        tj, vj = t[j], a[j]
        if 0 < j < len(u) - 1:
            y0, y1, y2 = a[j - 1], a[j], a[j + 1]
            den = y0 - 2 * y1 + y2
            if den < 0:
                d = 0.5 * (y0 - y2) / den
                if abs(d) < 1:
                    step = t[j + 1] - t[j] if d > 0 else t[j] - t[j - 1]
                    tj, vj = tj + d * step, y1 - 0.25 * (y0 - y2) * d
        times.append(tj)
        values.append(vj)
    return np.array(times), np.array(values)


def growth_rate(t: np.ndarray, u: np.ndarray, window: tuple[float, float]) -> float:
    """Slope of log(envelope) in ``window``: the exponential rate σ of u ~ e^{σt}.

    For an oscillation the half-cycle extrema are used; for a monotone signal, log|u| itself.
    Returns nan when fewer than three points fall in the window.
    """
    ta, tb = window
    times, values = envelope(t, u)
    inside = (times >= ta) & (times <= tb) & (values > 0)
    if inside.sum() >= 3:
        return float(np.polyfit(times[inside], np.log(values[inside]), 1)[0])
    sel = (t >= ta) & (t <= tb) & (np.abs(u) > 0)
    if sel.sum() >= 3 and len(_all_crossings(u[sel])) == 0:
        return float(np.polyfit(t[sel], np.log(np.abs(u[sel])), 1)[0])
    return math.nan


def classify_orbit(e1: np.ndarray, e3: np.ndarray) -> tuple[str, float]:
    """Orbit shape of a tip projected on the (e1, e3) plane: (label, minor/major axis ratio).

    Thresholds: ratio < ``PENDULAR_BELOW`` (0.1) "pendular", > ``CIRCULAR_ABOVE`` (0.9)
    "circular", else "elliptic".
    """
    pts = np.column_stack([np.asarray(e1, float), np.asarray(e3, float)])
    pts = pts - pts.mean(axis=0)
    lam = np.linalg.eigvalsh(pts.T @ pts / len(pts))
    if lam[1] <= 0:
        return "pendular", 0.0
    ratio = float(math.sqrt(max(lam[0], 0.0) / lam[1]))
    if ratio < PENDULAR_BELOW:
        return "pendular", ratio
    if ratio > CIRCULAR_ABOVE:
        return "circular", ratio
    return "elliptic", ratio


def analyse_time_series(t, x, *, equilibrium: float = 0.0, cycles: int = 5,
                        cycle_tol: float = 1e-2, decay_fraction: float = 0.05,
                        blowup: float = 1e6, noise: float = 1e-9,
                        growth_window: tuple[float, float] | None = None,
                        tip: tuple[np.ndarray, np.ndarray] | None = None,
                        solution=None, component: int = 0) -> LimitCycleAnalysis:
    """Classify a scalar time series and measure its cycle.

    Parameters
    ----------
    t, x : ndarray (m,)
        Samples, t strictly increasing (sample densely: ≳ 20 points per cycle).
    equilibrium : float
        Value about which x oscillates.
    cycles : int
        Number of final cycles used for period, amplitude and convergence.
    cycle_tol : float
        Limit cycle when |relative amplitude change per cycle| < this.
    decay_fraction : float
        Decays when the final amplitude is below this fraction of the initial one.
    blowup : float
        Diverges when the final amplitude exceeds this multiple of the initial one.
    noise : float
        Relative level below which extrema are ignored for ``oscillates``.
    growth_window : (t_a, t_b), optional
        Early window for the growth-rate fit (default: second to fourth tenth of the span).
    tip : (e1, e3) arrays, optional
        Tip coordinates sampled at ``t`` for the orbit classification.
    solution : continuation.dde.solution.Solution, optional
        The run's dense output, of which ``x`` samples component ``component``: crossings
        (period) and extrema (amplitude) are then found on the interpolant.
    component : int
        Which component of ``solution`` x is.
    """
    t, x = _check_series(t, x)
    if cycles < 2:
        raise ValueError(f"cycles must be >= 2; got {cycles}")
    for name, value in (("cycle_tol", cycle_tol), ("decay_fraction", decay_fraction)):
        if not (0 < value < 1):
            raise ValueError(f"{name} must be in (0, 1); got {value}")
    span = t[-1] - t[0]
    if growth_window is None:
        growth_window = (t[0] + 0.1 * span, t[0] + 0.4 * span)
    nan = math.nan
    if not np.all(np.isfinite(x)):
        return LimitCycleAnalysis("diverges", True, False, nan, nan, math.inf, nan, nan, nan,
                                  tuple(growth_window), 0, 0, message="non-finite values")
    u = x - equilibrium
    a_max = float(np.max(np.abs(u)))
    initial = float(np.max(np.abs(u[t <= t[0] + 0.05 * span]))) or a_max
    env_t, env_v = envelope(t, u)
    significant = env_v > noise * max(a_max, 1e-300)
    oscillates = bool(significant.sum() >= 3)
    if solution is not None:
        ups = dense_crossings(solution, component, equilibrium, float(t[0]), float(t[-1]))
        ext_t, ext_v = dense_extrema(solution, component, float(t[0]), float(t[-1]))
    else:
        ups = upward_crossings(t, u)
    n_cycles = max(len(ups) - 1, 0)
    rate = growth_rate(t, u, growth_window)

    orbit = ratio = None
    trend = projected = nan
    if n_cycles >= 2 and oscillates:
        used = min(cycles, n_cycles)
        last = ups[-used - 1:]
        periods = np.diff(last)
        period, spread = float(periods.mean()), float(periods.std())
        # amplitudes of up to 3 windows of `used` cycles (the settling test), last `used` kept
        history = ups[-min(3 * used, n_cycles) - 1:]
        all_amps = []
        for lo, hi in zip(history[:-1], history[1:]):
            if solution is not None:
                sel = (ext_t >= lo) & (ext_t <= hi)
                values = ext_v[sel] - equilibrium
                if values.size == 0:
                    values = np.zeros(1)
            else:
                values = u[(t >= lo) & (t <= hi)]
            all_amps.append(0.5 * (values.max() - values.min()))
        all_amps = np.array(all_amps)
        amps = all_amps[-used:]
        amplitude = float(amps[-1])
        change = np.diff(amps) / amps[:-1] if len(amps) > 1 else np.array([nan])
        worst = float(np.max(np.abs(change)))
        mean_change = float(np.mean(change))
        trend, projected = _settling(all_amps, used)
        if tip is not None:
            e1, e3 = (np.asarray(v, float) for v in tip)
            sel = t >= last[0]
            orbit, ratio = classify_orbit(e1[sel], e3[sel])
    else:
        used, period, spread = 0, nan, nan
        tail = t >= t[0] + 0.9 * span
        amplitude = float(np.max(np.abs(u[tail])))
        head = float(np.max(np.abs(u[(t >= t[0] + 0.8 * span) & ~tail]))) \
            if np.any((t >= t[0] + 0.8 * span) & ~tail) else amplitude
        worst = nan
        mean_change = (amplitude - head) / head if head > 0 else 0.0

    if amplitude > blowup * initial:
        verdict, settled, msg = "diverges", True, "amplitude exceeded blowup x initial"
    elif amplitude < decay_fraction * initial:
        verdict, settled, msg = "decays", True, "amplitude below decay_fraction x initial"
    elif used >= 2 and worst < cycle_tol and projected < cycle_tol:
        verdict, settled, msg = "limit_cycle", True, "amplitude steady within cycle_tol"
    else:
        direction = trend if used >= 2 and math.isfinite(trend) else mean_change
        left = (f"; {projected:.2g} (relative) left to the extrapolated amplitude"
                if math.isfinite(projected) else "")
        if direction > 0:
            verdict, msg = "growing", f"amplitude still increasing ({direction:+.2g} per cycle{left}); run longer"
        elif used < 2 or (math.isfinite(projected) and projected >= 1 - decay_fraction):
            verdict, msg = "decays", "amplitude still decreasing; run longer"
        else:
            verdict, msg = "not_settled", (f"amplitude not settled ({direction:+.2g} per cycle{left}); "
                                           "run longer")
        settled = False
    return LimitCycleAnalysis(verdict=verdict, settled=settled, oscillates=oscillates,
                              period=period, period_spread=spread, amplitude=amplitude,
                              initial_amplitude=initial, amplitude_change_per_cycle=worst,
                              growth_rate=rate, growth_window=tuple(map(float, growth_window)),
                              cycles_used=used, n_cycles=n_cycles, orbit=orbit,
                              axis_ratio=ratio, message=msg, amplitude_trend=trend,
                              projected_change=projected, dense=solution is not None)


def windowed_dominant_period(t, x, window: float, step: float | None = None,
                             oversample: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """Dominant period of x in sliding windows (for the period-vs-time figure, Fig. 3.9).

    In each window of length ``window`` (advanced by ``step``, default window/2) the signal
    is resampled uniformly, detrended, Hann-tapered and zero-padded ``oversample`` times; the
    period is 1/f at the largest spectral peak (parabolic refinement in log power).

    Returns
    -------
    centres, periods : ndarray
        Window centres and periods (nan where the window holds no oscillation).
    """
    t, x = _check_series(t, x)
    if not (0 < window <= t[-1] - t[0]):
        raise ValueError(f"window must be in (0, {t[-1] - t[0]:g}]; got {window}")
    step = window / 2 if step is None else step
    if not (step > 0):
        raise ValueError(f"step must be > 0; got {step}")
    dt = float(np.median(np.diff(t)))
    m = max(int(round(window / dt)), 16)
    centres, periods = [], []
    start = t[0]
    while start + window <= t[-1] + 1e-12 * abs(t[-1]):
        grid = np.linspace(start, start + window, m, endpoint=False)
        seg = np.interp(grid, t, x)
        seg = seg - np.polyval(np.polyfit(grid - grid[0], seg, 1), grid - grid[0])
        seg = seg * np.hanning(m)
        n_fft = oversample * m
        power = np.abs(np.fft.rfft(seg, n_fft)) ** 2
        freqs = np.fft.rfftfreq(n_fft, d=window / m)
        k = int(np.argmax(power[1:])) + 1
        if power[k] <= 0 or k >= len(power) - 1:
            periods.append(math.nan)
        else:
            l0, l1, l2 = np.log(power[k - 1: k + 2] + 1e-300)
            den = l0 - 2 * l1 + l2
            d = 0.5 * (l0 - l2) / den if den < 0 else 0.0
            periods.append(1.0 / (freqs[k] + d * (freqs[1] - freqs[0])))
        centres.append(start + window / 2)
        start += step
    return np.array(centres), np.array(periods)
