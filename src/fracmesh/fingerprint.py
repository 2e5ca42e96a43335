"""Fingerprints of a computation's inputs, so that a checkpoint is resumed only by the same job.

``digest(files, code, **options)`` is a SHA-256 over the content of each input file (the agent,
its normalisation, the seed states), the source of the modules that compute the result, and the
options as canonical JSON. Paths themselves are not hashed: a moved file is the same input.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
from collections.abc import Iterable
from typing import Any

STEP_MODULES = ("fracmesh.rollouts", "fracmesh.simulator", "fracmesh.robots", "fracmesh.policies",
                "fracmesh.baselines", "fracmesh.disturbances")


def _file_digest(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def digest(files: Iterable[str | None], code: Iterable[str], **options: Any) -> str:
    """Hex SHA-256 of the files' contents (None entries count as absent), the named modules' source
    and the options (JSON, sorted keys)."""
    h = hashlib.sha256()
    for f in files:
        h.update((_file_digest(os.fspath(f)) if f else "-").encode())
    for name in code:
        src = importlib.import_module(name).__file__
        h.update(name.encode() + _file_digest(src).encode())
    h.update(json.dumps(options, sort_keys=True, default=str).encode())
    return h.hexdigest()
