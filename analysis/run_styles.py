"""Line styles that show a sweep's structure: one colour family per boundary treatment, darker for
finer resolution, one dash pattern per value of the other axes (for example kappa).

With ten runs in matplotlib's ten cycle colours a reader has to decode every line from the legend;
with these styles the treatment, the resolution and kappa of a line can be read off it, and a
run keeps its style in every figure of a sweep. A sweep with more treatments or more
combinations of the other axes than there are families or dash patterns falls back to the
colour cycle.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from matplotlib import colormaps

from .runs import DEFAULT_S, dp_of

FAMILY_AXIS = "bc"
FAMILIES = ("Blues", "Oranges", "Greens", "Purples", "Reds", "Greys")   # matplotlib colour maps
# the shipped treatments keep their family in every preset (the paper's DBC label `dbc` is blue
# in the Capasso and the SPHERIC sweeps alike); other values take the families left, in order
KNOWN_FAMILIES = {"dbc": "Blues", "mdbc": "Oranges", "dbc_all": "Greens"}
DASHES = ("-", "--", ":", "-.")
SHADES = (0.5, 0.95)           # where in the colour map the coarsest and the finest run lie
RESOLUTION_AXES = ("n_p", "dp")


def run_styles(params_list: Sequence[Mapping[str, Any]], s: float = DEFAULT_S) -> list[dict]:
    """``color`` and ``linestyle`` for each run of ``params_list`` (its order).

    Family: the value of ``bc`` (KNOWN_FAMILIES; all one family without that axis). Shade: the run's dp
    (:func:`analysis.runs.dp_of`, s [m]) among the dp of its family, coarse light to fine dark;
    without a resolution axis, the runs' order within the family. Dashes: the combination of the
    remaining axes.
    """
    families = _distinct(p.get(FAMILY_AXIS) for p in params_list)
    others = [_rest(p) for p in params_list]
    dashes = _distinct(others)
    spare = [f for f in FAMILIES if f not in KNOWN_FAMILIES.values()]
    unknown = [f for f in families if f not in KNOWN_FAMILIES]
    if len(unknown) > len(spare) or len(dashes) > len(DASHES):
        return [{"color": f"C{k % 10}", "linestyle": "-"} for k in range(len(params_list))]
    family_maps = {**KNOWN_FAMILIES, **dict(zip(unknown, spare))}
    styles = []
    for k, params in enumerate(params_list):
        family = params.get(FAMILY_AXIS)
        members = [q for q in params_list if q.get(FAMILY_AXIS) == family]
        shade = _shade(params, members, s, members.index(params))
        styles.append({"color": colormaps[family_maps[family]](shade),
                       "linestyle": DASHES[dashes.index(others[k])]})
    return styles


def _rest(params: Mapping[str, Any]) -> tuple:
    """The run's values of the axes that are neither the family nor the resolution."""
    return tuple(sorted((a, v) for a, v in params.items() if a != FAMILY_AXIS and a not in RESOLUTION_AXES))


def _distinct(values) -> list:
    seen: list = []
    for v in values:
        if v not in seen:
            seen.append(v)
    return seen


def _shade(params, members, s: float, position: int) -> float:
    """Where in the family's colour map the run lies: by its dp among the family's (fine dark)."""
    lo, hi = SHADES
    dps = [dp_of(q, s) for q in members]
    if all(np.isfinite(dps)):
        levels = sorted(set(dps), reverse=True)          # coarse first
        rank, count = levels.index(dp_of(params, s)), len(levels)
    else:
        rank, count = position, len(members)
    return 0.5 * (lo + hi) if count == 1 else lo + (hi - lo) * rank / (count - 1)
