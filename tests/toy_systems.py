"""Toy step functions with exactly known reachable sets and absorption times (mesh contract)."""

import numpy as np


def halving(states, dist):
    """x' = round(x / 2) + d on the integers: from 0 with d in {-2..2} it reaches [-4, 4]."""
    nxt = np.round(states / 2) + dist
    return nxt, nxt, np.zeros(len(states), dtype=bool)


def walk(top: int):
    """Random walk x' = min(x + d, top) on the integers, failing at x' <= 0."""

    def step(states, dist):
        nxt = np.minimum(states + dist, top)
        failed = nxt[:, 0] <= 0
        return np.where(failed[:, None], np.nan, nxt), np.where(failed[:, None], np.nan, nxt), failed

    return step


def always_fails(states, dist):
    n = len(states)
    return np.full_like(states, np.nan), np.full_like(states, np.nan), np.ones(n, dtype=bool)


def rotation_2d(states, dist):
    """A contracting rotation with pushes and a failure region (x > 1.5): a richer mesh."""
    c, s = np.cos(0.7), np.sin(0.7)
    R = 0.9 * np.array([[c, -s], [s, c]])
    nxt = states @ R.T + dist
    failed = nxt[:, 0] > 1.5
    return nxt, nxt, failed


def mixing_hazard(p0: float):
    """x' = w on [0, 1) with pushes (w, u) ~ U(0, 1)^2, failing when u < p(x) = p0 (1 + cos 2 pi x).
    x' is independent of x, so from x0 the steps to failure are 1 + (1 - p(x0)) / p0 exactly."""

    def step(states, dist):
        p = p0 * (1 + np.cos(2 * np.pi * states[:, 0]))
        failed = dist[:, 1] < p
        nxt = np.where(failed[:, None], np.nan, dist[:, :1])
        return nxt, nxt, failed

    return step


def uniform_pushes(rng, n):
    """The (w, u) ~ U(0, 1)^2 pushes of ``mixing_hazard``."""
    return rng.random((n, 2))


def tripling_with_hole(states, dist):
    """The open map x' = 3x mod 1 on [0, 1) that fails from the middle third [1/3, 2/3): from a
    uniform start it survives n steps w.p. (2/3)^n, so its escape rate is ln 3/2, lambda_2 of its
    Ulam (transfer operator) matrix is 2/3 and the mean steps to failure is 3."""
    x = states[:, 0]
    failed = (x >= 1 / 3) & (x < 2 / 3)
    nxt = np.where(failed, np.nan, np.mod(3 * x, 1.0))[:, None]
    return nxt, nxt, failed


def finite_chain(hazard: np.ndarray, moves: np.ndarray):
    """A Markov chain on the integers 0..S-1 (states (n, 1), pushes (u, w) ~ U(0, 1)^2, ``uniform_pushes``): from x it
    fails when u < hazard[x], else moves to j with probability moves[x, j] (rows sum to 1) by inverse CDF of w. On
    boxes of size 1 every arrival in a box is the same state, so a sampled cell map's only error is its counts; the
    true transition matrix (failure first, as ``fracmesh.markov``'s) is ``finite_chain_matrix``."""
    cum = np.cumsum(moves, axis=1)

    def step(states, dist):
        x = states[:, 0].astype(int)
        failed = dist[:, 0] < hazard[x]
        nxt = np.where(failed, np.nan, (dist[:, 1:2] > cum[x]).sum(axis=1).astype(float))[:, None]
        return nxt, nxt, failed

    return step


def finite_chain_matrix(hazard: np.ndarray, moves: np.ndarray) -> np.ndarray:
    """(S+1, S+1) row-stochastic T of ``finite_chain``, index 0 the absorbing failure."""
    top = np.eye(1, len(hazard) + 1)
    return np.vstack([top, np.hstack([hazard[:, None], (1 - hazard)[:, None] * moves])])
