"""A bad config key or value stops the workflow before any job, naming it."""

import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.dirname(sys.executable)


def dry(*config):
    env = {**os.environ, "PATH": BIN + os.pathsep + os.environ["PATH"]}
    return subprocess.run([os.path.join(BIN, "snakemake"), "-n", "--config", *config], cwd=ROOT, env=env,
                          capture_output=True, text=True)


@pytest.mark.parametrize("override, named", [
    ("no_such_key=1", "no_such_key"),
    ("threads=0", "threads"),
    ("apex={'failure': 'bogus', 'push_duration': 0.01}", "bogus"),
    ("best={'box': 0.33}", "best.box"),
    ("external_agents={'mine': 'missing.npz'}", "external_agents.mine"),
    ("high_res={'agent': 'nobody', 'profile': 'random100', 'box': 0.1}", "high_res.agent"),
])
def test_bad_config_fails_before_any_job(override, named):
    p = dry(override)
    assert p.returncode != 0
    text = p.stdout + p.stderr
    assert named in text
    assert "Job stats" not in text
