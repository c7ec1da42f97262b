"""The certificate of a motion in numpy: clearances bounded on every interval of the edge parameter by
their proven speeds, refined by bisection (`certify_columns_np`), and the tolerances that say how tight
a reported bound is. The compiled twin (`compiled_certificates._certify`) repeats its rounds."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from spacearm_cli.core.arrays import FloatArray

# `certify_np` refines an edge until its certified lower bound on the clearance is within BOUND_GAP [m]
# or BOUND_FRACTION of the least clearance it evaluated (the larger), so that a path's reported minimum
# is a near-tight lower bound. A first-order bound converges slowly (the intervals it must split near a
# minimum grow as the inverse square root of the gap), so tighter costs seconds per path.
BOUND_GAP = 1e-4
BOUND_FRACTION = 0.01
# The certificates of edges start from this many equal intervals, then halve only those not settled (most
# edges settle on the first grid, so a finer one would only evaluate more configurations; the bounds'
# soundness does not depend on it).
EDGE_GRID = 16
# The bisection's budget: it stops after this many rounds of halving, or once it has evaluated this many
# configurations (an edge that grazes a shape; not free unless every interval was certified).
MAX_ROUNDS = 60
MAX_EVALUATIONS = 100_000


def certify_np(
    clear: Callable[[FloatArray], FloatArray],
    speed: float,
    grid: int = 64,
    max_rounds: int = MAX_ROUNDS,
    max_evaluations: int = MAX_EVALUATIONS,
    gap: float = BOUND_GAP,
) -> tuple[bool, float]:
    """Certify clearance > 0 on s in [0, 1] for a clearance function moving at most `speed` m per unit s;
    returns (free, lower bound [m]). `certify_columns_np` with one column: see there."""
    free, bounds = certify_columns_np(
        lambda s: clear(s)[:, None], speed, grid, max_rounds, max_evaluations, gap
    )
    return free, float(bounds[0])


def certify_columns_np(
    clear: Callable[[FloatArray], FloatArray],
    speed: float | FloatArray,
    grid: int = 64,
    max_rounds: int = MAX_ROUNDS,
    max_evaluations: int = MAX_EVALUATIONS,
    gap: float | FloatArray = BOUND_GAP,
    decide: int = 1,
    cap: float = np.inf,
) -> tuple[bool, FloatArray]:
    """Certify clearance > 0 on s in [0, 1], and bound each of several clearances along the way.

    `clear(s)` gives (K, C) clearances, column j moving at most `speed` (one for all, or (C,)) m per unit
    s; the first `decide` columns decide (all must stay positive), the others, such as the links'
    clearance to each other, are only bounded. Between two evaluated parameters s_a < s_b a clearance is
    at least ``max(c_a − B (s − s_a), c_b − B (s_b − s))``, whose least value is ``(c_a + c_b − B (s_b −
    s_a)) / 2``: the interval is certified when that is positive for every deciding column. Intervals are
    halved (all at once, in batches) until each is certified with bounds within `gap` [m] (or
    `BOUND_FRACTION`, the larger) of each column's least evaluated clearance, a deciding clearance <= 0
    is found (a collision), or `max_rounds` halvings or `max_evaluations` configurations did not settle
    it (an edge grazing an obstacle; not free unless every interval is certified). The deciding columns
    are tightened together, towards their least (the clearance to everything), or only towards `cap` if
    that is lower (a clearance known elsewhere on the path: the path's least bound cannot exceed it, so
    bounds above it need no tightening). `gap` may be one per column (``inf``: that column only bounded,
    not tightened). Returns (free, the certified lower bound of each column along the edge [m]; when not
    free, the least clearances found).
    """
    s = np.linspace(0.0, 1.0, grid + 1)
    c = clear(s)
    speeds = np.broadcast_to(np.asarray(speed, dtype=np.float64), (c.shape[1],))
    lowest = c.min(axis=0)
    if lowest[:decide].min() <= 0.0:
        return False, lowest
    lo, hi, c_lo, c_hi = s[:-1], s[1:], c[:-1], c[1:]
    settled = np.full(c.shape[1], np.inf)  # the least bounds of the intervals already settled
    evaluated = s.shape[0]
    for _ in range(max_rounds):
        bound = (c_lo + c_hi - speeds * (hi - lo)[:, None]) / 2
        least = lowest.copy()
        least[:decide] = min(float(lowest[:decide].min()), cap)
        with np.errstate(invalid="ignore"):  # inf - inf where a column has nothing to clear
            floor = np.where(np.isfinite(least), least - np.maximum(gap, BOUND_FRACTION * least), -np.inf)
        open_ = (bound[:, :decide] <= 0.0).any(axis=1) | (bound < floor).any(axis=1)
        if (~open_).any():
            settled = np.minimum(settled, bound[~open_].min(axis=0))
        if not open_.any():
            return True, settled
        lo, hi, c_lo, c_hi = lo[open_], hi[open_], c_lo[open_], c_hi[open_]
        evaluated += lo.shape[0]
        if evaluated > max_evaluations:
            break
        mid = (lo + hi) / 2
        c_mid = clear(mid)
        lowest = np.minimum(lowest, c_mid.min(axis=0))
        if lowest[:decide].min() <= 0.0:
            return False, lowest
        lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
        c_lo, c_hi = np.concatenate([c_lo, c_mid]), np.concatenate([c_mid, c_hi])
    bound = (c_lo + c_hi - speeds * (hi - lo)[:, None]) / 2
    if (bound[:, :decide] > 0.0).all():  # certified, only not as tight as asked
        return True, np.minimum(settled, bound.min(axis=0))
    return False, lowest
