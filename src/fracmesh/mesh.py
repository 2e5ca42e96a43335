"""Reachable-state meshes: Algorithm 1 of Gillen & Byl over any batched step function.

``step(states (B, n), disturbances (B, k)) -> (next_states (B, n), key_points (B, m), failed (B,))``.
A point p's box key is ``round(((p - center) / scale) / box_size)`` (int32). The
failure state is id 0 (absorbing); mesh states get ids 1, 2, ... in the order the
FIFO exploration discovers them (seeds first, then each expanded state's
disturbances in order) -- the same ids whatever ``batch_states`` is, because the
queue is the id order and a batch's new keys are numbered in first-seen order.
A box's representative is the first state that reached it; exploration restarts
from it. Builds of one agent at several boxes or scales may share a ``TransitionMemo``: a
representative that an earlier build expanded, bit for bit, is not simulated again (exact, since
the step is batch-invariant). Knows nothing of the Hopper.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from fracmesh import atomic

StepFn = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
UNEXPANDED = -1
_KEY_LIMIT = np.iinfo(np.int32).max


class BoxMap:
    """What a mesh and a sampled cell map share: a dataclass whose boxes 1..S have keys (S, m),
    whose outcome rows ``OUTCOMES`` (R, K) hold landing ids (0 = failure, -1 = not expanded) of
    the boxes ``_row_boxes()`` (R,), and whose first ``expanded`` rows are done; ``meta`` keeps
    ``work``, the build's counters (policy steps, transitions, wall seconds) summed over resumes."""

    KIND: ClassVar[str]
    ARRAYS: ClassVar[tuple[str, ...]]
    OUTCOMES: ClassVar[str]

    def _row_boxes(self) -> np.ndarray:
        raise NotImplementedError

    @property
    def n_states(self) -> int:
        """Boxes reached, as the paper reports a mesh's size (failure state excluded)."""
        return len(self.keys)

    @property
    def failure_fraction(self) -> float:
        """Fraction of expanded transitions that end in failure."""
        t = getattr(self, self.OUTCOMES)[: self.expanded]
        return float((t == 0).mean()) if t.size else float("nan")

    def counts(self):
        """(S+1, S+1) sparse transition counts C_ij: transitions from box i landing in j (C_00 = 1,
        failure absorbing). ValueError for an incomplete build, whose unexpanded boxes would look
        like boxes that never fail."""
        import scipy.sparse as sp

        out = getattr(self, self.OUTCOMES)
        if not self.complete or self.expanded < len(out):
            raise ValueError(
                f"{self.KIND.replace('_', ' ')} is incomplete ({self.expanded} of {len(out)} rows expanded): its "
                "unexpanded boxes would look like boxes that never fail; rebuild it without a size or time limit")
        s, k = self.n_states, out.shape[1]
        rows = np.concatenate([[0], np.repeat(self._row_boxes().astype(np.int64), k)])
        cols = np.concatenate([[0], out.ravel().astype(np.int64)])
        c = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(s + 1, s + 1)).tocsr()
        c.sum_duplicates()
        return c

    def save(self, path: str | os.PathLike) -> None:
        meta = {**self.meta, "kind": self.KIND, "box_size": self.box_size, "expanded": self.expanded,
                "complete": self.complete}
        atomic.save_npz(path, meta, **{name: getattr(self, name) for name in self.ARRAYS})

    @classmethod
    def load(cls, path: str | os.PathLike):
        """Load a file of this kind (no pickles); ValueError naming the file if it is not one."""
        meta, a = atomic.load_npz(path, cls.KIND, cls.ARRAYS)
        meta.pop("kind")
        return cls(**a, box_size=float(meta.pop("box_size")), expanded=int(meta.pop("expanded")),
                   complete=bool(meta.pop("complete")), meta=meta)


@dataclass
class Mesh(BoxMap):
    """A reachable mesh. State id i >= 1 is row i - 1 of the arrays.

    representatives (S, n) float64, keys (S, m) int32, transitions (S, K) int32
    (next id per disturbance, 0 = failure, -1 = not expanded), seeds (s, n),
    disturbances (K, k), box_size, center (m,), scale (m,). ``complete`` is False
    when the build stopped at a size or time limit (then ``expanded`` < S).
    """

    KIND: ClassVar[str] = "mesh"
    ARRAYS: ClassVar[tuple[str, ...]] = ("representatives", "keys", "transitions", "seeds", "disturbances",
                                         "center", "scale")
    OUTCOMES: ClassVar[str] = "transitions"

    representatives: np.ndarray
    keys: np.ndarray
    transitions: np.ndarray
    seeds: np.ndarray
    disturbances: np.ndarray
    box_size: float
    center: np.ndarray
    scale: np.ndarray
    expanded: int
    complete: bool
    meta: dict[str, Any] = field(default_factory=dict)

    def _row_boxes(self) -> np.ndarray:
        return np.arange(1, self.n_states + 1)


