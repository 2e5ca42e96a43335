"""A copy of the workflow to run Snakemake in (never the user's results/), and Snakemake run there."""

import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.dirname(sys.executable)
SHARED = os.path.join(os.path.dirname(ROOT), "shared")
ITEMS = ("Snakefile", "rules", "config", "report", "src", "envs", "profiles", "tests/data", "reference")


def copy_workflow(d: str) -> str:
    """The workflow's files (not results/) copied into ``d``; ../shared linked beside it when present."""
    if os.path.isdir(SHARED) and not os.path.exists(os.path.join(os.path.dirname(d), "shared")):
        os.symlink(SHARED, os.path.join(os.path.dirname(d), "shared"))  # configs name ../shared/agents/...
    for item in ITEMS:
        src, dst = os.path.join(ROOT, item), os.path.join(d, item)
        if os.path.isdir(src):
            shutil.copytree(src, dst, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(src, dst)
    return str(d)


def user_env(extra: dict | None = None) -> dict:
    """PATH as the user has it: the workflow must find its own `fracmesh` command (README: `make smoke`)."""
    path = os.pathsep.join(p for p in os.environ["PATH"].split(os.pathsep) if p != BIN)
    return {**os.environ, "PATH": path, **(extra or {})}


def snakemake(cwd, *args, check=True, env=None, timeout=None):
    p = subprocess.run([os.path.join(BIN, "snakemake"), *args], cwd=cwd, env=env or user_env(),
                       capture_output=True, text=True, timeout=timeout)
    if check and p.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}")
    return p
