"""Redraw a published run's tables, figures and page from its committed JSONs, simulating nothing.

Input: the text of a forced Snakemake dry run with ``--printshellcmds`` of the same config. Its
``fracmesh table``, ``figure``, ``results-page`` and ``summary`` commands are re-run with every ``results/``
path that has a published copy (``reference/...``) read from it, and their outputs written under
the published folder. Nothing else of the plan runs: a command is parsed with ``shlex`` and run
without a shell, and only those four subcommands are accepted. A figure or table that reads a mesh
(meshes are never published) is redrawn only where its meshes exist under ``results/``, else skipped:
its published copy stays.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import subprocess
import sys
from typing import Callable

SUBCOMMANDS = ("table", "figure", "results-page", "summary")
_COMMAND = re.compile(rf"fracmesh (?:{'|'.join(SUBCOMMANDS)}) .*?(?= 2> )")


def _published(x, results: str, published: str, exists: Callable[[str], bool]):
    """A spec with each results/ path replaced by its published copy where that exists."""
    if isinstance(x, dict):
        return {k: _published(v, results, published, exists) for k, v in x.items()}
    if isinstance(x, list):
        return [_published(v, results, published, exists) for v in x]
    if isinstance(x, str) and x.startswith(results + "/"):
        p = published + x[len(results):]
        return p if exists(p) else x
    return x


def _published_only(spec: dict, results: str, published: str) -> dict:
    """A summary's spec reading the published copy alone: every results/ path its published copy (absent ones read
    as absent), and no benchmark files (a published copy keeps none; a local run's would not be its timings)."""
    spec = _published(spec, results, published, lambda p: True)
    return {**spec, "agents": {a: {**v, "benchmarks": []} for a, v in spec.get("agents", {}).items()}}


def _meshes(spec) -> list[str]:
    """The mesh files a spec reads (its ``mesh`` keys, at any depth)."""
    if isinstance(spec, dict):
        return [m for k, v in spec.items() for m in ([v] if k == "mesh" and isinstance(v, str) else _meshes(v))]
    if isinstance(spec, list):
        return [m for v in spec for m in _meshes(v)]
    return []


def redraw_commands(plan: str, results: str = "results", published: str = "reference",
                    exists: Callable[[str], bool] = os.path.exists) -> list[list[str]]:
    """The argv lists that redraw ``published`` from a dry-run ``plan`` (each command once, in plan order). A
    published path that one of them writes counts as there (a figure new to this run is read from where the
    redraw puts it, not from ``results/``)."""
    commands = []
    for text in dict.fromkeys(m.group(0) for m in _COMMAND.finditer(plan)):
        argv = shlex.split(text)  # ["fracmesh", one of SUBCOMMANDS, ...]: the pattern admits no other
        spec = json.loads(argv[argv.index("--spec") + 1])
        missing = [m for m in _meshes(spec) if not exists(_published(m, results, published, exists))]
        if argv[1] != "results-page" and missing:
            print(f"redraw: skipping {argv[1]} {argv[argv.index('--which') + 1]}: mesh {missing[0]} is not here",
                  file=sys.stderr)
            continue
        commands.append(argv)
    written = {published + arg[len(results):] for argv in commands for prev, arg in zip(argv[1:], argv[2:])
               if prev.startswith("--out") and arg.startswith(results + "/")}
    there = lambda p: p in written or exists(p)  # noqa: E731
    out = []
    for argv in commands:
        new = argv[:2]
        for prev, arg in zip(argv[1:], argv[2:]):
            if prev == "--spec" and argv[1] == "summary":  # only the published copy: no local run's files mixed in
                arg = json.dumps(_published_only(json.loads(arg), results, published))
            elif prev == "--spec":
                arg = json.dumps(_published(json.loads(arg), results, published, there))
            elif prev.startswith("--out") and arg.startswith(results + "/"):
                arg = published + arg[len(results):]
            new.append(arg)
        if "--front" in new:  # the HTML report's front page belongs to results/, not to the published copy
            i = new.index("--front")
            del new[i : i + 2]
        out.append(new)
    return out


def main(plan_path: str, results: str, published: str) -> None:
    with open(plan_path) as f:
        commands = redraw_commands(f.read(), results.rstrip("/"), published.rstrip("/"))
    if not commands:
        raise ValueError(f"{plan_path}: no table, figure, results-page or summary command in this plan")
    for argv in commands:
        print("redraw: " + " ".join(argv[:4] if "--which" in argv[2:3] else argv[:2]), file=sys.stderr)
        subprocess.run([os.path.join(os.path.dirname(sys.executable), argv[0]), *argv[1:]], check=True)