Counters = Callable[[], dict[str, float]]


def open_checkpoint(path: str | None, load: Callable[[str], BoxMap], matches: Callable[[BoxMap], bool],
                    what: str) -> BoxMap | None:
    """The checkpoint at ``path`` if it exists and ``matches`` this build; otherwise None, after
    one line on stderr saying why it was discarded (and removing it)."""
    if not path or not os.path.exists(path):
        return None
    try:
        saved = load(path)
        why = None if matches(saved) else "its inputs differ from this build's"
    except ValueError as exc:
        saved, why = None, str(exc)
    if why:
        print(f"{what}: discarding checkpoint {path}: {why}", file=sys.stderr)
        os.remove(path)
        return None
    print(f"{what}: resuming from {path}: {saved.n_states} boxes, {saved.expanded} rows expanded", file=sys.stderr)
    return saved


def work_so_far(resumed: BoxMap | None, counters: Counters | None) -> Counters | None:
    """The build's work counters: this process's ``counters()`` plus a resumed checkpoint's, so a
    resumed build reports what an uninterrupted one would (its lost, redone work counted once);
    None without ``counters`` (nothing is recorded)."""
    if counters is None:
        return None
    base = dict(resumed.meta.get("work", {})) if resumed is not None else {}
    return lambda: {k: base.get(k, 0) + v for k, v in counters().items()}


def box_keys(points: np.ndarray, center: np.ndarray, scale: np.ndarray, box_size: float) -> np.ndarray:
    """(B, m) points -> (B, m) int32 keys ``round(((p - center) / scale) / box_size)``."""
    k = np.round(((points - center) / scale) / box_size)
    if np.any(np.abs(k) > _KEY_LIMIT):
        raise ValueError(f"box keys exceed int32 at box size {box_size}: scale or box size is too small")
    return k.astype(np.int32)


def _rows_as_bytes(keys: np.ndarray) -> np.ndarray:
    keys = np.ascontiguousarray(keys)
    return keys.view(np.dtype((np.void, keys.dtype.itemsize * keys.shape[1]))).ravel()


class _Growable:
    """A (capacity, *shape) array that doubles when full."""

    def __init__(self, shape: tuple[int, ...], dtype, fill=0):
        self.fill = fill
        self.data = np.full((64, *shape), fill, dtype=dtype)
        self.n = 0

    def extend(self, rows: np.ndarray) -> None:
        need = self.n + len(rows)
        if need > len(self.data):
            cap = max(need, 2 * len(self.data))
            grown = np.full((cap, *self.data.shape[1:]), self.fill, dtype=self.data.dtype)
            grown[: self.n] = self.data[: self.n]
            self.data = grown
        self.data[self.n : need] = rows
        self.n = need

    def view(self) -> np.ndarray:
        return self.data[: self.n]


def _expand(step: StepFn, reps: np.ndarray, disturbances: np.ndarray):
    """Every state of ``reps`` (B, n) under every push of ``disturbances`` (K, k): ``step``'s outputs for
    the B x K transitions, state-major."""
    k = len(disturbances)
    nxt, points, failed = step(np.repeat(reps, k, axis=0), np.tile(disturbances, (len(reps), 1)))
    return np.asarray(nxt, dtype=np.float64), np.asarray(points, dtype=np.float64), np.asarray(failed, dtype=bool)


