"""Case files: load a YAML case, apply ``--set`` overrides, validate it (derived constants: solver/derived.py).

A case is a mapping with the run parameters of ``defaults.PARAMETERS`` at its top level and the
geometry sections ``tank``, ``fluid``, ``walls``, ``gate``, ``obstacles``, ``gauges``, ``probes``
and ``bodies`` (see config/cases/*.yaml, and docs in README.md).
"""
from __future__ import annotations

import copy
import math
import re
from pathlib import Path
from typing import Any

import yaml

from .boundary import TANK_BODY_PREFIX
from .defaults import PARAMETERS, default_values
from .derived import boundary_layers
from .lattice import TANK_FACES
from .validate import layout_problems, mdbc_layer_problems, structure_problems

GEOMETRY_KEYS = ("tank", "fluid", "walls", "gate", "obstacles", "gauges", "probes", "bodies")
META_KEYS = ("name", "description")
FACES = ("+x", "-x", "+y", "-y")


_EXPONENT = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)[eE][+-]?\d+$")


class CaseError(ValueError):
    """A case file or override is invalid; the message names each offending key."""


def load_case(path: str | Path, overrides: list[str] | None = None) -> dict[str, Any]:
    """Read a case file, apply ``KEY=VALUE`` overrides and validate it; returns the full case."""
    path = Path(path)
    if not path.is_file():
        raise CaseError(f"case file {str(path)!r} does not exist")
    with open(path) as fh:
        raw = yaml.safe_load(fh)
    if not isinstance(raw, dict):
        raise CaseError(f"{path}: a case file must be a YAML mapping, got {type(raw).__name__}")
    raw.setdefault("name", path.stem)
    case = complete_case(raw, source=str(path))
    for item in overrides or []:
        apply_override(case, item, source=str(path))
    validate_case(case, source=str(path))
    return case


def complete_case(raw: dict[str, Any], source: str = "case") -> dict[str, Any]:
    """Fill run parameters missing from a case with their defaults and reject unknown keys."""
    allowed = set(PARAMETERS) | set(GEOMETRY_KEYS) | set(META_KEYS)
    unknown = sorted(set(raw) - allowed)
    if unknown:
        raise CaseError(f"{source}: unknown key(s) {unknown}; allowed keys are {sorted(allowed)}")
    case = default_values()
    case.update({"walls": [], "gate": None, "obstacles": [], "gauges": [], "probes": [], "bodies": []})
    case.update(copy.deepcopy(raw))
    _fill_surface_defaults(case)
    return case


def _fill_surface_defaults(case: dict[str, Any]) -> None:
    """Optional per-surface keys get explicit defaults, so ``--set`` can reach them."""
    if isinstance(case.get("tank"), dict):
        case["tank"].setdefault("lid", False)
        case["tank"].setdefault("bc", {})
    solids = list(case["walls"] or []) + list(case["obstacles"] or [])
    if isinstance(case["gate"], dict):
        solids.append(case["gate"])
    for solid in solids:
        if isinstance(solid, dict):
            solid.setdefault("bc", None)            # None: follow the case's bc
            if "center" not in solid:
                solid.setdefault("thicken", False)


def parse_override(item: str) -> tuple[list[str], Any]:
    """Split ``a.b.c=value`` into a key path and a YAML-parsed value."""
    if "=" not in item:
        raise CaseError(f"override {item!r} must have the form KEY=VALUE")
    key, text = item.split("=", 1)
    key = key.strip()
    if not key:
        raise CaseError(f"override {item!r} has an empty key")
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise CaseError(f"override {key}: value {text!r} is not valid YAML ({exc})") from None
    if isinstance(value, str) and _EXPONENT.match(value):   # YAML 1.1 reads 1e-9 (no dot) as a string
        value = float(value)
    return key.split("."), value


def apply_override(case: dict[str, Any], item: str, source: str = "case") -> None:
    """Set one dotted key in the case, checking that the key exists and the type matches."""
    keys, value = parse_override(item)
    dotted = ".".join(keys)
    node: Any = case
    for depth, key in enumerate(keys[:-1]):
        node = _child(node, key, ".".join(keys[: depth + 1]), source)
    last = keys[-1]
    if isinstance(node, list):
        index = _list_index(node, last, dotted, source)
        old = node[index]
    elif isinstance(node, dict) and last in node:
        old = node[last]
    else:
        allowed = sorted(node) if isinstance(node, dict) else []
        raise CaseError(f"{source}: --set {dotted}: no such key; allowed here: {allowed}")
    if old is not None and not _same_kind(old, value):
        raise CaseError(f"{source}: --set {dotted}={value!r}: expected a value of type "
                        f"{type(old).__name__}, got {type(value).__name__}")
    if isinstance(old, float) and isinstance(value, int):
        value = float(value)
    if isinstance(node, list):
        node[index] = value
    else:
        node[last] = value


