"""Butcher tableaux of explicit embedded Runge–Kutta pairs with continuous extensions.

Each :class:`ButcherTableau` checks its own order conditions when it is built: the rows of
``A`` sum to ``c``, and for every rooted tree t with |t| ≤ p the elementary weight satisfies
b·Φ(t) = 1/γ(t) (Butcher's conditions; p = 5 gives the 17 conditions of Dormand–Prince).
The embedded weights ``b_hat`` are checked to their own order, and the continuous extension
b(θ) = P [θ, θ², ..., θ^d] to order ``dense_order``: b(θ)·Φ(t) = θ^{|t|}/γ(t).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

_TOL = 1e-13


@lru_cache(maxsize=None)
def rooted_trees(order: int) -> tuple:
    """All rooted trees with exactly ``order`` nodes, as canonical nested tuples of children."""
    if order == 1:
        return ((),)
    found = set()
    for tree in rooted_trees(order - 1):
        for grown in _grow(tree):
            found.add(grown)
    return tuple(sorted(found))


def _grow(tree: tuple):
    """Every tree obtained from ``tree`` by attaching one leaf to one of its nodes."""
    yield tuple(sorted(tree + ((),)))
    for i, child in enumerate(tree):
        for grown in _grow(child):
            yield tuple(sorted(tree[:i] + (grown,) + tree[i + 1:]))


def tree_size(tree: tuple) -> int:
    return 1 + sum(tree_size(c) for c in tree)


def tree_density(tree: tuple) -> float:
    """γ(t) = |t| Π γ(children)."""
    out = float(tree_size(tree))
    for c in tree:
        out *= tree_density(c)
    return out


def stage_weights(a: np.ndarray, tree: tuple) -> np.ndarray:
    """Φ-vector of a tree: componentwise product over children of A Φ(child); ones for a leaf."""
    out = np.ones(a.shape[0])
    for c in tree:
        out = out * (a @ stage_weights(a, c))
    return out


def order_defects(a: np.ndarray, b: np.ndarray, order: int) -> list[tuple[tuple, float]]:
    """(tree, b·Φ(t) − 1/γ(t)) for all trees with |t| ≤ order."""
    out = []
    for n in range(1, order + 1):
        for tree in rooted_trees(n):
            out.append((tree, float(b @ stage_weights(a, tree) - 1.0 / tree_density(tree))))
    return out


@dataclass(frozen=True, eq=False)
class ButcherTableau:
    """An explicit embedded pair with a polynomial continuous extension.

    Parameters
    ----------
    name : str
    c : ndarray (s,)
    a : ndarray (s, s), strictly lower triangular
    b : ndarray (s,)        weights of the propagated solution, order ``order``
    b_hat : ndarray (s,)    embedded weights, order ``error_order``
    dense : ndarray (s, d)  b_i(θ) = Σ_j dense[i, j] θ^{j+1}, order ``dense_order``
    fsal : bool             the last stage before the extras is evaluated at (t + h, y_new)
    extra_stages : int      trailing stages evaluated only after an accepted step, for the
                            continuous extension (their ``b`` weights are zero)
    b_hat_low : ndarray (s,), optional
        A second, lower-order embedded solution (order ``low_order``).  When given, the error
        norm is Hairer's DOP853 combination ‖e₅‖² / √(‖e₅‖² + 0.01 ‖e₃‖²), which behaves like
        the local error of the order-``error_order`` estimate (HNW I, §II.10).
    """

    name: str
    c: np.ndarray
    a: np.ndarray
    b: np.ndarray
    b_hat: np.ndarray
    dense: np.ndarray
    order: int
    error_order: int
    dense_order: int
    fsal: bool = True
    extra_stages: int = 0
    b_hat_low: np.ndarray | None = None
    low_order: int | None = None

    def __post_init__(self):
        for field in ("c", "a", "b", "b_hat", "dense") + (
                ("b_hat_low",) if self.b_hat_low is not None else ()):
            object.__setattr__(self, field, np.asarray(getattr(self, field), dtype=float))
        s = len(self.c)
        if self.a.shape != (s, s) or self.b.shape != (s,) or self.b_hat.shape != (s,):
            raise ValueError(f"{self.name}: inconsistent tableau shapes")
        if np.any(np.triu(self.a) != 0):
            raise ValueError(f"{self.name}: A must be strictly lower triangular (explicit method)")
        if np.max(np.abs(self.a.sum(axis=1) - self.c)) > _TOL:
            raise ValueError(f"{self.name}: rows of A do not sum to c")
        if not 0 <= self.extra_stages < s:
            raise ValueError(f"{self.name}: extra_stages must be in [0, {s}); "
                             f"got {self.extra_stages}")
        if self.extra_stages and np.any(self.b[s - self.extra_stages:] != 0):
            raise ValueError(f"{self.name}: the extra (dense-output) stages must have b = 0")
        self._check(self.b, self.order, "b")
        self._check(self.b_hat, self.error_order, "b_hat")
        if self.b_hat_low is not None:
            if self.b_hat_low.shape != (s,) or self.low_order is None:
                raise ValueError(f"{self.name}: b_hat_low needs shape ({s},) and low_order")
            self._check(self.b_hat_low, self.low_order, "b_hat_low")
        if np.max(np.abs(self.dense.sum(axis=1) - self.b)) > _TOL:
            raise ValueError(f"{self.name}: continuous extension b(1) differs from b")
        for theta in (0.25, 0.5, 0.8):
            bt = self.dense @ theta ** np.arange(1, self.dense.shape[1] + 1)
            for n in range(1, self.dense_order + 1):
                for tree in rooted_trees(n):
                    defect = bt @ stage_weights(self.a, tree) - theta ** n / tree_density(tree)
                    if abs(defect) > 1e-12:
                        raise ValueError(f"{self.name}: continuous extension fails the order-{n} "
                                         f"condition of tree {tree} at θ={theta} ({defect:.2e})")
        last = self.fsal_stage
        if self.fsal and not (self.c[last] == 1.0
                              and np.allclose(self.a[last], self.b, atol=_TOL)):
            raise ValueError(f"{self.name}: FSAL requires c = 1 and A[stage] = b for the stage "
                             f"before the extras (stage {last})")

    def _check(self, weights, order, label):
        for tree, defect in order_defects(self.a, weights, order):
            if abs(defect) > _TOL:
                raise ValueError(f"{self.name}: {label} fails the order-{tree_size(tree)} "
                                 f"condition of tree {tree} (defect {defect:.2e})")

    @property
    def stages(self) -> int:
        return len(self.c)

    @property
    def fsal_stage(self) -> int:
        """Index of the stage evaluated at (t + h, y_new) when ``fsal``."""
        return self.stages - self.extra_stages - 1

    @property
    def control_order(self) -> int:
        """q in the step-size law h_new = h · err^(−1/(q+1)): ``error_order``, or ``order − 1``
        for the combined DOP853 estimate (scipy's ``error_estimator_order = 7``)."""
        return self.error_order if self.b_hat_low is None else self.order - 1

    @property
    def error_weights_low(self) -> np.ndarray | None:
        """b − b_hat_low, or None."""
        return None if self.b_hat_low is None else self.b - self.b_hat_low

    @property
    def error_weights(self) -> np.ndarray:
        """e = b − b_hat: the local error estimate is h Σ e_i k_i."""
        return self.b - self.b_hat


def _dormand_prince() -> ButcherTableau:
    a = np.zeros((7, 7))
    a[1, :1] = [1 / 5]
    a[2, :2] = [3 / 40, 9 / 40]
    a[3, :3] = [44 / 45, -56 / 15, 32 / 9]
    a[4, :4] = [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729]
    a[5, :5] = [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656]
    b = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
    a[6] = b
    b_hat = np.array([5179 / 57600, 0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100,
                      1 / 40])
    # Shampine's 4th-order continuous extension (as in scipy's RK45 and MATLAB's ode45).
    dense = np.array([
        [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0, 0, 0, 0],
        [0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632],
        [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423]])
    c = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1, 1])
    return ButcherTableau("DP5", c, a, b, b_hat, dense, order=5, error_order=4, dense_order=4)


