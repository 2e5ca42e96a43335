import numpy as np
import pytest

from fracmesh.dimension import box_counts, count_boxes, fit_dimension, mesh_dimension


def _cantor(level: int) -> np.ndarray:
    """Left ends of the 2**level intervals of the middle-thirds Cantor set (D = log 2 / log 3)."""
    pts = np.array([0.0])
    for k in range(1, level + 1):
        pts = np.concatenate([pts, pts + 2.0 / 3**k])
    return pts[:, None]


def test_counts_exact_on_a_lattice():
    # 11 x 11 lattice of spacing 0.1: boxes of 0.1 hold one point each, 0.2 merge pairs
    g = np.stack(np.meshgrid(np.arange(11) * 0.1, np.arange(11) * 0.1), -1).reshape(-1, 2)
    assert count_boxes(g, 0.1) == 121
    assert count_boxes(g, 1e-3) == 121
    assert count_boxes(g, 100.0) == 1
    np.testing.assert_array_equal(box_counts(g, [0.1, 100.0]), [121, 1])


@pytest.mark.parametrize("k", [2, 3, 7])
def test_line_has_dimension_one_in_any_embedding(k):
    t = np.linspace(0, 1, 20001)
    direction = np.arange(1, k + 1, dtype=float)
    pts = t[:, None] * direction / np.linalg.norm(direction)
    d = np.geomspace(1e-3, 3e-2, 8)
    fit = fit_dimension(d, box_counts(pts, d))
    assert fit.dimension == pytest.approx(1.0, abs=0.03)
    assert fit.stderr < 0.02


@pytest.mark.parametrize("k", [2, 4])
def test_plane_has_dimension_two(k):
    g = np.stack(np.meshgrid(np.linspace(0, 1, 301), np.linspace(0, 1, 301)), -1).reshape(-1, 2)
    pts = np.concatenate([g, np.zeros((len(g), k - 2))], axis=1)
    d = np.geomspace(0.01, 0.1, 6)
    assert fit_dimension(d, box_counts(pts, d)).dimension == pytest.approx(2.0, abs=0.08)


def test_cantor_set():
    pts = _cantor(12)
    d = 3.0 ** -np.arange(3, 10)
    assert fit_dimension(d, box_counts(pts, d)).dimension == pytest.approx(np.log(2) / np.log(3), abs=0.03)


def test_mesh_dimension_known_sets():
    """D_m is a *lower* estimate (its fit runs up to boxes holding the whole set):
    close to 1 for a line, between 1.4 and 2 for a square, unchanged by padding dimensions."""
    t = np.linspace(0, 1, 2000)
    line = np.stack([t, 2 * t, 3 * t], 1)
    d_line = mesh_dimension(line)
    assert d_line == pytest.approx(1.0, abs=0.1)
    assert mesh_dimension(np.concatenate([line, np.zeros((len(line), 8))], 1)) == d_line
    g = np.stack(np.meshgrid(np.linspace(0, 1, 200), np.linspace(0, 1, 200)), -1).reshape(-1, 2)
    assert 1.4 < mesh_dimension(g) <= 2.0


def test_degenerate_inputs_are_defined():
    assert mesh_dimension(np.zeros((1, 11))) == 0.0
    assert mesh_dimension(np.ones((50, 3))) == 0.0
    assert mesh_dimension(np.array([[0.0, 0.0], [1.0, 1.0]])) == 0.0
    assert mesh_dimension(np.zeros((0, 3))) == 0.0
    two = fit_dimension([0.1, 0.2], [4, 2])
    assert two.dimension == pytest.approx(1.0) and two.stderr == np.inf
    with pytest.raises(ValueError, match="two distinct box sizes"):
        fit_dimension([0.1], [3])
    with pytest.raises(ValueError, match="non-finite"):
        count_boxes(np.array([[np.nan, 0.0]]), 0.1)
    with pytest.raises(ValueError, match="positive"):
        count_boxes(np.zeros((2, 2)), 0.0)
