"""The sampled cell map (generalised cell mapping / Ulam) against maps with known answers, beside
the paper's one-representative mesh on the same maps."""

import numpy as np
import pytest

from fracmesh import markov
from fracmesh.cellmap import SampledMesh, build_sampled_mesh
from fracmesh.mesh import build_mesh
from toy_systems import mixing_hazard, tripling_with_hole, uniform_pushes

ONE = dict(center=np.zeros(1), scale=np.ones(1))


def exact_at(mesh, x0):
    T = markov.from_counts(mesh.counts())
    key = np.round(x0 / mesh.box_size)
    i = int(np.flatnonzero(mesh.keys[:, 0] == key)[0]) + 1
    return markov.analyse(T).exact[i - 1]


def test_sampled_estimate_converges_to_the_exact_hazard_mfpt():
    p0, x0 = 0.05, 0.25  # p(x0) = p0, so the true MFPT from x0 is 1/p0 = 20
    truth = 1 + (1 - p0 * (1 + np.cos(2 * np.pi * x0))) / p0
    errors = []
    for per_box, per_sample in ((1, 10), (10, 20), (40, 50)):
        m = build_sampled_mesh(mixing_hazard(p0), np.array([[x0]]), uniform_pushes, 0.05, **ONE,
                               samples_per_box=per_box, pushes_per_sample=per_sample, seed=3)
        errors.append(abs(exact_at(m, x0) / truth - 1))
    assert errors[-1] < 0.05
    assert errors[-1] < errors[0]


def test_paper_mesh_with_a_fixed_push_set_misses_the_hazard_at_every_box():
    # a fixed set of 10 pushes: the same few u values decide failure in every box, so the
    # estimate is that set's, and refining the boxes does not bring it closer
    p0, x0 = 0.05, 0.25
    pushes = uniform_pushes(np.random.default_rng(0), 10)
    step = mixing_hazard(p0)
    for box in (0.1, 0.05, 0.02):
        m = build_mesh(step, np.array([[x0]]), pushes, box, **ONE)
        est = exact_at(m, x0)
        assert not 0.8 < est / 20 < 1.25


def test_ulam_matrix_of_an_open_map_has_its_escape_rate():
    seeds = np.random.default_rng(1).random((200, 1))
    m = build_sampled_mesh(tripling_with_hole, seeds, lambda rng, n: np.zeros((n, 1)), 1 / 81, **ONE,
                           samples_per_box=30, pushes_per_sample=1, seed=0)
    r = markov.analyse(markov.from_counts(m.counts()))
    assert r.lambda2 == pytest.approx(2 / 3, rel=0.05)
    assert r.eigen == pytest.approx(3.0, rel=0.1)
    # one representative per box makes the deterministic map a deterministic chain: no escape rate
    p = build_mesh(tripling_with_hole, seeds, np.zeros((1, 1)), 1 / 81, **ONE)
    assert abs(markov.analyse(markov.transition_matrix(p)).lambda2 - 2 / 3) > 0.2