def _bogacki_shampine() -> ButcherTableau:
    a = np.zeros((4, 4))
    a[1, :1] = [1 / 2]
    a[2, :2] = [0, 3 / 4]
    b = np.array([2 / 9, 1 / 3, 4 / 9, 0])
    a[3] = b
    b_hat = np.array([7 / 24, 1 / 4, 1 / 3, 1 / 8])
    # Cubic Hermite interpolation written in the stage basis (scipy's RK23 P).
    dense = np.array([[1, -4 / 3, 5 / 9], [0, 1, -2 / 3], [0, 4 / 3, -8 / 9], [0, -1, 1]])
    c = np.array([0, 1 / 2, 3 / 4, 1])
    return ButcherTableau("BS3", c, a, b, b_hat, dense, order=3, error_order=2, dense_order=3)


def _dop853() -> ButcherTableau:
    from continuation.dde import dop853 as d
    return ButcherTableau("DOP853", d.C, d.A, d.B, d.B - d.E5, d.DENSE, order=8,
                          error_order=5, dense_order=7, fsal=True, extra_stages=3,
                          b_hat_low=d.B - d.E3, low_order=3)


DP5 = _dormand_prince()
BS3 = _bogacki_shampine()
DOP853 = _dop853()
TABLEAUX = {"DP5": DP5, "BS3": BS3, "DOP853": DOP853}
