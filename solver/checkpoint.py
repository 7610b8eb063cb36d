"""Checkpoints: the full state of a run, written while it runs, so that a killed run can resume.

Layout: RUN.nc.ckpt/ beside the output RUN.nc holds, per checkpoint, ``ckpt-<step>.npz`` (the
arrays) and ``ckpt-<step>.json`` (a small human-readable meta: format, solver version, step,
time, the case and its hash, the npz's size and SHA-256). Both are written to a temporary name,
fsynced and renamed (output.atomic_file); the JSON is written last and is the commit record: a
checkpoint counts only if its JSON parses and the npz matches the recorded size and checksum, so
one cut short by a kill or a full disk is skipped in favour of the one before. The newest
``CHECKPOINT_KEEP`` (2) are kept; the folder is removed once RUN.nc is written.

Why .npz + JSON and not netCDF: np.savez stores every array (float64 state, int64 rows, the
ragged per-sample lists) with its exact dtype and bits, with no dependency beyond numpy and at
disk speed (uncompressed); the run's netCDF is the measurement contract, a checkpoint is a
private memory dump. The JSON lets a person (or ``jq``) see what a checkpoint is without Python.

What is saved: the fluid (``fs``, every row and column, excluded particles included) and
boundary (``bs``) float arrays, the boundary int rows (``bi``), the fluid particles' initial
indices (``fid``), the active count ``nf``, t, steps, dt, dt_cfl, the excluded counts, the
samples recorded so far and the wall time used. Everything else a step reads (cell lists, rates,
pressures) is recomputed from these at the start of the next step, so a resumed run repeats the
uninterrupted one's arithmetic exactly: the pair loops give each particle's sums to one thread
in a fixed neighbour order, so for a given machine and build the results are bitwise identical
(tests/test_checkpoint.py checks this with tolerance 0, and at 1 vs 2 threads).

Resuming: ``python -m solver run`` with the same case and --out resumes from the newest valid
checkpoint (``--no-resume`` starts over). A checkpoint whose case differs (keys compared after
defaults are filled in, except defaults.RESUME_FREE_KEYS, which cannot change the trajectory) is
refused with the differing keys named (CheckpointMismatch, exit code 2).
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import os
import re
import socket
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__, probe_mean
from .case import whole_multiple
from .defaults import CHECKPOINT_KEEP, RESUME_EXTEND_KEYS, RESUME_FREE_KEYS
from .write_errors import WriteError

FORMAT = 2      # 2: the boundary state has the mDBC2 rows (state.TVX .. state.ON)
_NAME = re.compile(r"^ckpt-(\d{10})\.json$")
SCALARS = ("nf", "t", "steps", "dt", "dt_cfl", "excluded", "excluded_domain", "excluded_density",
           "wall_time", "restarts")
ARRAYS = ("fs", "bs", "bi", "fid", "probe_mean_state")   # the last: probe_mean.py's running sums


class CheckpointError(RuntimeError):
    """A checkpoint cannot be used for this run (different case, different array layout)."""


class CheckpointMismatch(CheckpointError):
    """The newest valid checkpoint was written for another case or other parameters."""


@dataclass
class Found:
    """A valid checkpoint on disk."""

    meta_path: Path
    npz_path: Path
    meta: dict[str, Any]


def folder(out: str | Path) -> Path:
    """The checkpoint folder of an output: RUN.nc -> RUN.nc.ckpt/."""
    out = Path(out)
    return out.with_name(out.name + ".ckpt")


def case_identity(case: dict[str, Any]) -> dict[str, Any]:
    """The part of a case that a resumed run must share with its checkpoint."""
    return {k: v for k, v in case.items() if k not in RESUME_FREE_KEYS + RESUME_EXTEND_KEYS}


def case_hash(case: dict[str, Any]) -> str:
    """SHA-256 of the canonical JSON of case_identity(case) (sorted keys; floats by repr: exact)."""
    text = json.dumps(case_identity(case), sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()


def differing_keys(old: Any, new: Any, prefix: str = "") -> list[str]:
    """Dotted keys whose values differ between two cases, as 'key: checkpoint X, now Y'."""
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for key in sorted(set(old) | set(new), key=str):
            if not prefix and key in RESUME_FREE_KEYS + RESUME_EXTEND_KEYS:
                continue
            name = f"{prefix}{key}"
            if key not in old:
                out.append(f"{name}: not in the checkpoint, now {new[key]!r}")
            elif key not in new:
                out.append(f"{name}: checkpoint {old[key]!r}, now absent")
            else:
                out += differing_keys(old[key], new[key], name + ".")
        return out
    if isinstance(old, list) and isinstance(new, list) and len(old) == len(new):
        return [d for i, (a, b) in enumerate(zip(old, new)) for d in differing_keys(a, b, f"{prefix}{i}.")]
    if old != new:
        return [f"{prefix.rstrip('.') or '(case)'}: checkpoint {old!r}, now {new!r}"]
    return []


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


# ----------------------------------------------------------------------------- writing


def capture(sim) -> dict[str, np.ndarray]:
    """The arrays of a checkpoint (copies are not needed: np.savez writes them at once)."""
    arrays = {name: getattr(sim, name) for name in ARRAYS}
    scalars = {"nf": sim.nf, "t": sim.t, "steps": sim.steps, "dt": sim.dt, "dt_cfl": sim.dt_cfl,
               "excluded": sim.excluded, "excluded_domain": sim.excluded_domain,
               "excluded_density": sim.excluded_density, "wall_time": sim.elapsed(), "restarts": sim.restarts}
    for name, value in scalars.items():
        arrays[f"scalar_{name}"] = np.asarray(value, np.int64 if isinstance(value, int) else np.float64)
    for key, values in sim.samples.items():
        arrays[f"sample_{key}"] = np.asarray(values)
    return arrays


def write(sim, where: Path, keep: int = CHECKPOINT_KEEP) -> Path:
    """Write one checkpoint of sim into folder ``where`` (atomically) and prune to the newest ``keep``."""
    from .output import atomic_file   # (xarray is imported only when needed)

    try:
        where.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WriteError(where, exc) from exc
    stem = f"ckpt-{sim.steps:010d}"
    npz_path = where / f"{stem}.npz"
    arrays = capture(sim)

    def save_npz(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)

    atomic_file(npz_path, save_npz, durable=True)
    meta = {"format": FORMAT, "solver_version": __version__, "step": int(sim.steps), "time": float(sim.t),
            "n_fluid_active": int(sim.nf), "samples": len(sim.samples.get("time", ())),
            "npz": npz_path.name, "bytes": npz_path.stat().st_size, "sha256": _sha256(npz_path),
            "written": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "case_hash": case_hash(sim.case), "case": sim.case}
    text = json.dumps(meta, indent=1, sort_keys=True, allow_nan=True) + "\n"
    meta_path = where / f"{stem}.json"

    def save_meta(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)

    try:
        atomic_file(meta_path, save_meta, durable=True)
    except WriteError:
        npz_path.unlink(missing_ok=True)      # no meta, no checkpoint: free its space at once
        raise
    prune(where, keep)
    return meta_path


def prune(where: Path, keep: int) -> None:
    """Delete all but the newest ``keep`` checkpoints (meta first, so no meta points at a deleted npz)."""
    metas = sorted(p for p in where.glob("ckpt-*.json") if _NAME.match(p.name))
    for meta in metas[:-keep] if keep > 0 else metas:
        meta.unlink(missing_ok=True)
        meta.with_suffix(".npz").unlink(missing_ok=True)
    named = {p.with_suffix(".npz").name for p in metas[-keep:]} if keep > 0 else set()
    for npz in where.glob("ckpt-*.npz"):   # orphans: an npz whose meta was never written
        if npz.name not in named and not npz.with_suffix(".json").exists():
            npz.unlink(missing_ok=True)
    for tmp in where.glob(".ckpt-*.tmp"):   # temporary files of a write cut short by a kill
        tmp.unlink(missing_ok=True)          # (ours are renamed by now; the lock keeps others out)


def clear(where: Path) -> None:
    """Remove the checkpoints in the folder (a fresh start); the folder and its lock stay."""
    if where.is_dir():
        for path in where.iterdir():
            if path.name.startswith(("ckpt-", ".ckpt-")):
                path.unlink(missing_ok=True)


def remove(where: Path) -> None:
    """Remove the checkpoint folder (the run is done and RUN.nc written)."""
    if where.is_dir():
        shutil.rmtree(where)


def lock(where: Path):
    """Hold an exclusive lock on ``where/lock`` for as long as the returned file stays open.

    Two solvers on the same output (an orphan of a killed Snakemake and its restart, say) would
    write over each other's checkpoints; the second one stops instead (CheckpointError, exit 2).
    The lock goes with the process, however it ends (flock; on file systems without flock the
    run goes on unlocked).
    """
    import fcntl

    where.mkdir(parents=True, exist_ok=True)
    fh = open(where / "lock", "a+")
    try:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        fh.seek(0)
        holder = fh.read().strip() or "another process"
        fh.close()
        raise CheckpointError(f"{where}: another solver ({holder}) is running with this output; "
                              f"wait for it or stop it first") from None
    except OSError:
        return fh     # no flock here (some network file systems): go on without
    fh.seek(0)
    fh.truncate()
    fh.write(f"pid {os.getpid()} on {socket.gethostname()}\n")
    fh.flush()
    return fh


class Checkpointer:
    """The hook Simulation.run calls after every step and sample: writes a checkpoint when
    ``every_wall`` seconds of wall time have passed since the last one, or the simulated time
    has crossed the next multiple of ``every_sim`` (0 disables either).

    Writing never changes the state, and checkpoints are taken where the loop happens to be:
    the time steps of a run with checkpoints are those of one without.
    """

    def __init__(self, where: Path, every_wall: float, every_sim: float, t_start: float = 0.0,
                 t_end: float = math.inf, keep: int = CHECKPOINT_KEEP, log=None):
        self.where = where
        self.every_wall = every_wall
        self.every_sim = every_sim
        self.keep = keep
        self.log = log
        self.t_end = t_end      # no checkpoint once the run has reached t_end (it is about to finish)
        self.last_wall = time.perf_counter()
        self.next_sim = self._next_multiple(t_start)
        self.written = 0
        self.seconds = 0.0    # wall time spent writing checkpoints

    def _next_multiple(self, t: float) -> float:
        if self.every_sim <= 0:
            return math.inf
        return (math.floor(t / self.every_sim + 1e-9) + 1) * self.every_sim

    def __call__(self, sim) -> None:
        now = time.perf_counter()
        due_wall = self.every_wall > 0 and now - self.last_wall >= self.every_wall
        due_sim = sim.t >= self.next_sim - 1e-12
        if not (due_wall or due_sim) or sim.t >= self.t_end - 1e-12:
            return
        path = write(sim, self.where, self.keep)
        done = time.perf_counter()
        self.seconds += done - now
        self.written += 1
        self.last_wall = done
        self.next_sim = self._next_multiple(sim.t)
        if self.log is not None:
            print(f"checkpoint at t = {sim.t:.6g} s, step {sim.steps} -> {path} ({done - now:.2f} s)",
                  file=self.log, flush=True)


# ----------------------------------------------------------------------------- reading


def _check(meta_path: Path) -> tuple[Found | None, str]:
    """A valid checkpoint, or None and why not."""
    try:
        meta = json.loads(meta_path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        return None, f"unreadable meta ({exc.__class__.__name__}: {exc})"
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        return None, f"format {meta.get('format') if isinstance(meta, dict) else None!r}, expected {FORMAT}"
    npz = meta_path.with_name(str(meta.get("npz", "")))
    if not npz.is_file():
        return None, f"{npz.name} is missing"
    size = npz.stat().st_size
    if size != meta.get("bytes"):
        return None, f"{npz.name} has {size} bytes, the meta says {meta.get('bytes')} (cut short?)"
    if _sha256(npz) != meta.get("sha256"):
        return None, f"{npz.name} does not match its SHA-256 (corrupt)"
    return Found(meta_path, npz, meta), ""


def latest(where: Path, case: dict[str, Any], log: Any = "stderr") -> Found | None:
    """The newest valid checkpoint in ``where`` for this case; None if there is none.

    Invalid checkpoints (cut short, corrupt) are skipped with a note on ``log``. Raises
    CheckpointMismatch, naming the differing keys, if the newest valid one belongs to another case.
    """
    if log == "stderr":
        log = sys.stderr
    if not where.is_dir():
        return None
    metas = sorted((p for p in where.glob("ckpt-*.json") if _NAME.match(p.name)), reverse=True)
    for meta_path in metas:
        found, why = _check(meta_path)
        if found is None:
            if log is not None:
                print(f"note: skipping checkpoint {meta_path}: {why}", file=log)
            continue
        diffs = differing_keys(found.meta.get("case", {}), case)
        diffs += extension_problems(found.meta, case)
        if diffs:
            raise CheckpointMismatch(
                f"checkpoint {meta_path} was written for a different case or parameters: "
                + "; ".join(diffs)
                + f". Remove {where} or run with --no-resume to start over.")
        return found
    return None


def extension_problems(meta: dict[str, Any], case: dict[str, Any]) -> list[str]:
    """Why a checkpoint cannot go on under this case's t_end and output_interval ([] if it can).

    t_end only says where the run stops, so any t_end at or after the checkpoint's time may go
    on from it (a finished run's kept final state included). A new output_interval must be a
    whole multiple of the old one: the samples already taken are then thinned to it, and none
    is missing.
    """
    old = meta.get("case", {})
    problems = []
    t_ckpt = float(meta.get("time", 0.0))
    if case["t_end"] < t_ckpt - 1e-9:
        problems.append(f"t_end: {case['t_end']!r} is before the checkpoint's t = {t_ckpt:.6g} s")
    if "output_interval" in old and whole_multiple(case["output_interval"], old["output_interval"]) is None:
        problems.append(f"output_interval: checkpoint {old['output_interval']!r}, now "
                        f"{case['output_interval']!r} (only a whole multiple of the old one can go on)")
    return problems


def _thin_samples(samples: dict[str, list], every: int, averaged: tuple[str, ...] = ()) -> dict[str, list]:
    """Every ``every``-th sample (times 0, k dt, 2 k dt, ...), for an output_interval k x the old.

    The series in ``averaged`` are interval means (probe_sampling: interval_mean): each new sample
    is the time-weighted mean of the old ones in its interval (probe_mean.thin_means).
    """
    if every <= 1:
        return samples
    out = {key: values[::every] for key, values in samples.items()}
    for key in averaged:
        if key in samples:
            out[key] = list(probe_mean.thin_means(samples["time"], samples[key], every))
    return out


def restore(sim, found: Found) -> None:
    """Put a checkpoint's state into a freshly built Simulation of the same case."""
    with np.load(found.npz_path, allow_pickle=False) as data:
        for name in ARRAYS:
            saved = data[name]
            mine = getattr(sim, name)
            if saved.shape != mine.shape or saved.dtype != mine.dtype:
                raise CheckpointError(
                    f"checkpoint {found.meta_path}: array {name} is {saved.dtype}{list(saved.shape)}, this solver "
                    f"builds {mine.dtype}{list(mine.shape)} for the case (written by solver "
                    f"{found.meta.get('solver_version')}, this is {__version__}); run with --no-resume")
            mine[...] = saved
        scalars = {name: data[f"scalar_{name}"].item() for name in SCALARS}
        samples = {key[len("sample_"):]: list(data[key]) for key in data.files if key.startswith("sample_")}
    old_interval = found.meta.get("case", {}).get("output_interval", sim.case["output_interval"])
    averaged = probe_mean.AVERAGED if sim.case["probe_sampling"] == probe_mean.INTERVAL_MEAN else ()
    samples = _thin_samples(samples, whole_multiple(sim.case["output_interval"], old_interval) or 1, averaged)
    sim.nf = int(scalars["nf"])
    sim.t = float(scalars["t"])
    sim.steps = int(scalars["steps"])
    sim.dt = float(scalars["dt"])
    sim.dt_cfl = float(scalars["dt_cfl"])
    sim.excluded = int(scalars["excluded"])
    sim.excluded_domain = int(scalars["excluded_domain"])
    sim.excluded_density = int(scalars["excluded_density"])
    sim.wall_before = float(scalars["wall_time"])
    sim.restarts = int(scalars["restarts"]) + 1
    sim.samples = samples
