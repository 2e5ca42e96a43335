"""The pooled box scale (fracmesh.scales): mixture moments with known answers, and its file."""

import numpy as np
import pytest

from fracmesh import scales


def test_pooled_scale_is_the_mixture_of_the_agents_statistics():
    # two agents: N(0, 1) and N(2, 3^2) in dimension 0; equal in dimension 1
    mu, sigma = scales.pooled(np.array([[0.0, 1.0], [2.0, 1.0]]), np.array([[1.0, 0.5], [3.0, 0.5]]))
    np.testing.assert_allclose(mu, [1.0, 1.0])
    # mixture variance: mean of variances (5) + variance of means (1) = 6
    np.testing.assert_allclose(sigma, [np.sqrt(6.0), 0.5])
    # a sample of the mixture has those moments
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0, 1, 200_000), rng.normal(2, 3, 200_000)])
    assert x.std() == pytest.approx(sigma[0], rel=0.01)


def test_scale_file_round_trip_and_checks(tmp_path):
    p = str(tmp_path / "s.json")
    scales.save(p, np.array([1.0, 2.0]), np.array([0.5, 0.25]), ["a", "b"])
    mu, sigma = scales.load(p, 2)
    np.testing.assert_array_equal(sigma, [0.5, 0.25])
    with pytest.raises(ValueError, match="11 values"):
        scales.load(p, 11)
    with pytest.raises(ValueError, match="positive"):
        scales.pooled(np.zeros((1, 2)), np.zeros((1, 2)))
    (tmp_path / "x.json").write_text('{"mu": [0], "sigma": [1]}')
    with pytest.raises(ValueError, match="not a fracmesh scale file"):
        scales.load(str(tmp_path / "x.json"), 1)
