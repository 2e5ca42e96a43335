"""The workflow on a real SLURM cluster (tests/tools/slurm-cluster.sh: munge, MariaDB, slurmdbd,
slurmctld, slurmd on this machine), through `--profile profiles/slurm`, faults included.

One target, the smoke config's MFPT validation of the fixture agent (seed states, 2 meshes, their
analyses, 2 Monte Carlo runs and 2 on the push set alone, one table: 10 jobs), runs locally and on the cluster; every job must be
a COMPLETED SLURM job with the rule's cpus and memory, and the outputs must equal the local ones. On
the way a running mesh job is cancelled (and resumed from its checkpoint), the controller is
restarted under queued jobs, a job is given too little memory, and a job leaves a process behind
that `slurm-cluster.sh down` must kill (the cluster's teardown checks that no job process outlives it).
"""

import glob
import json
import os
import re
import subprocess
import time

import numpy as np
import pytest
import yaml

from workflow_copy import BIN, ROOT, copy_workflow, snakemake, user_env

pytestmark = [pytest.mark.slow, pytest.mark.cluster]
SCRIPT = os.path.join(ROOT, "tests", "tools", "slurm-cluster.sh")
SNAKEMAKE = os.path.join(BIN, "snakemake")
TARGET = "results/tables/mfpt_validation.csv"
OVERLAY = {"threads": 2,  # the simulating rules ask for 2 cpus, the others 1: the test tells them apart
           "mesh": {"checkpoint_seconds": 1},  # checkpoints every second: a cancelled mesh resumes
           # the paper estimator only (the DAG below counts its 10 jobs), on 100 pushes: the cancelled
           # mesh must still be running when the test finds it in the queue (on the 25-push set the
           # fixture's x15 mesh has 3 states and is done in 4 s)
           "mfpt": {"estimators": ["paper"], "profile": "random100"},
           "montecarlo": {"rollouts": 10, "cap": 20}}  # short Monte Carlo: the jobs, not their numbers, are tested
CANCEL = "results/mesh/fixture/random100/x15/box1.npz"  # the longest job (~40 s): cancelled mid-build
FAST = ["--slurm-init-seconds-before-status-checks", "2"]  # poll sacct soon (the default waits 40 s)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    d = str(tmp_path_factory.mktemp("slurm"))
    p = subprocess.run([SCRIPT, "up", d], capture_output=True, text=True, timeout=600)
    if p.returncode == 2:  # no root / apt-get: the cluster cannot exist here
        pytest.skip(p.stderr.strip())
    assert p.returncode == 0, p.stderr
    env = user_env({"SLURM_CONF": os.path.join(d, "slurm.conf")})
    yield {"dir": d, "env": env, "started": time.strftime("%Y-%m-%dT%H:%M:%S")}
    pids = [int(open(f).read()) for f in glob.glob(os.path.join(d, "pids", "*")) if not f.endswith("conf-link")]
    subprocess.run([SCRIPT, "down", d], check=True, timeout=120)
    for pid in pids:  # nothing the script started is left running
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    assert job_processes(d) == [], "processes of the cluster's jobs outlived it"


def job_processes(d: str) -> list[int]:
    """The pids of every live process of the cluster's jobs (those carrying its cluster name)."""
    out = subprocess.run([SCRIPT, "job-processes", d], capture_output=True, text=True, check=True).stdout
    return [int(pid) for pid in out.split()]


def workflow(tmp_path_factory, name):
    d = copy_workflow(str(tmp_path_factory.mktemp(name)))
    with open(os.path.join(d, "config", "cluster-test.yaml"), "w") as f:
        yaml.safe_dump(OVERLAY, f)
    return d


CONFIG = ["--configfile", "config/smoke.yaml", "config/cluster-test.yaml"]


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    d = workflow(tmp_path_factory, "local")
    snakemake(d, TARGET, "--cores", "2", *CONFIG)
    return d


