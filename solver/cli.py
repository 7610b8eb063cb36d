"""Command line: ``python -m solver run CASE.yaml --out RUN.nc [--set KEY=VALUE ...]`` and ``bench``.

Exit codes of ``run``: 0 done (RUN.nc written, checkpoints removed); 2 bad input (case, override,
or a checkpoint of another case in RUN.nc.ckpt/), nothing written; 3 physics failure (guards:
non-finite values, too many excluded particles, time step below dt_min): the measurements up to
that point are in RUN.failed.nc, RUN.nc is not written; 128 + N after signal N (SIGTERM, SIGINT):
a checkpoint was written, the same command resumes; 4 a file could not be written (disk full,
read-only folder, ...): one line names the path and the cause, nothing partial is left, the
newest valid checkpoint is kept (the final state too, where it fits), so that the same command
resumes from it once the cause is fixed.

Going on from a checkpoint: a rerun with a later ``t_end`` (or an ``output_interval`` that is a
whole multiple of the old one) resumes from the newest checkpoint; ``--keep-state`` keeps the
final state of a finished run, so that it can be extended later.

A run whose process compiled the solver's loops (a cold Numba cache) starts itself again once,
after its first step, on the code it has just cached, so that its numbers are those of every later
run (solver/cached_code.py).

With the case key ``snapshot_interval`` > 0 the run also writes particle snapshots for ParaView
into RUN.snapshots/ beside RUN.nc (open RUN.snapshots/RUN.pvd; solver/snapshots.py).
"""
from __future__ import annotations

import argparse
import signal
import sys
from pathlib import Path

from . import cached_code
from .case import CaseError
from .checkpoint import CheckpointError
from .defaults import CHECKPOINT_EVERY_S
from .write_errors import EXIT_WRITE_FAILED, WriteError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m solver", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run one case and write its measurements to netCDF")
    run.add_argument("case", help="case file (YAML), e.g. config/cases/capasso2021.yaml")
    run.add_argument("--out", required=True, help="output netCDF file (written atomically)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="override a case key (dotted for nested keys, e.g. gate.acceleration=9.81)")
    run.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    run.add_argument("--progress-every", type=float, default=10.0, metavar="SECONDS",
                     help="seconds of wall time between progress lines (default 10)")
    run.add_argument("--quiet", action="store_true", help="no progress lines")
    run.add_argument("--checkpoint-every", type=_non_negative, default=CHECKPOINT_EVERY_S, metavar="SECONDS",
                     help=f"seconds of wall time between checkpoints in OUT.ckpt/ (default {CHECKPOINT_EVERY_S:g}; "
                          "0 = none; the case key checkpoint_interval adds checkpoints every so many simulated "
                          "seconds)")
    run.add_argument("--keep-state", action="store_true",
                     help="keep the final state in OUT.ckpt/ after the run, so that a rerun with a later t_end "
                          "goes on from it (default: remove the checkpoints once OUT is written)")
    run.add_argument("--no-resume", action="store_true",
                     help="start over even if OUT.ckpt/ holds a checkpoint of this case (default: resume from "
                          "the newest valid one)")

    bench = sub.add_parser("bench", help="time the solver on fixed bench cases: still water, a mid-flow state, real-flow windows (not a test)")
    bench.add_argument("--case", action="append", default=None, help="bench case name (repeatable)")
    bench.add_argument("--steps", type=int, default=None, help="timed steps per case")
    bench.add_argument("--json", action="store_true", help="print one JSON list instead of a table")
    bench.add_argument("--threads", type=int, default=None, help="numba threads (default: all cores)")
    bench.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                       help="override a key of every bench case, e.g. bc=mdbc (for cost ratios)")
    bench.add_argument("--cache", type=Path, default=None,
                       help="folder for the bench's cached mid-flow states (default: $XDG_CACHE_HOME/dambreak-sph/bench)")
    return parser


