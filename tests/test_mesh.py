import numpy as np
import pytest

from fracmesh.mesh import Mesh, build_mesh
from toy_systems import always_fails, halving, rotation_2d, walk

ONE = dict(center=np.zeros(1), scale=np.ones(1))
TWO = dict(center=np.zeros(2), scale=np.ones(2))
PUSH_2D = np.array([[0.3, 0.0], [0.0, 0.3], [-0.3, 0.1], [0.45, 0.2]])


def test_contraction_map_reaches_its_known_set():
    m = build_mesh(halving, np.zeros((1, 1)), np.arange(-2, 3.0)[:, None], 1.0, **ONE)
    assert m.complete and m.n_states == 9
    assert sorted(m.representatives[:, 0].tolist()) == list(range(-4, 5))
    # ids are assigned in FIFO discovery order: 0 (the seed), then -2, -1, 1, 2 from it
    np.testing.assert_array_equal(m.representatives[:5, 0], [0, -2, -1, 1, 2])
    np.testing.assert_array_equal(m.transitions[0], [2, 3, 1, 4, 5])
    assert m.failure_fraction == 0.0


def test_always_failing_system():
    m = build_mesh(always_fails, np.zeros((3, 2)) + [[0, 0], [1, 0], [0, 1]], PUSH_2D, 0.5, **TWO)
    assert m.n_states == 3 and (m.transitions == 0).all()


def test_box_key_uses_center_and_scale():
    # scale 2, box 1: 0 and 0.9 share a box (keys round(0.45) = 0), 0 and 1.1 do not
    m = build_mesh(halving, np.array([[0.0], [0.9], [1.1]]), np.zeros((1, 1)), 1.0, center=np.zeros(1), scale=np.full(1, 2.0))
    assert m.keys[:2, 0].tolist() == [0, 1] and m.n_states == 2


def test_ids_invariant_to_batch_size():
    seeds = np.array([[0.5, 0.0], [0.0, -0.5]])
    ref = build_mesh(rotation_2d, seeds, PUSH_2D, 0.1, batch_states=1, **TWO)
    assert ref.n_states > 100 and 0 < ref.failure_fraction < 1
    for b in (7, 1000):
        m = build_mesh(rotation_2d, seeds, PUSH_2D, 0.1, batch_states=b, **TWO)
        np.testing.assert_array_equal(m.representatives, ref.representatives)
        np.testing.assert_array_equal(m.keys, ref.keys)
        np.testing.assert_array_equal(m.transitions, ref.transitions)


def test_resume_after_kill_is_identical(tmp_path, capsys):
    seeds = np.array([[0.5, 0.0]])
    ref = build_mesh(rotation_2d, seeds, PUSH_2D, 0.1, batch_states=4, **TWO)
    calls = {"n": 0}

    def dying(s, d):
        calls["n"] += 1
        if calls["n"] > 10:
            raise KeyboardInterrupt
        return rotation_2d(s, d)

    def counting(step):
        """``step`` counting the transitions it is asked for, as the apex map counts policy steps."""
        def f(s, d):
            f.n += len(s)
            return step(s, d)
        f.n = 0
        return f

    ck = str(tmp_path / "ck.npz")
    first = counting(dying)
    with pytest.raises(KeyboardInterrupt):
        build_mesh(first, seeds, PUSH_2D, 0.1, batch_states=4, checkpoint=ck, checkpoint_seconds=0.0,
                   counters=lambda: {"transitions": first.n}, **TWO)
    partial = Mesh.load(ck)
    assert not partial.complete and 0 < partial.expanded < ref.n_states
    second = counting(rotation_2d)
    m = build_mesh(second, seeds, PUSH_2D, 0.1, batch_states=4, checkpoint=ck,
                   counters=lambda: {"transitions": second.n}, **TWO)
    np.testing.assert_array_equal(m.transitions, ref.transitions)
    np.testing.assert_array_equal(m.representatives, ref.representatives)
    assert m.complete
    # the work recorded is an uninterrupted build's, though the second process did only part of it
    assert m.meta["work"]["transitions"] == ref.transitions.size > second.n
    # a checkpoint of another build (another box, or another fingerprint) is discarded, not resumed
    ref2 = build_mesh(rotation_2d, seeds, PUSH_2D, 0.2, **TWO)
    for box, fp in ((0.1, "other"), (0.2, "")):
        partial.save(ck)
        m2 = build_mesh(rotation_2d, seeds, PUSH_2D, box, checkpoint=ck, fingerprint=fp, **TWO)
        assert "discarding checkpoint" in capsys.readouterr().err
        np.testing.assert_array_equal(m2.transitions, (ref if box == 0.1 else ref2).transitions)


