"""`fracmesh analyse-policy PATH`: one policy file through the workflow, without learning its config.

It writes a config overlay naming the file as an external agent of a robot (``results/agents/<name>/config.yaml``;
``results/<env>/agents/...`` for a robot other than the Hopper),
on top of ``config/policy.yaml`` (a lighter analysis) or the user's own config files, and asks
Snakemake for that agent's report: the same rules and cache as ``snakemake all``, no second code path.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys

import yaml

from fracmesh import atomic
from fracmesh.robots import HOPPER


def workflow_root() -> str:
    """The workflow folder: the current one if it holds the Snakefile, else fracmesh's source tree."""
    if os.path.exists("Snakefile"):
        return os.getcwd()
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if not os.path.exists(os.path.join(root, "Snakefile")):
        raise FileNotFoundError("no Snakefile here or in fracmesh's source tree: run analyse-policy from the workflow folder")
    return root


def snakemake_exe() -> str:
    """The snakemake beside the Python running fracmesh (the pinned venv's), else the one on PATH."""
    exe = os.path.join(os.path.dirname(sys.executable), "snakemake")
    return exe if os.path.exists(exe) else "snakemake"


# An agent name becomes a wildcard and a folder name: the config schema's pattern (definitions.agent).
NAME = re.compile(r"[A-Za-z][A-Za-z0-9-]*(_[A-Za-z0-9-]+)*")


def check_name(name: str) -> str:
    """``name`` if it is a valid agent name, else ValueError naming it and the rule (before anything is written)."""
    if not NAME.fullmatch(name):
        raise ValueError(f"--name {name!r}: an agent name is a letter, then letters, digits, '-' or single '_' "
                         "(no '/', '.', spaces or quotes)")
    return name


def agent_name(path: str) -> str:
    """A workflow agent name from a file name: ``Hopper-v3.zip`` -> ``Hopper-v3``."""
    stem = re.sub(r"[^A-Za-z0-9-]+", "-", os.path.splitext(os.path.basename(path))[0]).strip("-")
    return stem if stem[:1].isalpha() else f"agent-{stem}"


def _stream(cmd: list[str], cwd: str) -> tuple[int, str]:
    """Run ``cmd``, echoing its output to stderr as it comes (Snakemake's progress), and return its exit
    status and output."""
    kept = []
    with subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True) as p:
        for line in p.stdout:
            sys.stderr.write(line)
            kept.append(line)
    return p.returncode, "".join(kept)


def failure_cause(output: str, root: str) -> str:
    """One line for a failed workflow: the failing job's rule and the last line of its log (its own error
    message), else Snakemake's last line."""
    rule = re.search(r"Error in rule (\S+):", output)
    log = re.search(r"log: (\S+) \(check log file", output)
    if rule and log and os.path.exists(os.path.join(root, log.group(1))):
        lines = [line for line in open(os.path.join(root, log.group(1))).read().splitlines() if line.strip()]
        why = lines[-1].strip() if lines else "(empty log)"
        return f"job {rule.group(1)} failed: {why} (log: {log.group(1)})"
    lines = [line for line in output.splitlines() if line.strip()]
    return f"the workflow failed: {lines[-1].strip() if lines else 'no output'}"


def results_root(env_id: str) -> str:
    """Where the workflow writes a robot's results (rules/common.smk's RES): ``results`` for the default
    robot (Hopper-v5), ``results/<env_id>`` for any other."""
    return "results" if env_id == HOPPER.env_id else f"results/{env_id}"


def overlay(path: str, name: str, strengths: list[float] | None, normalization: str | None, env_id: str) -> dict:
    """The config that adds ``path`` as agent ``name`` of robot ``env_id`` to the MFPT validation and the
    robustness sweep."""
    norm = normalization if normalization in (None, "none") else os.path.abspath(normalization)
    agent = {"model": os.path.abspath(path), "normalization": norm} if norm else os.path.abspath(path)
    cfg = {"env": env_id, "external_agents": {name: agent}, "mfpt": {"agent": name}, "robustness": {"agents": [name]}}
    if strengths:
        cfg["mfpt"]["strengths"] = sorted(set(strengths))
    return cfg


def run(path: str, name: str | None = None, strengths: list[float] | None = None, normalization: str | None = None,
        cores: int = 2, configfiles: list[str] | None = None, out: str | None = None, dry_run: bool = False,
        env_id: str = HOPPER.env_id) -> str:
    """Build ``<results root>/agents/<name>/REPORT.md`` for ``path`` on robot ``env_id``; returns the report's folder."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"policy file {path} does not exist")
    if not path.endswith((".npz", ".zip")):
        raise ValueError(f"{path}: a policy is a fracmesh .npz or a Stable-Baselines3 .zip")
    root = workflow_root()
    name = check_name(name or agent_name(path))
    if configfiles:
        for c in configfiles:
            if not os.path.isfile(c):
                raise FileNotFoundError(f"--configfile {c} does not exist")
    from fracmesh import robots
    from fracmesh.agents import load_agent

    load_agent(path, normalization, robots.get(env_id))  # a file that is not a policy fails here, in one line
    target = f"{results_root(env_id)}/agents/{name}/REPORT.md"
    report_dir = os.path.join(root, os.path.dirname(target))
    cfg_path = os.path.join(report_dir, "config.yaml")
    atomic.write_text(cfg_path, yaml.safe_dump(overlay(path, name, strengths, normalization, env_id), sort_keys=False))
    configs = [os.path.abspath(c) for c in (configfiles or [])] or [os.path.join(root, "config", "policy.yaml")]
    cmd = [snakemake_exe(), target,
           "--cores", str(cores), "--configfile", *configs, cfg_path] + (["-n"] if dry_run else [])
    print("fracmesh analyse-policy: " + " ".join(cmd), file=sys.stderr)
    rc, output = _stream(cmd, root)
    if rc != 0:
        raise SystemExit(f"fracmesh analyse-policy: {failure_cause(output, root)}")
    if dry_run:
        return report_dir
    if out:
        shutil.copytree(report_dir, out, dirs_exist_ok=True)
        report_dir = os.path.abspath(out)
    print(f"report:  {report_dir}/REPORT.md\ntables:  {report_dir}/tables/\nfigures: {report_dir}/figures/")
    return report_dir
