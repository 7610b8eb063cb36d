"""The cluster path: the SLURM profile's checks, and real submissions to a one-node SLURM.

The checks of ``workflow/scripts/cluster_checks.py`` and the profile's dry runs need no cluster.
The integration tests need the one-node cluster that ``.test/slurm/up.sh`` starts (``.ci/run``
does so); without one they skip and say why. They submit the tiny sweep of
``.test/config/config.yaml`` through ``workflow/profiles/slurm`` as shipped, with only
``--set-threads`` lowered to the node's CPUs and a short first status check.
"""

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEFILE = ROOT / "Snakefile"
PROFILE = ROOT / "workflow" / "profiles" / "slurm"
TEST_CONFIG = ROOT / ".test" / "config" / "config.yaml"
SLURM_DIR = Path(os.environ.get("SLURM_TEST_DIR", "/tmp/dambreak-slurm"))
sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import cluster_checks  # noqa: E402  (workflow/scripts/cluster_checks.py)

pytest.importorskip("snakemake_executor_plugin_slurm", reason="snakemake-executor-plugin-slurm "
                    "is not installed (pip install -e '.[test]')")


def snakemake(workdir, *args, env=None, timeout=600, check=True):
    env = dict(os.environ if env is None else env)
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "-d", str(workdir),
           "--profile", str(PROFILE), *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"snakemake failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc


def slurm_env(**extra):
    env = {k: v for k, v in os.environ.items()
           if k not in (cluster_checks.ACCOUNT_VARIABLE, cluster_checks.PARTITION_VARIABLE)}
    env.update(extra)
    return env


# ----------------------------------------------------------------------------- checks, no cluster


def test_unset_account_and_placeholders_are_named():
    res = {"slurm_account": "$DAMBREAK_SLURM_ACCOUNT", "slurm_partition": "YOUR_PARTITION",
           "mem_mb": "2000"}
    problems = cluster_checks.account_partition_problems(res, environ={})
    assert len(problems) == 2
    assert "DAMBREAK_SLURM_ACCOUNT is not set" in problems[0]
    assert "placeholder 'YOUR_PARTITION'" in problems[1] and "DAMBREAK_SLURM_PARTITION" in problems[1]
    ok = cluster_checks.account_partition_problems(res | {"slurm_partition": "cpu"},
                                                   environ={"DAMBREAK_SLURM_ACCOUNT": ""})
    assert ok == []        # '' is allowed: the default account / the default partition


def test_threads_above_the_largest_node_are_named():
    assert cluster_checks.threads_problems({"run_point": 16}, node_cpus=None) == []
    assert cluster_checks.threads_problems({"run_point": 16}, node_cpus=16) == []
    (msg,) = cluster_checks.threads_problems({"run_point": 16}, node_cpus=2)
    assert "run_point=16" in msg and "2 CPUs" in msg and "--set-threads run_point=2" in msg


def test_dry_run_with_too_few_cores_is_warned():
    assert cluster_checks.dry_run_cores_warning(True, 1, {"run_point": 16}).endswith(
        "add --cores 16 to see what a submission asks for")
    assert cluster_checks.dry_run_cores_warning(True, 16, {"run_point": 16}) is None
    assert cluster_checks.dry_run_cores_warning(False, 1, {"run_point": 16}) is None


def test_profile_as_shipped_stops_before_submission(tmp_path):
    proc = snakemake(tmp_path, "-n", "--configfile", str(TEST_CONFIG), env=slurm_env(),
                     check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "DAMBREAK_SLURM_ACCOUNT is not set" in out and "DAMBREAK_SLURM_PARTITION" in out
    assert "has been submitted" not in out


def test_profile_dry_run_keeps_every_default_resource(tmp_path):
    """Account and partition from the environment: mem_mb and runtime stay (the trap of
    --default-resources, which replaces the profile's block), and the dry run shows the
    threads a submission asks for."""
    threads = cluster_checks.largest_node_cpus() or 16
    proc = snakemake(tmp_path, "-n", "--cores", str(threads), "--set-threads",
                     f"run_point={threads}", "--configfile", str(TEST_CONFIG),
                     env=slurm_env(DAMBREAK_SLURM_ACCOUNT="", DAMBREAK_SLURM_PARTITION="debug"))
    out = proc.stdout + proc.stderr
    lines = [ln for ln in out.splitlines() if "resources:" in ln]
    assert lines and all("slurm_partition=debug" in ln and "mem_mb=" in ln and "runtime=" in ln
                         for ln in lines), out
    assert f"--threads {threads}" in out
    assert "WARNING (SLURM profile)" not in out


# ----------------------------------------------------------------------------- a real cluster


def _cluster_or_skip():
    reason = SLURM_DIR / "skip_reason"
    if reason.exists():
        pytest.skip(f".test/slurm/up.sh could not start SLURM here: {reason.read_text().strip()}")
    if shutil.which("sinfo") is None:
        pytest.skip("no SLURM here: start the one-node cluster with .test/slurm/up.sh (root, Debian)")
    proc = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True)
    if proc.returncode != 0 or not proc.stdout.strip():
        pytest.skip(f"SLURM does not answer (sinfo: {proc.stderr.strip()}); start it with "
                    ".test/slurm/up.sh")
    return cluster_checks.largest_node_cpus()


