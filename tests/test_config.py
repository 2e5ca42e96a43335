"""A bad config key or value stops the workflow before any job, naming it."""

import os
import subprocess
import sys

import pytest
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.dirname(sys.executable)


def dry(tmp_path, overlay):
    path = tmp_path / "overlay.yaml"
    path.write_text(yaml.safe_dump(overlay))
    env = {**os.environ, "PATH": BIN + os.pathsep + os.environ["PATH"]}
    return subprocess.run([os.path.join(BIN, "snakemake"), "-n", "--rerun-incomplete", "--configfile", str(path)], cwd=ROOT, env=env,
                          capture_output=True, text=True)


@pytest.mark.parametrize("overlay, named", [
    ({"no_such_key": 1}, "no_such_key"),
    ({"threads": 0}, "threads"),
    ({"apex": {"failure": "bogus"}}, "bogus"),
    ({"ars": {"hyper": {"alpah": 0.1}}}, "alpah"),
    ({"profiles": {"linear25": {"kind": "linear", "n": 25, "low": 15, "high": -15}}}, "profiles.linear25"),
    ({"best": {"box": 0.33}}, "best.box"),
    ({"external_agents": {"mine": "missing.npz"}}, "external_agents.mine"),
    ({"high_res": {"agent": "nobody"}}, "high_res.agent"),
])
def test_bad_config_fails_before_any_job(tmp_path, overlay, named):
    p = dry(tmp_path, overlay)
    assert p.returncode != 0
    text = p.stdout + p.stderr
    assert named in text
    assert "Job stats" not in text


def test_smoke_overlay_is_valid(tmp_path):
    p = dry(tmp_path, yaml.safe_load(open(os.path.join(ROOT, "config", "smoke.yaml"))))
    assert p.returncode == 0, p.stderr[-2000:]
