"""The mesh as a Markov chain: transition matrix, lambda_2, mean first passage time, and the
uncertainty of each from the transition counts it was estimated from.

C is (S+1) x (S+1) counts (a mesh's or a sampled cell map's ``counts()``), index 0 the
absorbing failure state; T = C / rowsums is row-stochastic; Q = T[1:, 1:] the transient block.
MFPT counts apex transitions (steps), the failing one included. The posterior draws T row by
row from Dirichlet(C_i + prior / |support_i|) over the row's observed targets plus failure
(non-reversible Bayesian Markov model, cf. Noe 2008 / deeptime), so a row that never failed
keeps a little failure mass: a never-failing mesh gets a finite upper end, not a proof of safety.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla

from fracmesh.mesh import Mesh

DENSE_LIMIT = 400
ROUNDING = 1e-12  # a chance of a fall below this is the rounding of a sum of probabilities: 0


def transition_matrix(mesh: Mesh) -> sp.csr_matrix:
    """(S+1, S+1) CSR row-stochastic matrix of a complete mesh (or sampled cell map)."""
    return from_counts(mesh.counts())


def from_counts(C: sp.spmatrix) -> sp.csr_matrix:
    """Row-normalised counts: the maximum-likelihood T. Every row needs a count."""
    C = sp.csr_matrix(C, dtype=np.float64)
    rs = np.asarray(C.sum(axis=1)).ravel()
    if np.any(rs <= 0):
        raise ValueError(f"{int(np.sum(rs <= 0))} states have no sampled transition")
    return sp.csr_matrix(sp.diags(1.0 / rs) @ C)


def _check_T(T: sp.spmatrix) -> sp.csr_matrix:
    T = sp.csr_matrix(T)
    n = T.shape[0]
    if T.shape != (n, n) or n < 1:
        raise ValueError(f"T must be square, got {T.shape}")
    if not np.allclose(np.asarray(T.sum(axis=1)).ravel(), 1.0, atol=1e-9):
        raise ValueError("T is not row-stochastic")
    if T[0, 0] != 1.0:
        raise ValueError("state 0 (failure) must be absorbing")
    return T


def never_failing(T: sp.spmatrix) -> np.ndarray:
    """Ids (>= 1) of the states from which failure is unreachable (closed classes)."""
    T = _check_T(T)
    reach = csgraph.breadth_first_order(T.T.tocsr(), 0, directed=True, return_predecessors=False)
    mask = np.ones(T.shape[0], dtype=bool)
    mask[reach] = False
    return np.flatnonzero(mask)


def lambda2(T: sp.spmatrix) -> float:
    """Largest eigenvalue of the transient block Q (the Perron root, real, in [0, 1]).

    Exactly 1.0 when some states never fail. ARPACK for large meshes, dense below
    ``DENSE_LIMIT`` states.
    """
    T = _check_T(T)
    return _lambda2(T, never_failing(T))


def _lambda2(T: sp.csr_matrix, closed: np.ndarray) -> float:
    return 1.0 if len(closed) else _perron(T[1:, 1:])


def _perron(Q: sp.csr_matrix) -> float:
    """Largest |eigenvalue| of the transient block."""
    n = Q.shape[0]
    if n == 0:
        return 0.0
    if n <= DENSE_LIMIT:
        ev = np.linalg.eigvals(Q.toarray())
    else:
        try:
            ev = spla.eigs(Q.astype(np.float64), k=1, which="LM", return_eigenvectors=False, maxiter=20000, tol=1e-12)
        except spla.ArpackNoConvergence as exc:
            ev = exc.eigenvalues
            if len(ev) == 0:
                raise ValueError("ARPACK did not converge on lambda_2") from None
    return float(np.max(np.abs(ev)))


def mfpt_eigen(T: sp.spmatrix) -> float:
    """Byl's estimate 1 / (1 - lambda_2); inf when some states never fail."""
    lam = lambda2(T)
    return float("inf") if lam >= 1.0 else 1.0 / (1.0 - lam)


def mfpt_exact(T: sp.spmatrix) -> np.ndarray:
    """(S,) expected steps to failure from each state 1..S: (I - Q) m = 1.

    States that can reach a never-failing class get inf (never a huge finite number).
    """
    T = _check_T(T)
    return _mfpt_exact(T, never_failing(T))


def _mfpt_exact(T: sp.csr_matrix, closed: np.ndarray) -> np.ndarray:
    n = T.shape[0] - 1
    m = np.full(n, np.inf)
    infinite = np.zeros(n + 1, dtype=bool)  # can reach a never-failing class
    if len(closed):
        back = T.T.tocsr()
        for c in closed:
            if not infinite[c]:
                infinite[csgraph.breadth_first_order(back, int(c), directed=True, return_predecessors=False)] = True
    finite = np.flatnonzero(~infinite[1:]) + 1
    if len(finite) == 0:
        return m
    Q = T[finite][:, finite]
    A = sp.identity(len(finite), format="csc") - Q.tocsc()
    m[finite - 1] = np.atleast_1d(spla.spsolve(A, np.ones(len(finite))))
    return m