def sacct(env, since):
    out = subprocess.run(["sacct", "-X", "-n", "-P", "-S", since, "-o", "JobID,Comment,State,AllocCPUS,ReqMem"],
                         env=env, capture_output=True, text=True, check=True).stdout
    return [dict(zip(("id", "comment", "state", "cpus", "mem"), line.split("|"))) for line in out.splitlines()]


def wait_for(what, check, seconds=300):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if check():
            return
        time.sleep(0.5)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def on_cluster(cluster, tmp_path_factory):
    """The target through the profile, its longest mesh cancelled while it runs, then rerun."""
    d = workflow(tmp_path_factory, "cluster")
    env = cluster["env"]
    run = subprocess.Popen([SNAKEMAKE, TARGET, "--profile", "profiles/slurm", *FAST, *CONFIG], cwd=d, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    checkpoint = os.path.join(d, CANCEL + ".partial.npz")
    wildcards = "rule_mesh_wildcards_fixture_random100_15_1"
    wait_for("a checkpoint of the mesh job", lambda: os.path.exists(checkpoint))
    queue = subprocess.run(["squeue", "-h", "-o", "%i|%k|%T"], env=env, capture_output=True, text=True, check=True).stdout
    job = next(dict(zip(("id", "comment", "state"), line.split("|"))) for line in queue.splitlines()
               if line.split("|")[1:] == [wildcards, "RUNNING"])
    subprocess.run(["scancel", job["id"]], env=env, check=True)
    out, _ = run.communicate(timeout=600)
    first = {"rc": run.returncode, "out": out, "cancelled": job["id"], "checkpoint": os.path.exists(checkpoint)}
    rerun = snakemake(d, TARGET, "--profile", "profiles/slurm", "--rerun-incomplete", *FAST, *CONFIG, env=env,
                      timeout=600)
    return {"dir": d, "first": first, "rerun": rerun.stdout + rerun.stderr}


def test_a_cancelled_job_fails_alone_and_resumes_from_its_checkpoint(on_cluster):
    first, d = on_cluster["first"], on_cluster["dir"]
    assert first["rc"] != 0 and "Error in rule mesh" in first["out"] and f"SLURM-job '{first['cancelled']}'" in first["out"]
    assert first["checkpoint"]  # the cancelled build left its checkpoint
    assert os.path.exists(os.path.join(d, "results/seeds/fixture.npz"))  # what other jobs finished is kept
    log = open(os.path.join(d, "logs/mesh/fixture/random100_x15_box1.log")).read()
    assert "mesh: resuming from" in log


def test_every_job_ran_on_slurm_with_the_rules_resources(on_cluster, cluster):
    jobs = [j for j in sacct(cluster["env"], cluster["started"]) if j["comment"].startswith("rule_")]
    done = [j for j in jobs if j["state"] == "COMPLETED"]
    rules = {re.match(r"rule_([a-z_]+?)(_wildcards|$)", j["comment"]).group(1) for j in done}
    assert rules == {"seed_states", "mesh", "analyse_mesh", "montecarlo", "montecarlo_pushset", "table"}
    assert len({j["comment"] for j in done}) == 10  # each of the target's jobs completed on the cluster
    prof = yaml.safe_load(open(os.path.join(ROOT, "profiles", "slurm", "config.yaml")))
    for j in done:
        rule = re.match(r"rule_([a-z_]+?)(_wildcards|$)", j["comment"]).group(1)
        threads = 2 if rule in ("seed_states", "mesh", "montecarlo", "montecarlo_pushset") else 1  # OVERLAY threads: 2
        mem = prof["set-resources"].get(rule, {}).get("mem_mb", prof["default-resources"]["mem_mb"])
        assert (int(j["cpus"]), j["mem"]) == (threads, f"{mem}M"), j
    assert any(j["state"].startswith("CANCELLED") for j in jobs)  # the cancelled mesh ("CANCELLED by <uid>")


def test_cluster_outputs_equal_the_local_run(on_cluster, local):
    d = on_cluster["dir"]
    assert open(os.path.join(d, TARGET)).read() == open(os.path.join(local, TARGET)).read()
    for path in glob.glob(os.path.join(local, "results/mesh/**/*.npz"), recursive=True):
        rel = os.path.relpath(path, local)
        ours, theirs = np.load(os.path.join(d, rel)), np.load(path)
        for key in ("keys", "transitions", "representatives"):
            assert np.array_equal(ours[key], theirs[key]), (rel, key)
    for path in glob.glob(os.path.join(local, "results/montecarlo/**/*.json"), recursive=True):
        rel = os.path.relpath(path, local)
        assert json.load(open(os.path.join(d, rel))) == json.load(open(path)), rel


def test_a_controller_restart_under_queued_jobs_does_not_stop_the_run(on_cluster, cluster):
    d, env = on_cluster["dir"], cluster["env"]
    targets = [f"results/mesh/fixture/linear25/x1/box{b}.npz" for b in (2, 1.5, 1.2)]  # small: the restart is tested
    run = subprocess.Popen([SNAKEMAKE, *targets, "--profile", "profiles/slurm", *FAST, *CONFIG], cwd=d, env=env,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wait_for("jobs in the queue", lambda: subprocess.run(["squeue", "-h"], env=env, capture_output=True,
                                                          text=True).stdout.strip() != "")
    subprocess.run([SCRIPT, "restart-controller", cluster["dir"]], check=True, timeout=120)
    out, _ = run.communicate(timeout=600)
    assert run.returncode == 0, out[-3000:]
    assert all(os.path.exists(os.path.join(d, t)) for t in targets)


def test_a_job_over_its_memory_fails_naming_the_rule_and_the_limit(on_cluster, cluster):
    d = on_cluster["dir"]
    p = snakemake(d, "results/analysis/fixture/linear25/x1/box2.json", "--profile", "profiles/slurm", *FAST,
                  *CONFIG, "--set-resources", "analyse_mesh:mem_mb=40", env=cluster["env"], check=False, timeout=600)
    out = p.stdout + p.stderr
    # Snakemake names the rule, its mem_mb=40 request and the job's SLURM log, where SLURM names the limit
    assert p.returncode != 0 and "Error in rule analyse_mesh" in out and "mem_mb=40," in out
    slurm_log = re.search(r"log: [^\n]*?(\S+/slurm_logs/rule_analyse_mesh/\S+\.log) \(check", out)
    assert slurm_log, out[-3000:]
    assert re.search(r"exceeded memory limit \(\d+ > 41943040\)", open(slurm_log.group(1)).read())


def test_a_process_a_cancelled_job_left_behind_is_found(cluster):
    """A job's background process whose parent exits is reparented to init, out of its step's tracking
    (proctrack/linuxproc): scancel does not reach it. `down` must (the cluster's teardown checks)."""
    env, before = cluster["env"], set(job_processes(cluster["dir"]))

    def ours() -> set[int]:  # this job's live processes
        return set(job_processes(cluster["dir"])) - before

    job = subprocess.run(["sbatch", "--parsable", "-c", "1", "--mem=100", "-o", os.devnull, "--wrap",
                          "bash -c 'sleep 600 &'; sleep 600"], env=env, capture_output=True, text=True,
                         check=True).stdout.strip()
    wait_for("the job's two sleeps", lambda: len(ours()) >= 3)  # the batch shell and its two sleeps
    subprocess.run(["scancel", job], env=env, check=True)
    wait_for("the job's end", lambda: job not in subprocess.run(["squeue", "-h", "-o", "%i"], env=env,
                                                                capture_output=True, text=True).stdout.split())
    wait_for("the tracked processes killed, the orphan left", lambda: len(ours()) == 1, seconds=30)
