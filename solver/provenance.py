"""Where an output came from: project version, git commit, library versions, creation time and
the fully resolved case (as YAML text, with its SHA-256).

Every lookup fails soft: outside a git checkout, without git, or for a library that is not
installed, the value is "unknown"; provenance never stops a run from writing its results.
Attribute names follow the NetCDF Attribute Convention for Data Discovery (ACDD 1.3:
``date_created``) and CF 1.8 section 2.6.2 (``source``, ``history``) where they have one.
"""
from __future__ import annotations

import datetime as _dt
import hashlib
import subprocess
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

UNKNOWN = "unknown"
# distribution names of the libraries whose versions decide what a run computes and writes
LIBRARIES = ("numpy", "numba", "xarray", "netCDF4")
_PACKAGE_DIR = Path(__file__).resolve().parent
_GIT_TIMEOUT_S = 10.0


def utc_now_iso() -> str:
    """The current time in UTC as ISO 8601, to the second: '2026-12-14T21:50:00+00:00'."""
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")


def library_versions() -> dict[str, str]:
    """``{'<lib>_version': '1.2.3'}`` for each of LIBRARIES ('unknown' if not installed)."""
    out = {}
    for name in LIBRARIES:
        try:
            out[f"{name}_version"] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[f"{name}_version"] = UNKNOWN
    return out


def _git(*args: str) -> str | None:
    """stdout of ``git -C <solver package> ARGS``, or None when git is missing or fails."""
    try:
        proc = subprocess.run(["git", "-C", str(_PACKAGE_DIR), *args], capture_output=True, text=True,
                              timeout=_GIT_TIMEOUT_S)
    except (OSError, subprocess.SubprocessError):
        return None
    return proc.stdout.strip() if proc.returncode == 0 else None


def git_state() -> tuple[str, str]:
    """(commit, dirty) of the checkout this solver is imported from.

    commit: the full SHA-1 of HEAD; dirty: 'true' when tracked files differ from HEAD, else
    'false'. Both 'unknown' when git is missing or the solver's files are not tracked by a git
    checkout (an installed wheel, say, even one that sits inside some other repository).
    """
    if _git("ls-files", "--error-unmatch", "__init__.py") is None:
        return UNKNOWN, UNKNOWN
    commit = _git("rev-parse", "HEAD")
    status = _git("status", "--porcelain", "--untracked-files=no")
    if commit is None:
        return UNKNOWN, UNKNOWN
    return commit, UNKNOWN if status is None else ("true" if status else "false")


# the checkout's (commit, dirty) when this process started its run (record_code_state), or None
_run_start_state: tuple[str, str] | None = None


def record_code_state() -> None:
    """Note the checkout's commit and dirty flag now, at the start of a run.

    The process runs the code it imported when it started; a run can last days, and a
    ``git pull`` or a commit in that time would otherwise label its file with code it never ran.
    ``provenance_attributes`` reports the state noted here (the state when it is called, if this
    was never called).
    """
    global _run_start_state
    _run_start_state = git_state()


def case_yaml(case: dict[str, Any]) -> str:
    """The resolved case (every key, defaults and overrides applied, geometry included) as YAML
    text that ``yaml.safe_load`` reads back to an equal dict (floats are written by repr: exact)."""
    return yaml.safe_dump(case, sort_keys=False, default_flow_style=None, width=100)


def sha256_text(text: str) -> str:
    """Hex SHA-256 of the UTF-8 bytes of ``text``."""
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def provenance_attributes(case: dict[str, Any]) -> dict[str, str]:
    """Global attributes that say which code, libraries and case made the file, and when."""
    from . import __version__

    commit, dirty = _run_start_state if _run_start_state is not None else git_state()
    created = utc_now_iso()
    text = case_yaml(case)
    attrs = {"version": __version__, "git_commit": commit, "git_dirty": dirty}
    attrs.update(library_versions())
    attrs.update(date_created=created,
                 source=f"dambreak-sph {__version__} (git {commit}{', dirty' if dirty == 'true' else ''}): "
                        "python -m solver run",
                 history=f"{created} written by dambreak-sph {__version__} (python -m solver run)",
                 case_yaml=text, case_sha256=sha256_text(text))
    return attrs