@dataclass(frozen=True)
class MFPT:
    """lambda_2, 1/(1 - lambda_2), exact m per state (S,), and the never-failing state ids."""

    lambda2: float
    eigen: float
    exact: np.ndarray
    never_fail: np.ndarray


def analyse(T: sp.spmatrix) -> MFPT:
    """All MFPT quantities of T at once."""
    T = _check_T(T)
    closed = never_failing(T)
    lam = _lambda2(T, closed)
    return MFPT(lam, float("inf") if lam >= 1.0 else 1.0 / (1.0 - lam), _mfpt_exact(T, closed), closed)


def _survival(T: sp.spmatrix, starts: np.ndarray, horizons: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """(H,) P(no failure within k) = s Q^k 1 and (H,) sum over j < k of s Q^j 1, for each k of ``horizons`` (>= 1),
    the chain started uniformly on state ids ``starts`` (repeats for weight)."""
    return _survival_of(_check_T(T)[1:, 1:], starts, horizons)


def _survival_of(Q: sp.spmatrix, starts: np.ndarray, horizons: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """``_survival`` of the transient block Q (S, S)."""
    v = np.zeros(Q.shape[0])
    np.add.at(v, np.asarray(starts) - 1, 1.0 / len(starts))
    Qt = sp.csr_matrix(Q).T.tocsr()
    want = np.asarray(horizons, dtype=np.int64)
    alive, lived = np.empty(len(want)), np.empty(len(want))
    k, total = 0, 0.0
    for i in np.argsort(want, kind="stable"):
        while k < want[i]:
            total += v.sum()
            v, k = Qt @ v, k + 1
        alive[i], lived[i] = v.sum(), total
    return alive, lived


def fall_within(T: sp.spmatrix, starts: np.ndarray, horizons: list[int]) -> np.ndarray:
    """(H,) probability that the chain, started uniformly on state ids ``starts`` (repeats for weight), fails within k
    transitions, for each k of ``horizons`` (>= 1): 1 - s Q^k 1, the failing transition counted as in
    the MFPT (so sum over k >= 0 of 1 - fall_within(k) is the exact MFPT at ``starts``). Below 1 for every k
    where some start can reach a never-failing class."""
    out = 1.0 - _survival(T, starts, horizons)[0]
    return np.where(out < ROUNDING, 0.0, np.minimum(out, 1.0))  # a chain that cannot fail gives 0, not rounding error


def restricted_mean(T: sp.spmatrix, starts: np.ndarray, horizons: list[int]) -> np.ndarray:
    """(H,) E[min(T_fail, k)] for each k of ``horizons`` (>= 1), transitions to failure counted as in the MFPT,
    from ``starts`` as ``fall_within``: sum over j < k of s Q^j 1. A Monte Carlo whose rollouts stop at k, a
    censored one counted as k, has this as its mean, so the two compare with no censoring; finite where the
    MFPT is not, and the exact MFPT in the limit of k."""
    return _survival(T, starts, horizons)[1]


def failure_flux(T: sp.spmatrix, starts: np.ndarray) -> np.ndarray | None:
    """(S,) probability that the chain, started uniformly on state ids ``starts`` (repeats for weight), fails from
    each state.

    Expected visits v solve (I - Q)^T v = s; the flux is v_i T_i0 and sums to 1. None when
    some states never fail (failure is then not certain).
    """
    T = _check_T(T)
    if len(never_failing(T)):
        return None
    n = T.shape[0] - 1
    s = np.zeros(n)
    np.add.at(s, np.asarray(starts) - 1, 1.0 / len(starts))
    A = (sp.identity(n, format="csc") - T[1:, 1:].tocsc()).T.tocsc()
    visits = np.atleast_1d(spla.spsolve(A, s))
    return visits * T[1:, 0].toarray().ravel()


def mass_concentration(T: sp.spmatrix) -> tuple[np.ndarray, np.ndarray]:
    """The paper's cumulative mass curve, failure excluded.

    Column sums of the transient block, sorted descending, cumulated and
    normalised: returns (fraction of states (S,), fraction of mass (S,)).
    """
    T = _check_T(T)
    mass = np.asarray(T[1:, 1:].sum(axis=0)).ravel()
    n = len(mass)
    if n == 0 or mass.sum() == 0:
        return np.zeros(0), np.zeros(0)
    cum = np.cumsum(np.sort(mass)[::-1]) / mass.sum()
    return np.arange(1, n + 1) / n, cum


def _support(C: sp.csr_matrix) -> sp.csr_matrix:
    """The transient rows of C with an explicit (possibly zero) entry in the failure column."""
    c = C[1:].tocoo()
    n = C.shape[0] - 1
    rows = np.concatenate([c.row, np.arange(n)])
    cols = np.concatenate([c.col, np.zeros(n, dtype=c.col.dtype)])
    vals = np.concatenate([c.data, np.zeros(n)])
    out = sp.csr_matrix((vals, (rows, cols)), shape=(n, C.shape[1]))  # duplicates summed, zeros kept
    out.sort_indices()
    return out


def _posterior_chains(C: sp.spmatrix, draws: int, rng: np.random.Generator, prior: float):
    """``draws`` transient blocks Q (S, S), csr, from the Dirichlet posterior of the counts C (module docstring)."""
    C = sp.csr_matrix(C, dtype=np.float64)
    base = _support(C)
    sizes = np.diff(base.indptr)
    alpha = base.data + prior / np.repeat(sizes, sizes)
    for _ in range(draws):
        g = rng.gamma(alpha)
        rs = np.add.reduceat(g, base.indptr[:-1])
        yield sp.csr_matrix((g / np.repeat(rs, sizes), base.indices, base.indptr), shape=base.shape)[:, 1:]


def posterior(C: sp.spmatrix, starts: np.ndarray, draws: int, rng: np.random.Generator,
              prior: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(draws,) MFPT exact at ``starts`` (mean over those ids >= 1, repeats for weight) and (draws,) 1/(1 - lambda_2),
    each for T drawn from the Dirichlet posterior of the counts C (module docstring)."""
    starts = np.asarray(starts, dtype=np.int64)
    exact, eigen = np.empty(draws), np.empty(draws)
    for d, Q in enumerate(_posterior_chains(C, draws, rng, prior)):
        m = spla.spsolve((sp.identity(Q.shape[0], format="csc") - Q.tocsc()), np.ones(Q.shape[0]))
        exact[d] = float(np.mean(np.atleast_1d(m)[starts - 1]))
        lam = _perron(Q)
        eigen[d] = np.inf if lam >= 1.0 else 1.0 / (1.0 - lam)
    return exact, eigen


def posterior_survival(C: sp.spmatrix, starts: np.ndarray, horizons: list[int], draws: int, rng: np.random.Generator,
                       prior: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(draws, H) ``fall_within`` and (draws, H) ``restricted_mean`` at ``horizons`` from ``starts``, each for T drawn
    from the Dirichlet posterior of the counts C: their uncertainty from the counts, as ``posterior``'s for the
    MFPT. Costs max(horizons) sparse products a draw."""
    fall, lived = np.empty((draws, len(horizons))), np.empty((draws, len(horizons)))
    for d, Q in enumerate(_posterior_chains(C, draws, rng, prior)):
        alive, lived[d] = _survival_of(Q, starts, horizons)
        fall[d] = 1.0 - alive
    return fall, lived


def interval(draws: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """Central credible interval of posterior draws."""
    lo, hi = np.quantile(draws, [(1 - level) / 2, (1 + level) / 2])
    return float(lo), float(hi)


def chain_montecarlo(T: sp.spmatrix, starts: np.ndarray, rollouts: int, cap: int, rng: np.random.Generator):
    """Monte Carlo of the chain itself: ``rollouts`` walks from ``starts`` (ids >= 1, round robin),
    each to failure or ``cap`` steps; a ``fracmesh.montecarlo.MonteCarlo``."""
    from fracmesh.montecarlo import MonteCarlo

    T = _check_T(T)
    T.sort_indices()
    sizes = np.diff(T.indptr)
    row = np.repeat(np.arange(T.shape[0]), sizes)
    within = T.data.copy()
    for_rows = np.add.reduceat(within, T.indptr[:-1]) if len(within) else within
    cum = np.cumsum(within) - np.repeat(np.concatenate([[0], np.cumsum(for_rows)[:-1]]), sizes)
    grid = row + cum / np.repeat(for_rows, sizes)
    grid[T.indptr[1:] - 1] = np.arange(T.shape[0]) + 1.0  # each row's last entry closes it exactly
    state = np.asarray(starts, dtype=np.int64)[np.arange(rollouts) % len(starts)]
    steps = np.zeros(rollouts, dtype=np.int64)
    alive = state != 0
    # a walk in a state that cannot reach failure never fails (its successors cannot either): censored
    # at the cap without walking it, the same outcome the loop would reach
    closed = np.isin(state, never_failing(T))
    steps[closed] = cap
    walking = alive & ~closed
    for _ in range(cap):
        idx = np.flatnonzero(walking)
        if len(idx) == 0:
            break
        pos = np.searchsorted(grid, state[idx] + rng.random(len(idx)), side="right")
        state[idx] = T.indices[np.minimum(pos, len(grid) - 1)]
        steps[idx] += 1
        walking[idx] = state[idx] != 0
        alive[idx] = walking[idx]
    return MonteCarlo(steps, alive.copy(), cap)