def _child(node: Any, key: str, dotted: str, source: str) -> Any:
    if isinstance(node, list):
        return node[_list_index(node, key, dotted, source)]
    if isinstance(node, dict) and key in node and isinstance(node[key], (dict, list)):
        return node[key]
    raise CaseError(f"{source}: --set {dotted}: no such nested key")


def _list_index(node: list, key: str, dotted: str, source: str) -> int:
    if not key.isdigit() or int(key) >= len(node):
        raise CaseError(f"{source}: --set {dotted}: list index must be 0..{len(node) - 1}, got {key!r}")
    return int(key)


def _same_kind(old: Any, new: Any) -> bool:
    number = (int, float)
    if isinstance(old, bool) or isinstance(new, bool):
        return isinstance(old, bool) and isinstance(new, bool)
    if isinstance(old, number):
        return isinstance(new, number)
    return isinstance(new, type(old))


def validate_case(case: dict[str, Any], source: str = "case") -> None:
    """Check every run parameter and the geometry; raise CaseError listing all problems."""
    problems = [p for name in PARAMETERS for p in _check_parameter(name, case[name])]
    if not problems:   # relations between parameters, once each one is valid on its own
        if case["output_interval"] > case["t_end"]:
            problems.append(f"output_interval={case['output_interval']} must not exceed t_end={case['t_end']}")
        problems += snapshot_interval_problems(case["snapshot_interval"], case["output_interval"])
        if case["mdbc_no_penetration"] and case["mdbc_slip"] == "vel0":
            problems.append("mdbc_no_penetration=True: needs mdbc_slip 'noslip' or 'freeslip' (the correction is "
                            "part of mDBC2); mdbc_slip is 'vel0'")
        if case["rho_min"] >= case["rho_max"]:
            problems.append(f"rho_min={case['rho_min']} must be below rho_max={case['rho_max']}")
        elif not case["rho_min"] < case["rho0"] < case["rho_max"]:
            problems.append(f"rho0={case['rho0']}: must lie inside rho_min..rho_max = "
                            f"{case['rho_min']}..{case['rho_max']}")
    problems += _check_geometry(case)
    if not problems:
        problems += mdbc_layer_problems(case, boundary_layers(case))
    if problems:
        raise CaseError(f"{source}: invalid case, {len(problems)} problem(s):\n  - "
                        + "\n  - ".join(f"{source}: {p}" for p in problems))


def whole_multiple(interval: float, base: float) -> int | None:
    """k where interval = k * base for a whole k >= 1 (to round-off), else None."""
    ratio = interval / base
    k = round(ratio)
    return k if k >= 1 and abs(ratio - k) <= 1e-9 * ratio else None


def snapshot_interval_problems(interval: float, output_interval: float) -> list[str]:
    """Snapshots are taken at sample times: the interval is 0 (off) or a whole multiple of output_interval."""
    if interval == 0.0 or whole_multiple(interval, output_interval) is not None:
        return []
    return [f"snapshot_interval={interval!r}: must be 0 (no snapshots) or a whole multiple of "
            f"output_interval={output_interval!r} s (snapshots are taken at sample times)"]


def _check_parameter(name: str, value: Any) -> list[str]:
    spec = PARAMETERS[name]
    number = spec.kind in (int, float)
    if spec.kind is bool:
        return [] if isinstance(value, bool) else [f"{name}={value!r}: expected true or false ({spec.doc})"]
    if isinstance(value, bool) or (number and not isinstance(value, (int, float))) or \
            (not number and not isinstance(value, spec.kind)) or (spec.kind is int and isinstance(value, float)):
        return [f"{name}={value!r}: expected {spec.kind.__name__} ({spec.doc})"]
    if spec.choices is not None and value not in spec.choices:
        return [f"{name}={value!r}: allowed values are {list(spec.choices)}"]
    if number and not math.isfinite(value):
        return [f"{name}={value!r}: must be finite"]
    if spec.minimum is not None and value < spec.minimum:
        return [f"{name}={value!r}: must be >= {spec.minimum}"]
    if spec.above is not None and value <= spec.above:
        return [f"{name}={value!r}: must be > {spec.above}"]
    if spec.maximum is not None and value > spec.maximum:
        return [f"{name}={value!r}: must be <= {spec.maximum}"]
    return []


def _vec(value: Any, n: int) -> bool:
    return isinstance(value, list) and len(value) == n and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)