def _non_negative(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not value >= 0.0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value


class _CompiledHere(Exception):
    """This process compiled the solver's loops: the run starts again on the cached code."""

    def __init__(self, names: list[str]):
        super().__init__(", ".join(names))
        self.names = names


class _Interrupted(Exception):
    """SIGTERM/SIGINT arrived: a checkpoint has been written, the run stops."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def cmd_run(args: argparse.Namespace, restart_allowed: bool = False) -> int:
    """The ``run`` command. ``restart_allowed``: a process that compiled the loops starts itself
    again on the cached code (solver/cached_code.py); only where this process is the command."""
    from . import checkpoint as ck
    from .case import load_case

    overrides = list(args.overrides)
    if args.threads is not None:
        overrides.append(f"threads={args.threads}")
    case = load_case(args.case, overrides)        # bad input: exit 2 before anything is written
    out = Path(args.out)
    where = ck.folder(out)
    held = ck.lock(where)                         # one solver per output
    try:
        return _run_locked(args, case, out, where, restart_allowed)
    except _CompiledHere as here:
        compiled = here.names
    except WriteError as exc:
        print(f"error: {exc}. {_what_is_kept(where, case)}", file=sys.stderr)
        return EXIT_WRITE_FAILED
    finally:
        held.close()
        if where.is_dir() and not any(where.glob("ckpt-*.json")):
            ck.remove(where)                      # nothing to resume from: no empty folder left
    cached_code.restart(compiled)                 # the lock is released: the new process takes it
    return 0                                      # not reached: restart replaces this process


def _what_is_kept(where: Path, case: dict) -> str:
    from . import checkpoint as ck

    found = ck.latest(where, case, log=None) if where.is_dir() else None
    if found is None:
        return "No checkpoint to resume from."
    return (f"Kept: checkpoint {found.meta_path} (t = {found.meta['time']:.6g} s); fix the cause and "
            "rerun the same command to resume from it.")


def _space_needed(sim, case: dict) -> float:
    """Bytes a run's files need: the checkpoints kept at once (+1 being written) and the output."""
    from . import checkpoint as ck
    from .defaults import CHECKPOINT_KEEP

    state = sum(a.nbytes for a in ck.capture(sim).values())
    n_out = case["t_end"] / case["output_interval"] + 1
    per_sample = 8 * (len(case["gauges"]) + len(case["probes"]) + 3 + 8)
    return state * (CHECKPOINT_KEEP + 1) + n_out * per_sample


def _finish(sim, ds, out: Path, where: Path, keep_state: bool) -> None:
    """Write RUN.nc; the checkpoints go only once it is safely written (unless ``keep_state``).

    If RUN.nc cannot be written, the final state is saved as a checkpoint where it fits, so
    that the rerun resumes at t_end and only writes the file.
    """
    from . import checkpoint as ck
    from .output import write_atomic

    if keep_state:
        ck.write(sim, where, keep=1)
    try:
        write_atomic(ds, out)
    except WriteError:
        if not keep_state:
            try:
                ck.write(sim, where)
            except WriteError:
                pass                      # the older checkpoints stay valid
        raise
    if not keep_state:
        ck.remove(where)


def _run_locked(args: argparse.Namespace, case: dict, out: Path, where: Path, check_code: bool) -> int:
    from . import checkpoint as ck
    from . import provenance, snapshots
    from .guards import PhysicsError
    from .output import failure_path, write_atomic
    from .simulation import Simulation
    from .write_errors import space_warning

    found = None if args.no_resume else ck.latest(where, case)   # refuses another case's checkpoint
    provenance.record_code_state()      # the commit this run starts from, not the one when it ends
    sim = Simulation(case, progress=not args.quiet, progress_every=args.progress_every)
    print(f"{case['name']}: {sim.nf} fluid + {sim.nb} boundary particles, dp = {case['dp']:g} m, "
          f"h = {sim.d.h:.4g} m, c0 = {sim.d.c0:.4g} m/s, t_end = {case['t_end']:g} s", file=sys.stderr)
    warning = space_warning(out.parent, _space_needed(sim, case))
    if warning:
        print(warning, file=sys.stderr)
    if found is not None:
        ck.restore(sim, found)
        print(f"resuming from checkpoint {found.meta_path} at t = {sim.t:.6g} s, step {sim.steps} "
              f"(restart {sim.restarts}; --no-resume starts over)", file=sys.stderr)
    else:
        ck.clear(where)    # stale checkpoints of an abandoned run must not outrank the new ones
        snapshots.clear(snapshots.folder(out))   # nor may its snapshots mix with the new ones
    snap = snapshots.SnapshotWriter(out, case["snapshot_interval"])
    saver = ck.Checkpointer(where, args.checkpoint_every, case["checkpoint_interval"], t_start=sim.t,
                            t_end=case["t_end"], log=None if args.quiet else sys.stderr)
    pending: list[int] = []
    first_step = [sim.steps + 1] if check_code else []    # by then every hot loop has been called

    def hook(s) -> None:
        if first_step and s.steps >= first_step[0] and not pending:   # a signal stops, never restarts
            first_step.clear()
            compiled = cached_code.compiled_here()
            if compiled:
                raise _CompiledHere(compiled)
        saver(s)
        if pending:
            ck.write(s, where)
            raise _Interrupted(pending[0])

    previous = {sig: signal.signal(sig, lambda signum, frame: pending.append(signum))
                for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        ds = sim.run(hook=snap, checkpoint=hook)
    except _Interrupted as stop:
        print(f"interrupted by signal {stop.signum} at t = {sim.t:.6g} s, step {sim.steps}: checkpoint written to "
              f"{where}; rerun the same command to resume", file=sys.stderr)
        return 128 + stop.signum
    except PhysicsError as exc:
        sim.wall_time = sim.elapsed()
        failed = write_atomic(sim.dataset(exc.attrs()), failure_path(out))
        n = len(sim.samples.get("time", ()))
        last = f" up to t = {sim.samples['time'][-1]:.6g} s" if n else ""
        print(f"error: {exc}", file=sys.stderr)
        print(f"the run stopped (physics failure): {n} samples{last} kept in {failed}; {out} not written",
              file=sys.stderr)
        return 3
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    _finish(sim, ds, out, where, args.keep_state)
    failure_path(out).unlink(missing_ok=True)   # a failure record of an earlier attempt is stale now
    n = sim.n_fluid0 + sim.nb
    rate = n * sim.steps / sim.wall_time if sim.wall_time > 0 else 0.0
    resumed = f", resumed {sim.restarts}x" if sim.restarts else ""
    ckpts = f", {saver.written} checkpoints ({saver.seconds:.2f} s)" if saver.written else ""
    if snap.written:
        ckpts += f", {snap.written} snapshots ({snap.bytes / 1e6:.3g} MB) in {snap.where}"
    print(f"done: {n} particles ({sim.n_fluid0} fluid, {sim.nb} boundary), {sim.steps} steps, "
          f"wall {sim.wall_time:.1f} s{resumed}{ckpts}, {rate:.3g} particle-steps/s, excluded {sim.excluded} "
          f"-> {args.out}", file=sys.stderr)
    return 0


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "run":
            return cmd_run(args, restart_allowed=argv is None and cached_code.may_restart())
        from .bench import run_bench
        return run_bench(args.case, args.steps, args.json, args.threads, args.overrides, args.cache)
    except (CaseError, CheckpointError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
