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