def _check_geometry(case: dict[str, Any]) -> list[str]:
    structural = structure_problems(case)   # section types, unknown keys, names (solver/validate.py)
    if structural:
        return structural
    problems: list[str] = []
    tank = case.get("tank")
    if not isinstance(tank, dict) or not all(
            isinstance(tank.get(k), (int, float)) and tank.get(k) > 0 for k in ("length", "width", "height")):
        return [f"tank={tank!r}: needs positive length, width and height [m]"]
    extent = (tank["length"], tank["width"], tank["height"])
    if not isinstance(case["fluid"], list) or not case["fluid"]:
        problems.append("fluid: needs at least one block {name, min: [x,y,z], max: [x,y,z]}")
    else:
        for i, block in enumerate(case["fluid"]):
            problems += _check_box(f"fluid.{i}", block, extent)
    for i, wall in enumerate(case["walls"] or []):
        problems += _check_box(f"walls.{i}", wall, extent)
    if case["gate"] is not None:
        problems += _check_box("gate", case["gate"], extent)
        for key in ("acceleration", "lift"):
            if not isinstance(case["gate"].get(key), (int, float)) or case["gate"][key] <= 0:
                problems.append(f"gate.{key}={case['gate'].get(key)!r}: must be a positive number")
    for i, ob in enumerate(case["obstacles"] or []):
        if not (_vec(ob.get("center"), 2) and _vec(ob.get("size"), 2) and
                isinstance(ob.get("height"), (int, float)) and isinstance(ob.get("angle_deg", 0.0), (int, float))):
            problems.append(f"obstacles.{i}: needs center [x, y], size [lx, ly], height and angle_deg")
    for i, g in enumerate(case["gauges"] or []):
        if not (isinstance(g.get("x"), (int, float)) and isinstance(g.get("y"), (int, float))):
            problems.append(f"gauges.{i}: needs name, x and y [m]")
        elif not (0 < g["x"] < extent[0] and 0 < g["y"] < extent[1]):
            problems.append(f"gauges.{i} ({g.get('name')}): ({g['x']}, {g['y']}) lies outside the tank "
                            f"[0, {extent[0]}] x [0, {extent[1]}]")
    problems += _check_surface_bc(case)
    names = {ob.get("name") for ob in case["obstacles"] or []} | {w.get("name") for w in case["walls"] or []}
    for i, p in enumerate(case["probes"] or []):
        if "obstacle" in p:
            if p["obstacle"] not in names or p.get("face") not in FACES:
                problems.append(f"probes.{i}: obstacle must name an obstacle {sorted(n for n in names if n)} and "
                                f"face be one of {list(FACES)}")
        elif not all(isinstance(p.get(k), (int, float)) for k in ("x", "y", "z")):
            problems.append(f"probes.{i}: needs name and x, y, z [m] (or obstacle and face)")
    problems += _check_bodies(case["bodies"] or [], names)
    if not problems:   # placement, overlaps, the gate (solver/validate.py)
        problems += layout_problems(case)
    return problems


def _check_bodies(bodies: list[str], names: set) -> list[str]:
    """Each body names an obstacle, a wall or a tank face (tank.<face>)."""
    faces = {TANK_BODY_PREFIX + f for f in TANK_FACES}
    return [f"bodies: {name!r} is not an obstacle, a wall or a tank face; known: "
            f"{sorted(n for n in names if n) + sorted(faces)}" for name in bodies if name not in names | faces]


def _check_surface_bc(case: dict[str, Any]) -> list[str]:
    """Per-surface boundary-treatment overrides: tank.bc per face, bc/thicken on solids."""
    problems = []
    tank_bc = case["tank"].get("bc") or {}
    if not isinstance(tank_bc, dict):
        return [f"tank.bc={tank_bc!r}: must map tank faces {list(TANK_FACES)} to 'dbc' or 'mdbc'"]
    for face, value in tank_bc.items():
        if face not in TANK_FACES or value not in ("dbc", "mdbc"):
            problems.append(f"tank.bc.{face}={value!r}: faces are {list(TANK_FACES)}, values 'dbc' or 'mdbc'")
    solids = [(f"walls.{i}", w) for i, w in enumerate(case["walls"] or [])]
    solids += [(f"obstacles.{i}", o) for i, o in enumerate(case["obstacles"] or [])]
    if case["gate"] is not None:
        solids.append(("gate", case["gate"]))
    for key, solid in solids:
        if solid.get("bc") not in (None, "dbc", "mdbc"):
            problems.append(f"{key}.bc={solid['bc']!r}: allowed values are 'dbc' and 'mdbc'")
        if not isinstance(solid.get("thicken", False), bool):
            problems.append(f"{key}.thicken={solid['thicken']!r}: must be true or false")
    return problems


def _check_box(key: str, box: Any, extent: tuple[float, float, float]) -> list[str]:
    if not isinstance(box, dict) or not (_vec(box.get("min"), 3) and _vec(box.get("max"), 3)):
        return [f"{key}: needs min: [x, y, z] and max: [x, y, z] in m"]
    lo, hi = box["min"], box["max"]
    if any(a >= b for a, b in zip(lo, hi)):
        return [f"{key}: min {lo} must be below max {hi} on every axis"]
    if any(a < -1e-12 or b > e + 1e-12 for a, b, e in zip(lo, hi, extent)):
        return [f"{key}: box {lo}..{hi} does not fit in the tank [0, 0, 0]..{list(extent)}"]
    return []