class TransitionMemo:
    """The transitions of the states already expanded under one push set (K, k), for the builds of one
    process: the meshes of one agent at several boxes, or in several scales, expand many of the same
    representatives (the seeds and the states a coarse box's exploration reaches first). Such a state is
    looked up, not simulated; exact because ``step`` is batch-invariant (a row's result does not depend on
    the rows beside it, as the simulator tests check). ``reused`` counts the transitions looked up. It stops
    remembering new states at ``max_bytes`` of stored outcomes (the meshes are the same, later ones reuse less).
    """

    def __init__(self, disturbances: np.ndarray, max_bytes: float = 5e8):
        self.disturbances = np.asarray(disturbances, dtype=np.float64)
        self._rows: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.reused = 0
        self.max_bytes, self.nbytes = max_bytes, 0

    def expand(self, step: StepFn, reps: np.ndarray):
        """``_expand(step, reps, self.disturbances)``, simulating only the states not seen before."""
        k = len(self.disturbances)
        names = [r.tobytes() for r in reps]
        first: dict[bytes, int] = {}
        for i, name in enumerate(names):
            if name not in self._rows:
                first.setdefault(name, i)
        new = list(first.values())
        fresh: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}  # this call's simulated states
        if new:
            nxt, points, failed = _expand(step, reps[new], self.disturbances)
            for j, i in enumerate(new):
                rows = slice(j * k, (j + 1) * k)
                fresh[names[i]] = (nxt[rows], points[rows], failed[rows])
                if self.nbytes < self.max_bytes:
                    self._rows[names[i]] = fresh[names[i]]
                    self.nbytes += sum(a.nbytes for a in fresh[names[i]])
        self.reused += (len(reps) - len(new)) * k
        got = [self._rows.get(name) or fresh[name] for name in names]
        return tuple(np.concatenate([g[i] for g in got]) for i in range(3))


class _Builder:
    def __init__(self, disturbances, box_size, center, scale, seeds, n_dim, m_dim, meta):
        self.disturbances, self.box_size, self.center, self.scale = disturbances, box_size, center, scale
        self.seeds, self.meta = seeds, meta
        k = len(disturbances)
        self.reps = _Growable((n_dim,), np.float64)
        self.keys = _Growable((m_dim,), np.int32)
        self.trans = _Growable((k,), np.int32, fill=UNEXPANDED)
        self.index: dict[bytes, int] = {}
        self.expanded = 0

    def add(self, states: np.ndarray, points: np.ndarray, failed: np.ndarray) -> np.ndarray:
        """Ids (B,) of the boxes of ``points``; new boxes numbered in first-seen order."""
        ids = np.zeros(len(points), dtype=np.int32)
        ok = np.flatnonzero(~failed)
        if len(ok) == 0:
            return ids
        keys = box_keys(points[ok], self.center, self.scale, self.box_size)
        raw = _rows_as_bytes(keys)
        uniq, first, inverse = np.unique(raw, return_index=True, return_inverse=True)
        uid = np.empty(len(uniq), dtype=np.int32)
        new = []
        for j in np.argsort(first, kind="stable"):
            b = uniq[j].tobytes()
            got = self.index.get(b)
            if got is None:
                got = len(self.index) + 1
                self.index[b] = got
                new.append(j)
            uid[j] = got
        if new:
            rows = first[np.array(new)]
            self.reps.extend(states[ok][rows])
            self.keys.extend(keys[rows])
            self.trans.extend(np.full((len(new), len(self.disturbances)), UNEXPANDED, dtype=np.int32))
        ids[ok] = uid[inverse.ravel()]
        return ids

    def mesh(self, complete: bool) -> Mesh:
        return Mesh(self.reps.view().copy(), self.keys.view().copy(), self.trans.view().copy(), self.seeds,
                    self.disturbances, self.box_size, self.center, self.scale, self.expanded, complete,
                    dict(self.meta))

    @classmethod
    def resume(cls, mesh: Mesh) -> "_Builder":
        b = cls(mesh.disturbances, mesh.box_size, mesh.center, mesh.scale, mesh.seeds,
                mesh.representatives.shape[1], mesh.keys.shape[1], mesh.meta)
        b.reps.extend(mesh.representatives)
        b.keys.extend(mesh.keys)
        b.trans.extend(mesh.transitions)
        b.index = {r.tobytes(): i + 1 for i, r in enumerate(_rows_as_bytes(mesh.keys))}
        b.expanded = mesh.expanded
        return b


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a, b)


