"""Box-counting (Minkowski-Bouligand) dimension of point sets.

A box of size d holding point p is ``round(p / d)`` (element-wise, as integers).
N(d) is the number of distinct boxes; the dimension is the slope of log N
against log(1/d). ``mesh_dimension`` is the "lower mesh dimension" D_m of
Gillen & Byl (2020), used by the fractal reward. Points: (n, k), any k.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _as_points(points: np.ndarray) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    if points.ndim == 1:
        points = points[:, None]
    if points.ndim != 2:
        raise ValueError(f"points must have shape (n, k), got {points.shape}")
    if not np.all(np.isfinite(points)):
        raise ValueError("points has non-finite values")
    return points


def count_boxes(points: np.ndarray, box_size: float) -> int:
    """Number of distinct boxes ``round(p / box_size)`` among (n, k) points."""
    if not box_size > 0:
        raise ValueError(f"box size must be positive, got {box_size}")
    points = _as_points(points)
    if len(points) == 0:
        return 0
    keys = np.ascontiguousarray(np.round(points / box_size).astype(np.int64))
    rows = keys.view(np.dtype((np.void, keys.dtype.itemsize * keys.shape[1])))
    return int(np.unique(rows).size)


def box_counts(points: np.ndarray, box_sizes: np.ndarray) -> np.ndarray:
    """(m,) int box counts of (n, k) points for each of the (m,) box sizes."""
    points = _as_points(points)
    return np.array([count_boxes(points, d) for d in np.atleast_1d(box_sizes)], dtype=np.int64)


@dataclass(frozen=True)
class DimensionFit:
    """Least-squares slope of log N on log(1/d): ``dimension``, its standard error
    ``stderr`` (inf with only two sizes), the sizes/counts it was fitted on, and the line's
    ``intercept`` c (log N = D log(1/d) + c)."""

    dimension: float
    stderr: float
    box_sizes: np.ndarray
    counts: np.ndarray
    intercept: float


def fit_dimension(box_sizes: np.ndarray, counts: np.ndarray) -> DimensionFit:
    """Fit log N = D log(1/d) + c. Needs at least two distinct box sizes with N >= 1."""
    d = np.asarray(box_sizes, dtype=np.float64)
    n = np.asarray(counts, dtype=np.float64)
    if d.shape != n.shape or d.ndim != 1:
        raise ValueError(f"box_sizes and counts must be 1-D of one length, got {d.shape} and {n.shape}")
    if np.any(d <= 0) or np.any(n < 1):
        raise ValueError("box sizes must be positive and counts at least 1")
    if np.unique(d).size < 2:
        raise ValueError(f"a dimension fit needs at least two distinct box sizes, got {np.unique(d).size}")
    x, y = np.log(1.0 / d), np.log(n)
    A = np.stack([x, np.ones_like(x)], axis=1)
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    if len(x) > 2:
        resid = y - A @ coef
        s2 = resid @ resid / (len(x) - 2)
        stderr = float(np.sqrt(s2 / np.sum((x - x.mean()) ** 2)))
    else:
        stderr = float("inf")
    return DimensionFit(float(coef[0]), stderr, d, n.astype(np.int64), float(coef[1]))


def mesh_dimension(
    points: np.ndarray,
    init_box: float = 1e-2,
    factor: float = 1.5,
    upper_ratio: float = 0.8,
    max_sizes: int = 200,
) -> float:
    """The lower mesh dimension D_m of (n, k) points (Gillen & Byl 2020).

    Box sizes ``init_box * factor**j``: shrink from ``init_box`` until N reaches
    ``upper_ratio * n``, grow until N = 1; fit over the sizes with
    1 < N < upper_ratio * n. A set that never spans two such sizes (one point,
    repeated points, too few points) has D_m = 0.
    """
    fit = mesh_dimension_fit(points, init_box, factor, upper_ratio, max_sizes)
    return 0.0 if fit is None else fit.dimension


def mesh_dimension_fit(points: np.ndarray, init_box: float = 1e-2, factor: float = 1.5, upper_ratio: float = 0.8,
                       max_sizes: int = 200) -> DimensionFit | None:
    """The fit behind ``mesh_dimension`` (slope, its standard error, the sizes used); None where D_m = 0."""
    if factor <= 1 or init_box <= 0 or not 0 < upper_ratio <= 1:
        raise ValueError("need factor > 1, init_box > 0 and 0 < upper_ratio <= 1")
    points = _as_points(points)
    n = len(points)
    if n < 2 or np.ptp(points, axis=0).max() == 0:
        return None
    limit = upper_ratio * n
    finest = 1e-12 * max(1.0, float(np.abs(points).max()))  # below this, keys lose precision
    sizes, counts = [init_box], [count_boxes(points, init_box)]
    d = init_box
    while counts[0] < limit and len(sizes) < max_sizes and d / factor > finest:
        d /= factor
        sizes.insert(0, d)
        counts.insert(0, count_boxes(points, d))
    d = init_box
    while counts[-1] > 1 and len(sizes) < max_sizes:
        d *= factor
        sizes.append(d)
        counts.append(count_boxes(points, d))
    sizes_a, counts_a = np.array(sizes), np.array(counts)
    use = (counts_a > 1) & (counts_a < limit)
    if np.unique(sizes_a[use]).size < 2:
        return None
    return fit_dimension(sizes_a[use], counts_a[use])
