"""Run on Numba's cached machine code only, so that a run's numbers do not depend on the cache.

Numba's code compiled in the running process and the same functions loaded from its on-disk
cache (``cache=True``) can round the float32 pair sums differently (docs/performance.md,
"Reproducibility, and its one limit"; the assembly Numba prints is the same for both, so the
difference lies somewhere in Numba's JIT and cache paths, not in this project's code). A run that
compiled its loops therefore differs at round-off level from every later run of the same case,
and in a dam break (a chaotic flow) such a difference can grow to the third digit of a gauge's
W*. On a fresh checkout, Snakemake's first run of a sweep was that run.

So the ``run`` command checks, after its first step (by then every hot loop has been called),
whether this process compiled any of the solver's cached functions. If it did, the process has
just filled the cache, and it starts itself again (``os.execve``, the same command line); the new
process loads every loop from the cache, as any later run will. The check happens once, and a
restarted process never restarts again (``RESTARTED_ENV``), so a cache that cannot be written
costs one restart, not a loop. Nothing has been written by then but the t = 0 snapshot, which
the new process writes again. A SIGTERM or SIGINT that arrives while the loops compile stops the
run as at any other step (a checkpoint, exit 128 + N); it never restarts it.
"""
from __future__ import annotations

import os
import sys

from numba.core.dispatcher import Dispatcher

# set in the environment of the restarted process: it runs on whatever code it has
RESTARTED_ENV = "DAMBREAK_CACHED_CODE_RESTART"
PACKAGE = __name__.rpartition(".")[0]


def solver_dispatchers() -> list[Dispatcher]:
    """The cached (``cache=True``) Numba functions of the loaded solver modules, each once."""
    modules = [m for name, m in list(sys.modules.items())
               if m is not None and (name == PACKAGE or name.startswith(PACKAGE + "."))]
    found: dict[int, Dispatcher] = {}
    for module in modules:
        for obj in vars(module).values():
            if isinstance(obj, Dispatcher) and obj.stats.cache_path is not None:
                found.setdefault(id(obj), obj)
    return list(found.values())


def compiled_here() -> list[str]:
    """Names of the solver's cached functions that this process compiled rather than loaded (sorted)."""
    return sorted({d.py_func.__qualname__ for d in solver_dispatchers() if sum(d.stats.cache_misses.values())})


def may_restart(env: dict[str, str] | None = None) -> bool:
    """False in a process that is itself the restart."""
    return (os.environ if env is None else env).get(RESTARTED_ENV) != "1"


def restart(names: list[str]) -> None:
    """Replace this process by the same command line, which now finds every loop in the cache."""
    shown = ", ".join(names[:4]) + (f" and {len(names) - 4} more" if len(names) > 4 else "")
    print(f"note: this process compiled the solver's loops ({shown}) and cached them; starting again "
          "on the cached code, which every later run uses, so that this run's numbers are theirs",
          file=sys.stderr, flush=True)
    sys.stdout.flush()                    # execve drops what Python still buffers
    env = dict(os.environ, **{RESTARTED_ENV: "1"})
    os.execve(sys.executable, list(sys.orig_argv), env)
