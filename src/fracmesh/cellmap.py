"""Sampled cell mapping (generalised cell mapping, Ulam's method) over the mesh's step contract.

Boxes are keyed as in Algorithm 1 (``fracmesh.mesh``), but a box is described by up to
``samples_per_box`` of the states that arrived in it (its first arrivals), and each sample is
expanded with ``pushes_per_sample`` pushes drawn afresh from the disturbance distribution by a
generator seeded with ``(seed, sample id)``. Box i's row of the count matrix C counts where its
samples' transitions landed, so T = C / rowsums estimates the true dynamics averaged over the
states that enter box i, with no fixed push set. Box ids (failure 0, then 1, 2, ...) and sample
ids (0, 1, ...) are in FIFO discovery order and batch-invariant for the reason mesh.py gives:
the sample queue is the id order, and a batch's arrivals are admitted in transition order.
The file keeps every sampled state, push and landing box, so any estimate can be recomputed.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from fracmesh.mesh import (UNEXPANDED, BoxMap, Counters, StepFn, _Growable, _rows_as_bytes, box_keys, open_checkpoint,
                           work_so_far)

Sampler = Callable[[np.random.Generator, int], np.ndarray]


@dataclass
class SampledMesh(BoxMap):
    """A sampled cell map. Box id i >= 1 is row i - 1 of ``keys``; sample q is row q of the rest.

    keys (S, m) int32; samples (Q, n) float64 states; sample_box (Q,) int32 box ids;
    pushes (Q, M, k) the disturbances each sample was expanded with; targets (Q, M) int32
    (landing box id, 0 = failure, -1 = not expanded); seeds (s, n); box_size, center (m,),
    scale (m,). ``complete`` is False when the build stopped at a limit (``expanded`` < Q).
    """

    KIND: ClassVar[str] = "sampled_mesh"
    ARRAYS: ClassVar[tuple[str, ...]] = ("keys", "samples", "sample_box", "pushes", "targets", "seeds", "center",
                                         "scale")
    OUTCOMES: ClassVar[str] = "targets"

    keys: np.ndarray
    samples: np.ndarray
    sample_box: np.ndarray
    pushes: np.ndarray
    targets: np.ndarray
    seeds: np.ndarray
    box_size: float
    center: np.ndarray
    scale: np.ndarray
    expanded: int
    complete: bool
    meta: dict[str, Any] = field(default_factory=dict)

    def _row_boxes(self) -> np.ndarray:
        return self.sample_box


class _Builder:
    def __init__(self, n_dim: int, m_dim: int, k_dim: int, per_box: int, per_sample: int):
        self.per_box, self.per_sample = per_box, per_sample
        self.keys = _Growable((m_dim,), np.int32)
        self.n_samples = _Growable((), np.int32)
        self.samples = _Growable((n_dim,), np.float64)
        self.sample_box = _Growable((), np.int32)
        self.pushes = _Growable((per_sample, k_dim), np.float64)
        self.targets = _Growable((per_sample,), np.int32, fill=UNEXPANDED)
        self.index: dict[bytes, int] = {}
        self.expanded = 0

    def add(self, states: np.ndarray, keys: np.ndarray, failed: np.ndarray) -> np.ndarray:
        """Box ids (B,) of the landings; new boxes numbered, and arrivals admitted as samples
        (up to ``per_box`` a box), in transition order."""
        ids = np.zeros(len(states), dtype=np.int32)
        admitted = []
        for i in np.flatnonzero(~failed):
            b = keys[i].tobytes()
            got = self.index.get(b)
            if got is None:
                got = len(self.index) + 1
                self.index[b] = got
                self.keys.extend(keys[i][None])
                self.n_samples.extend(np.zeros(1, np.int32))
            ids[i] = got
            if self.n_samples.data[got - 1] < self.per_box:
                self.n_samples.data[got - 1] += 1
                admitted.append(i)
        if admitted:
            self.samples.extend(states[admitted])
            self.sample_box.extend(ids[admitted])
            self.pushes.extend(np.zeros((len(admitted), *self.pushes.data.shape[1:])))
            self.targets.extend(np.full((len(admitted), self.per_sample), UNEXPANDED, dtype=np.int32))
        return ids

    def mesh(self, seeds, box, center, scale, complete, meta) -> SampledMesh:
        return SampledMesh(self.keys.view().copy(), self.samples.view().copy(), self.sample_box.view().copy(),
                           self.pushes.view().copy(), self.targets.view().copy(), seeds, box, center, scale,
                           self.expanded, complete, dict(meta))

    @classmethod
    def resume(cls, m: SampledMesh, per_box: int) -> "_Builder":
        b = cls(m.samples.shape[1], m.keys.shape[1], m.pushes.shape[2], per_box, m.targets.shape[1])
        b.keys.extend(m.keys)
        b.n_samples.extend(np.bincount(m.sample_box, minlength=m.n_states + 1)[1:].astype(np.int32))
        b.samples.extend(m.samples)
        b.sample_box.extend(m.sample_box)
        b.pushes.extend(m.pushes)
        b.targets.extend(m.targets)
        b.index = {r.tobytes(): i + 1 for i, r in enumerate(_rows_as_bytes(m.keys))}
        b.expanded = m.expanded
        return b


def sample_pushes(sampler: Sampler, seed: int, sample_ids: np.ndarray, per_sample: int) -> np.ndarray:
    """(len(sample_ids), per_sample, k) pushes: sample q's from ``default_rng([seed, q])``."""
    return np.stack([sampler(np.random.default_rng([seed, int(q)]), per_sample) for q in sample_ids])