def _submit_args(cpus, config):
    return ("--set-threads", f"run_point={cpus}", "--configfile", str(config),
            "--slurm-init-seconds-before-status-checks", "2")


def _cluster_env():
    return slurm_env(DAMBREAK_SLURM_ACCOUNT="", DAMBREAK_SLURM_PARTITION="debug")


def test_tiny_sweep_through_slurm(tmp_path):
    cpus = _cluster_or_skip()
    proc = snakemake(tmp_path, *_submit_args(cpus, TEST_CONFIG), env=_cluster_env(), timeout=600)
    out = proc.stdout + proc.stderr
    assert "has been submitted with SLURM jobid" in out
    res = tmp_path / "results" / "default"
    with open(TEST_CONFIG) as fh:
        n_runs = len(yaml.safe_load(fh)["axes"]["kappa"])
    assert len(list((res / "runs").rglob("run.nc"))) == n_runs
    for i in (1, 2, 3, 4):
        for ext in ("csv", "md", "tex", "html"):
            assert (res / "tables" / f"table{i}.{ext}").stat().st_size > 0


def _running_run_job(log_dir, deadline):
    """(SLURM job id, run log) once the solver of a submitted run reports its progress."""
    while time.time() < deadline:
        logs = list(log_dir.rglob("run.log"))
        if logs and "steps/s" in logs[0].read_text(errors="replace"):
            out = subprocess.run(["squeue", "-h", "-t", "RUNNING", "-o", "%i %C"],
                                 capture_output=True, text=True).stdout.split()
            # the run is the job with the most CPUs (the small jobs ask for one)
            jobs = sorted(zip(out[1::2], out[0::2]), reverse=True)
            if jobs:
                return jobs[0][1], logs[0]
        time.sleep(0.5)
    raise AssertionError("no solver run reported progress in time")


def test_scancel_of_a_running_job_resumes_from_its_checkpoint(tmp_path):
    """scancel sends SIGTERM: the solver writes a checkpoint and stops; squeue shows the job
    CANCELLED, Snakemake retries it (retries: 2 in the profile) and the retry resumes."""
    cpus = _cluster_or_skip()
    config = tmp_path / "one_run.yaml"
    config.write_text(yaml.safe_dump({"axes": {"n_p": [0.4], "kappa": [1.0], "bc": ["dbc_all"]},
                                      # long enough to be still running when scancel arrives: the
                                      # first progress line comes after 10 s, and at 59bb06f a
                                      # 1.5 s window ended in 10.7 s (then the signal came during
                                      # the output and the retry started over); 4 s takes ~30 s
                                      "fixed": {"t_end": 4.0, "output_interval": 0.01}}))
    env = _cluster_env()
    env["PATH"] = os.path.dirname(sys.executable) + os.pathsep + env.get("PATH", "")
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "-d", str(tmp_path),
           "--profile", str(PROFILE), *_submit_args(cpus, config)]
    log = open(tmp_path / "snakemake.out", "w")
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    try:
        job, run_log = _running_run_job(tmp_path / "logs", time.time() + 300)
        subprocess.run(["scancel", job], check=True)
        # idle: about 2 min in all; on a machine shared with other work Numba's threads slow the
        # retried run many times over (7 min for a 25 s run was seen), so allow for that
        rc = proc.wait(timeout=1200)
    finally:
        if proc.poll() is None:        # a background Snakemake ignores SIGINT: SIGTERM stops it
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=60)
        log.close()
    out = (tmp_path / "snakemake.out").read_text()
    assert rc == 0, out
    assert "CANCELLED" in out or "cancelled" in out.lower(), out
    assert "resuming from checkpoint" in run_log.read_text(), run_log.read_text()
    res = tmp_path / "results" / "default"
    assert len(list((res / "runs").rglob("run.nc"))) == 1
    assert (res / "tables" / "table4.csv").stat().st_size > 0
