"""Publish a run's agents and results (reference/), and check a regenerated run against them.

``publish`` copies the small, citable artefacts of a results folder: tables (CSV +
Markdown), figures (PNG), the results page, summary, every analysis, Monte Carlo,
dimension and selection JSON and the seed states (a few kB an agent); never meshes. ``compare`` says which published tables a
regenerated run reproduces byte for byte.
"""

from __future__ import annotations

import filecmp
import glob
import os
import shutil

PATTERNS = ("tables/*.csv", "tables/*.md", "figures/*.png", "RESULTS.md", "summary.md", "cost.md", "cost.csv",
            "analysis/**/*.json", "sampled_analysis/**/*.json", "montecarlo/**/*.json", "montecarlo_pushset/**/*.json",
            "dims/*.json", "select/*.json", "scale/*.json", "seeds/*.npz")  # seeds: ~5 kB each, read by the baselines table
AGENT_PATTERNS = ("ars/*/seed*/policy.npz", "ars/*/seed*/metrics.csv", "sb3/*/seed*/model.zip",
                  "sb3/*/seed*/model_norm.npz", "sb3/*/seed*/summary.json")


def _files(root: str, patterns: tuple[str, ...]) -> list[str]:
    return sorted({os.path.relpath(p, root) for pat in patterns for p in glob.glob(os.path.join(root, pat), recursive=True)})


def copy_tree(src: str, dst: str, patterns: tuple[str, ...]) -> list[str]:
    """Copy the files of ``src`` matching ``patterns`` to the same relative paths under ``dst``."""
    files = _files(src, patterns)
    if not files:
        raise FileNotFoundError(f"nothing to publish under {src} ({', '.join(patterns)})")
    for rel in files:
        os.makedirs(os.path.dirname(os.path.join(dst, rel)) or ".", exist_ok=True)
        tmp = os.path.join(dst, rel) + ".tmp"
        shutil.copyfile(os.path.join(src, rel), tmp)
        os.replace(tmp, os.path.join(dst, rel))
    return files


def publish_results(results: str, dst: str) -> list[str]:
    return copy_tree(results, dst, PATTERNS)


def publish_agents(trained: str, dst: str) -> list[str]:
    return copy_tree(trained, dst, AGENT_PATTERNS)


def compare(ours: str, published: str) -> list[str]:
    """The published tables (``tables/*``) that ``ours`` lacks or differs from; empty when all are equal."""
    bad = []
    for rel in _files(published, ("tables/*.csv", "tables/*.md")):
        mine = os.path.join(ours, rel)
        if not os.path.exists(mine):
            bad.append(f"{rel}: missing from {ours}")
        elif not filecmp.cmp(mine, os.path.join(published, rel), shallow=False):
            bad.append(f"{rel}: differs from {os.path.join(published, rel)}")
    if not _files(published, ("tables/*.csv",)):
        bad.append(f"{published} has no published tables")
    return bad
