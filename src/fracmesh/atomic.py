"""Atomic file output: write to a temporary name in the same folder, then rename.

A killed job never leaves a half-written file under the final name.
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import tempfile
from collections.abc import Iterator
from typing import Any

import numpy as np


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[str]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success."""
    path = os.fspath(path)
    if os.path.isdir(path):
        raise ValueError(f"{path} is a directory, not a file to write")
    folder = os.path.dirname(path) or "."
    os.makedirs(folder, exist_ok=True)
    suffix = os.path.splitext(path)[1]
    prefix = f".tmp-{os.path.basename(path)}-"
    for stale in glob.glob(os.path.join(glob.escape(folder), glob.escape(prefix) + "*")):
        os.remove(stale)  # an earlier write to this path that was killed
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=prefix, suffix=suffix)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def save_npz(path: str | os.PathLike, meta: dict[str, Any], **arrays: np.ndarray) -> None:
    """Save arrays plus a JSON metadata string (key ``meta``) atomically, no pickles."""
    with atomic_path(path) as tmp:
        np.savez(tmp, meta=np.array(json.dumps(meta)), **arrays)


def load_npz(path: str | os.PathLike, kind: str | None, required: tuple[str, ...]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Load a fracmesh ``.npz`` of ``kind`` (as stored in ``meta['kind']``) without unpickling.

    Raises ValueError naming the file when it is not a fracmesh file of that kind (any kind for None).
    """
    path = os.fspath(path)
    label = kind or "data"
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: data[k] for k in data.files}
    except FileNotFoundError:
        raise
    except Exception as exc:  # zipfile, pickle refusal, truncated file ...
        why = ("not an .npz archive, or one holding pickled objects, which fracmesh never loads"
               if "pickle" in str(exc) else f"{exc.__class__.__name__}: {exc}")  # numpy's text advises unsafe loading
        raise ValueError(f"{path}: not a fracmesh {label} file ({why})") from None
    if "meta" not in arrays:
        raise ValueError(f"{path}: not a fracmesh {label} file (no 'meta' entry)")
    try:
        meta = json.loads(str(arrays.pop("meta")))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not a fracmesh {label} file (bad metadata: {exc})") from None
    if not isinstance(meta, dict):
        raise ValueError(f"{path}: not a fracmesh {label} file (its metadata is a JSON {type(meta).__name__}, not an object)")
    if kind is not None and meta.get("kind") != kind:
        raise ValueError(f"{path}: not a fracmesh {label} file (it is a {meta.get('kind')!r} file)")
    missing = [k for k in required if k not in arrays]
    if missing:
        raise ValueError(f"{path}: fracmesh {label} file lacks {', '.join(missing)}")
    return meta, arrays


def write_json(path: str | os.PathLike, obj: Any) -> None:
    """Write JSON atomically (indented, NaN/inf as strings is not JSON: use None)."""
    with atomic_path(path) as tmp:
        with open(tmp, "w") as f:
            json.dump(obj, f, indent=2, sort_keys=True, default=float)
            f.write("\n")


def read_json(path: str | os.PathLike | None) -> Any:
    """Read a JSON file written by ``write_json``; ``{}`` for no path."""
    if path is None:
        return {}
    with open(path) as f:
        return json.load(f)


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        with open(tmp, "w") as f:
            f.write(text)