def build_mesh(
    step: StepFn,
    initial_states: np.ndarray,
    disturbances: np.ndarray,
    box_size: float,
    *,
    center: np.ndarray,
    scale: np.ndarray,
    key_of: Callable[[np.ndarray], np.ndarray] | None = None,
    batch_states: int = 64,
    max_states: int | None = None,
    max_seconds: float | None = None,
    checkpoint: str | None = None,
    checkpoint_seconds: float = 60.0,
    fingerprint: str = "",
    progress: bool = False,
    meta: dict[str, Any] | None = None,
    counters: Counters | None = None,
    memo: TransitionMemo | None = None,
) -> Mesh:
    """Algorithm 1: the reachable mesh of ``step`` from ``initial_states`` (s, n) under
    ``disturbances`` (K, k), with boxes of side ``box_size`` in normalised key space.

    ``key_of`` maps seed states (s, n) to their key points (s, m); default: the
    states themselves. ``batch_states`` queued states are expanded per ``step``
    call (B = batch_states x K). ``max_states``/``max_seconds`` stop early
    (``complete=False``). With ``checkpoint``, progress is saved every
    ``checkpoint_seconds`` and a restarted build resumes from it, but only when the checkpoint's
    ``fingerprint`` (a digest of everything the result depends on, ``fracmesh.fingerprint``) and
    its box, pushes, seeds and key statistics equal this build's; otherwise it is discarded with
    one line saying why. ``counters()`` (the step function's running totals in this process) are
    kept in ``meta['work']``, summed over resumes (``work_so_far``). ``memo`` (of the same
    ``disturbances``) serves the states an earlier build of this process expanded; the mesh is the same.
    """
    initial_states = np.asarray(initial_states, dtype=np.float64)
    disturbances = np.asarray(disturbances, dtype=np.float64)
    if initial_states.ndim != 2 or len(initial_states) == 0:
        raise ValueError(f"initial_states must be a non-empty (s, n) array, got shape {initial_states.shape}")
    if disturbances.ndim != 2 or len(disturbances) == 0:
        raise ValueError(f"disturbances must be a non-empty (K, k) array, got shape {disturbances.shape}")
    if not box_size > 0:
        raise ValueError(f"box_size must be positive, got {box_size}")
    if memo is not None and not _same(memo.disturbances, disturbances):
        raise ValueError("the transition memo was filled under other disturbances than this build's")
    if batch_states < 1:
        raise ValueError(f"batch_states must be >= 1, got {batch_states}")
    center = np.asarray(center, dtype=np.float64)
    scale = np.asarray(scale, dtype=np.float64)
    if np.any(scale <= 0):
        raise ValueError("scale must be positive")
    points0 = initial_states if key_of is None else np.asarray(key_of(initial_states), dtype=np.float64)
    if points0.shape != (len(initial_states),) + center.shape or scale.shape != center.shape:
        raise ValueError(f"key points {points0.shape}, center {center.shape} and scale {scale.shape} do not match")
    meta = {**(meta or {}), "fingerprint": fingerprint}
    saved = open_checkpoint(checkpoint, Mesh.load, lambda m: (
        m.meta.get("fingerprint") == fingerprint and m.box_size == box_size and _same(m.disturbances, disturbances)
        and _same(m.seeds, initial_states) and _same(m.center, center) and _same(m.scale, scale)), "mesh")
    work = work_so_far(saved, counters)
    builder = None if saved is None else _Builder.resume(saved)
    if builder is None:
        builder = _Builder(disturbances, float(box_size), center, scale, initial_states,
                           initial_states.shape[1], len(center), meta)
        builder.add(initial_states, points0, np.zeros(len(initial_states), dtype=bool))
    from tqdm import tqdm

    k = len(disturbances)
    t_start = last_save = time.monotonic()
    bar = tqdm(total=builder.reps.n, initial=builder.expanded, disable=not progress, unit="state", mininterval=2.0)
    transitions_done = 0
    stopped = False
    while builder.expanded < builder.reps.n:
        if max_states is not None and builder.reps.n >= max_states:
            stopped = True
            break
        if max_seconds is not None and time.monotonic() - t_start > max_seconds:
            stopped = True
            break
        lo = builder.expanded
        hi = min(lo + batch_states, builder.reps.n)
        reps = builder.reps.data[lo:hi]
        nxt, points, failed = _expand(step, reps, disturbances) if memo is None else memo.expand(step, reps)
        bad = ~failed & ~np.all(np.isfinite(points), axis=1)
        if bad.any():
            raise ValueError(f"step returned non-finite key points for {int(bad.sum())} transitions not marked failed")
        ids = builder.add(nxt, points, failed)
        builder.trans.data[lo:hi] = ids.reshape(hi - lo, k)
        builder.expanded = hi
        transitions_done += len(ids)
        bar.total = builder.reps.n
        bar.update(hi - lo)
        elapsed = time.monotonic() - t_start
        bar.set_postfix(mesh=builder.reps.n, queued=builder.reps.n - builder.expanded,
                        trans_per_s=f"{transitions_done / max(elapsed, 1e-9):.0f}")
        if checkpoint and time.monotonic() - last_save > checkpoint_seconds:
            if work:
                builder.meta["work"] = work()
            builder.mesh(False).save(checkpoint)
            last_save = time.monotonic()
    bar.close()
    if work:
        builder.meta["work"] = work()
    mesh = builder.mesh(complete=not stopped)
    if checkpoint and not stopped and os.path.exists(checkpoint):
        os.remove(checkpoint)
    return mesh
