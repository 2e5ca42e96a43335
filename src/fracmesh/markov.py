"""The mesh as a Markov chain: transition matrix, lambda_2, mean first passage time.

T is (S+1) x (S+1), row-stochastic, index 0 the absorbing failure state,
T_ij = (disturbances from i landing in j) / K. Q = T[1:, 1:] is the transient
block. MFPT counts apex transitions (steps), the failing one included.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla

from fracmesh.mesh import Mesh

DENSE_LIMIT = 400


def _require_complete(mesh: Mesh) -> None:
    if not mesh.complete or mesh.expanded < mesh.n_states:
        raise ValueError(
            f"mesh is incomplete ({mesh.expanded} of {mesh.n_states} states expanded): its unexpanded states "
            "would look like states that never fail; rebuild it without a size or time limit"
        )


def transition_matrix(mesh: Mesh) -> sp.csr_matrix:
    """(S+1, S+1) CSR row-stochastic matrix of a complete mesh."""
    _require_complete(mesh)
    s, k = mesh.transitions.shape
    rows = np.concatenate([[0], np.repeat(np.arange(1, s + 1), k)])
    cols = np.concatenate([[0], mesh.transitions.ravel().astype(np.int64)])
    vals = np.concatenate([[1.0], np.full(s * k, 1.0 / k)])
    T = sp.coo_matrix((vals, (rows, cols)), shape=(s + 1, s + 1)).tocsr()
    T.sum_duplicates()
    return T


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
    if len(closed):
        return 1.0
    Q = T[1:, 1:]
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


def failure_flux(T: sp.spmatrix, starts: np.ndarray) -> np.ndarray | None:
    """(S,) probability that the chain, started uniformly on state ids ``starts``, fails from each state.

    Expected visits v solve (I - Q)^T v = s; the flux is v_i T_i0 and sums to 1. None when
    some states never fail (failure is then not certain).
    """
    T = _check_T(T)
    if len(never_failing(T)):
        return None
    n = T.shape[0] - 1
    s = np.zeros(n)
    s[np.asarray(starts) - 1] = 1.0 / len(starts)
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