def test_ids_do_not_depend_on_the_batch_and_the_file_round_trips(tmp_path):
    args = (mixing_hazard(0.05), np.array([[0.25], [0.7]]), uniform_pushes, 0.1)
    kw = dict(**ONE, samples_per_box=3, pushes_per_sample=7, seed=5)
    a = build_sampled_mesh(*args, batch_samples=1, **kw)
    b = build_sampled_mesh(*args, batch_samples=50, **kw)
    for f in ("keys", "samples", "sample_box", "pushes", "targets"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
    assert np.bincount(a.sample_box).max() <= 3
    a.save(tmp_path / "m.npz")
    c = SampledMesh.load(tmp_path / "m.npz")
    assert (c.counts() != a.counts()).nnz == 0


def test_incomplete_sampled_mesh_has_no_chain():
    m = build_sampled_mesh(mixing_hazard(0.05), np.array([[0.25]]), uniform_pushes, 0.01, **ONE,
                           samples_per_box=2, pushes_per_sample=5, max_states=3)
    assert not m.complete
    with pytest.raises(ValueError, match="incomplete"):
        m.counts()


def test_checkpoint_of_other_inputs_is_discarded(tmp_path, capsys):
    ck = str(tmp_path / "ck.npz")
    kw = dict(**ONE, samples_per_box=2, pushes_per_sample=5, checkpoint=ck, checkpoint_seconds=0.0)
    build_sampled_mesh(mixing_hazard(0.05), np.array([[0.25]]), uniform_pushes, 0.01, max_states=5,
                       fingerprint="A", **kw)
    full = build_sampled_mesh(mixing_hazard(0.2), np.array([[0.25]]), uniform_pushes, 0.01, fingerprint="B", **kw)
    assert "discarding checkpoint" in capsys.readouterr().err
    fresh = build_sampled_mesh(mixing_hazard(0.2), np.array([[0.25]]), uniform_pushes, 0.01, fingerprint="B",
                               **{**kw, "checkpoint": None})
    np.testing.assert_array_equal(full.targets, fresh.targets)


def test_the_sampled_maps_posterior_intervals_cover_the_truth_at_their_level_and_are_as_wide_as_the_counts_justify():
    """Calibration: a 5-state chain whose boxes hold one state each, so a sampled map's only error is its counts
    (10 samples x 10 pushes a box, the reference runs' sampled map). Over 120 maps of it (push seeds 0-119), the 95 %
    posterior intervals (50 draws) of the MFPT, P(fall within 10) and E[min(T, 20)] from the seed box cover the true
    chain's in 0.88-1 of maps (measured 0.92-0.93; binomial SE 0.02), and their mean width is 0.75-1.33 x the 95 %
    spread of the point estimates across maps (3.92 SD; measured 0.94): neither overconfident nor wider than the counts
    make them. The same maps with 10 x their counts cover in 0.43 (width 0.3 x), with a quarter of them in 0.99-1
    (1.8-2 x), with a prior of 30 in 0.69-0.75 (0.7 x): each fails."""
    import scipy.sparse as sp

    from toy_systems import finite_chain, finite_chain_matrix

    hazard = np.array([0.02, 0.15, 0.05, 0.3, 0.1])
    moves = np.array([[0.1, 0.5, 0.2, 0.1, 0.1], [0.3, 0.1, 0.3, 0.2, 0.1], [0.2, 0.2, 0.2, 0.2, 0.2],
                      [0.6, 0.1, 0.1, 0.1, 0.1], [0.1, 0.1, 0.4, 0.1, 0.3]])
    start = np.array([1])  # the seed state 0's box: the first discovered

    def numbers(T):
        return [markov.mfpt_exact(T)[0], markov.fall_within(T, start, [10])[0], markov.restricted_mean(T, start, [20])[0]]

    truth = np.array(numbers(sp.csr_matrix(finite_chain_matrix(hazard, moves))))
    points, intervals = [], []
    for seed in range(120):
        m = build_sampled_mesh(finite_chain(hazard, moves), np.array([[0.0]]), uniform_pushes, 1.0, **ONE,
                               samples_per_box=10, pushes_per_sample=10, seed=seed)
        C, rng = m.counts(), np.random.default_rng(seed)
        exact, _ = markov.posterior(C, start, 50, rng)
        fall, lived = markov.posterior_survival(C, start, [10, 20], 50, rng)
        points.append(numbers(markov.from_counts(C)))
        intervals.append([markov.interval(exact), markov.interval(fall[:, 0]), markov.interval(lived[:, 1])])
    points, intervals = np.array(points), np.array(intervals)
    assert m.n_states == 5 and (m.counts()[1:].sum(axis=1) == 100).all()
    cover = ((intervals[:, :, 0] <= truth) & (truth <= intervals[:, :, 1])).mean(axis=0)
    width = (intervals[:, :, 1] - intervals[:, :, 0]).mean(axis=0) / (3.92 * points.std(axis=0))
    assert (cover >= 0.88).all(), cover
    assert ((0.75 <= width) & (width <= 1.33)).all(), width