def build_sampled_mesh(
    step: StepFn,
    initial_states: np.ndarray,
    sampler: Sampler,
    box_size: float,
    *,
    center: np.ndarray,
    scale: np.ndarray,
    samples_per_box: int,
    pushes_per_sample: int,
    seed: int = 0,
    key_of: Callable[[np.ndarray], np.ndarray] | None = None,
    batch_samples: int = 64,
    max_states: int | None = None,
    max_seconds: float | None = None,
    checkpoint: str | None = None,
    checkpoint_seconds: float = 60.0,
    fingerprint: str = "",
    progress: bool = False,
    meta: dict[str, Any] | None = None,
    counters: Counters | None = None,
) -> SampledMesh:
    """The sampled cell map of ``step`` from ``initial_states`` (s, n): every box reachable from
    the seeds gets up to ``samples_per_box`` samples, each expanded with ``pushes_per_sample``
    fresh draws of ``sampler(rng, n) -> (n, k)``.

    ``key_of`` maps states to key points (default: the states). A checkpoint resumes only when
    its ``fingerprint`` (a digest of everything the result depends on) equals this build's;
    otherwise it is discarded with one line saying so. ``counters`` as for ``fracmesh.mesh.build_mesh``.
    """
    initial_states = np.asarray(initial_states, dtype=np.float64)
    if initial_states.ndim != 2 or len(initial_states) == 0:
        raise ValueError(f"initial_states must be a non-empty (s, n) array, got shape {initial_states.shape}")
    if not box_size > 0:
        raise ValueError(f"box_size must be positive, got {box_size}")
    if samples_per_box < 1 or pushes_per_sample < 1 or batch_samples < 1:
        raise ValueError(f"samples_per_box, pushes_per_sample and batch_samples must be >= 1, got "
                         f"{samples_per_box}, {pushes_per_sample}, {batch_samples}")
    center, scale = np.asarray(center, dtype=np.float64), np.asarray(scale, dtype=np.float64)
    if scale.shape != center.shape or np.any(scale <= 0):
        raise ValueError("scale must be positive and match center")
    keys_of = (lambda s: box_keys(s if key_of is None else np.asarray(key_of(s), dtype=np.float64),
                                  center, scale, box_size))
    meta = {**(meta or {}), "fingerprint": fingerprint, "samples_per_box": samples_per_box,
            "pushes_per_sample": pushes_per_sample, "push_seed": seed}
    k_dim = np.asarray(sampler(np.random.default_rng(0), 1)).shape[1]
    saved = open_checkpoint(checkpoint, SampledMesh.load, lambda m: m.meta.get("fingerprint") == fingerprint,
                            "sampled mesh")
    work = work_so_far(saved, counters)
    builder = None if saved is None else _Builder.resume(saved, samples_per_box)
    if builder is None:
        builder = _Builder(initial_states.shape[1], len(center), k_dim, samples_per_box, pushes_per_sample)
        builder.add(initial_states, keys_of(initial_states), np.zeros(len(initial_states), dtype=bool))
    from tqdm import tqdm

    m = pushes_per_sample
    t_start = last_save = time.monotonic()
    bar = tqdm(total=builder.samples.n, initial=builder.expanded, disable=not progress, unit="sample",
               mininterval=2.0)
    stopped = False
    while builder.expanded < builder.samples.n:
        if (max_states is not None and builder.keys.n >= max_states) or (
                max_seconds is not None and time.monotonic() - t_start > max_seconds):
            stopped = True
            break
        lo = builder.expanded
        hi = min(lo + batch_samples, builder.samples.n)
        pushes = sample_pushes(sampler, seed, np.arange(lo, hi), m)
        states = np.repeat(builder.samples.data[lo:hi], m, axis=0)
        nxt, points, failed = step(states, pushes.reshape(-1, k_dim))
        failed = np.asarray(failed, dtype=bool)
        points = np.asarray(points, dtype=np.float64)
        if np.any(~failed & ~np.all(np.isfinite(points), axis=1)):
            raise ValueError("step returned non-finite key points for transitions not marked failed")
        keys = np.zeros((len(points), len(center)), dtype=np.int32)
        keys[~failed] = box_keys(points[~failed], center, scale, box_size)
        ids = builder.add(np.asarray(nxt, dtype=np.float64), keys, failed)
        builder.pushes.data[lo:hi] = pushes
        builder.targets.data[lo:hi] = ids.reshape(hi - lo, m)
        builder.expanded = hi
        bar.total = builder.samples.n
        bar.update(hi - lo)
        bar.set_postfix(boxes=builder.keys.n, queued=builder.samples.n - builder.expanded)
        if checkpoint and time.monotonic() - last_save > checkpoint_seconds:
            if work:
                meta["work"] = work()
            builder.mesh(initial_states, box_size, center, scale, False, meta).save(checkpoint)
            last_save = time.monotonic()
    bar.close()
    if work:
        meta["work"] = work()
    out = builder.mesh(initial_states, float(box_size), center, scale, not stopped, meta)
    if checkpoint and not stopped and os.path.exists(checkpoint):
        os.remove(checkpoint)
    return out