def test_limits_mark_the_mesh_incomplete():
    m = build_mesh(rotation_2d, np.array([[0.5, 0.0]]), PUSH_2D, 0.05, max_states=50, **TWO)
    assert not m.complete and m.expanded < m.n_states
    assert (m.transitions[m.expanded :] == -1).all()


def test_save_load_roundtrip_and_bad_files(tmp_path):
    m = build_mesh(walk(6), np.array([[3.0]]), np.array([[-1.0], [1.0]]), 1.0, **ONE, meta={"agent": "toy"})
    p = tmp_path / "m.npz"
    m.save(p)
    back = Mesh.load(p)
    np.testing.assert_array_equal(back.transitions, m.transitions)
    assert back.transitions.dtype == np.int32 and back.keys.dtype == np.int32
    assert back.meta == {"agent": "toy", "fingerprint": ""} and back.complete and back.box_size == 1.0
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="not a fracmesh mesh file"):
        Mesh.load(junk)
    np.savez(tmp_path / "obj.npz", meta=np.array([object()], dtype=object))
    with pytest.raises(ValueError, match="not a fracmesh mesh file"):
        Mesh.load(tmp_path / "obj.npz")


def test_bad_arguments():
    with pytest.raises(ValueError, match="box_size must be positive"):
        build_mesh(halving, np.zeros((1, 1)), np.zeros((1, 1)), 0.0, **ONE)
    with pytest.raises(ValueError, match="do not match"):
        build_mesh(halving, np.zeros((1, 1)), np.zeros((1, 1)), 1.0, center=np.zeros(2), scale=np.ones(2))
    with pytest.raises(ValueError, match="non-finite key points"):
        build_mesh(lambda s, d: (s, s * np.nan, np.zeros(len(s), bool)), np.zeros((1, 1)), np.ones((1, 1)), 1.0, **ONE)


def test_builds_sharing_a_memo_equal_their_own_builds_and_simulate_less():
    """The meshes of one system at several boxes and two scales, built with one TransitionMemo, are the
    meshes each build gives alone, and the memo serves the states an earlier build expanded."""
    from fracmesh.mesh import TransitionMemo

    seeds = np.array([[0.5, 0.0], [0.0, -0.5]])
    builds = [(box, scale) for scale in (np.ones(2), np.array([0.7, 1.3])) for box in (0.05, 0.1, 0.2)]

    def counting(s, d):
        counting.n += len(s)
        return rotation_2d(s, d)

    counting.n = 0
    alone = [build_mesh(counting, seeds, PUSH_2D, box, center=np.zeros(2), scale=sc) for box, sc in builds]
    simulated_alone, counting.n = counting.n, 0
    memo = TransitionMemo(PUSH_2D)
    shared = [build_mesh(counting, seeds, PUSH_2D, box, center=np.zeros(2), scale=sc, batch_states=7, memo=memo)
              for box, sc in builds]
    for a, m in zip(alone, shared):
        for name in ("representatives", "keys", "transitions"):
            np.testing.assert_array_equal(getattr(m, name), getattr(a, name))
        assert m.complete == a.complete
    # every transition is either simulated or looked up, and the later builds look up a share of theirs
    assert counting.n + memo.reused == simulated_alone == sum(m.transitions.size for m in alone)
    assert memo.reused > 0.2 * simulated_alone
    with pytest.raises(ValueError, match="other disturbances"):
        build_mesh(rotation_2d, seeds, PUSH_2D[:2], 0.1, **TWO, memo=memo)
    # a memo that is full remembers nothing more: the same meshes, less reuse
    small = TransitionMemo(PUSH_2D, max_bytes=memo.nbytes / 10)
    capped = [build_mesh(rotation_2d, seeds, PUSH_2D, box, center=np.zeros(2), scale=sc, memo=small) for box, sc in builds]
    for a, m in zip(alone, capped):
        np.testing.assert_array_equal(m.transitions, a.transitions)
    assert 0 < small.reused < memo.reused and small.nbytes < memo.nbytes / 5
