"""Presets of config/sweep.yaml: the effective sweep is the top level overlaid by one preset."""

from __future__ import annotations

import copy

from sweep_values import RESOLUTION_AXIS, SweepConfigError, flatten

#: keys a preset replaces wholesale (the grid of a preset is its own); every other
#: mapping-valued key of a preset is merged recursively into the top-level one.
REPLACED_BY_PRESET = ("axes", "exclude")


def deep_merge(base: dict, overlay: dict) -> dict:
    """Recursive dict update (overlay wins) returning a new dict."""
    out = copy.deepcopy(base)
    for key, val in overlay.items():
        if isinstance(val, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], val)
        else:
            out[key] = copy.deepcopy(val)
    return out


def apply_preset(config: dict) -> dict:
    """Return the effective sweep: the top-level keys overlaid by ``presets[preset]``.

    A preset replaces ``axes`` and ``exclude`` wholesale (a preset defines its own grid) and
    merges every other mapping (``fixed``, ``estimates``, ...) key by key.
    """
    name = config.get("preset", "default")
    presets = config.get("presets") or {}
    if name not in presets:
        known = ", ".join(sorted(presets)) or "(none)"
        raise SweepConfigError(f"preset: unknown preset {name!r}; known presets: {known}")
    overlay = presets[name] or {}
    base = {k: v for k, v in config.items() if k not in ("presets",)}
    replaced = {k: copy.deepcopy(overlay[k]) for k in REPLACED_BY_PRESET if k in overlay}
    merged = deep_merge(base, {k: v for k, v in overlay.items() if k not in REPLACED_BY_PRESET})
    merged.update(replaced)
    merged["preset"] = name
    # an axis of the preset wins over a fixed key inherited from the top level (e.g. a top-level
    # `fixed: {bc: dbc_all}` and a preset sweeping `bc`); n_p and dp count as one key
    preset_axes = set((overlay.get("axes") or {}) if isinstance(overlay.get("axes"), dict) else ())
    if preset_axes & {RESOLUTION_AXIS, "dp"}:
        preset_axes |= {RESOLUTION_AXIS, "dp"}
    inherited = flatten(base.get("fixed") or {}) if isinstance(base.get("fixed"), dict) else {}
    own = flatten(overlay.get("fixed") or {}) if isinstance(overlay.get("fixed"), dict) else {}
    drop = {k for k in inherited if k in preset_axes and k not in own}
    if drop and isinstance(merged.get("fixed"), dict):
        merged["fixed"] = {k: v for k, v in flatten(merged["fixed"]).items() if k not in drop}
    return merged


def overlay_grid_onto_preset(config: dict, overlay: dict, shipped: dict) -> list[str]:
    """Apply an overlay's top-level ``axes``/``exclude`` to the selected preset's grid, in place.

    ``overlay``: what ``--configfile``/``--config`` added (Snakemake's merged overwrite config);
    ``shipped``: config/sweep.yaml as shipped. Snakemake merges an overlay's top-level ``axes``
    into the *default* sweep, which a preset that has its own grid replaces wholesale, so
    ``--configfile cfl.yaml --config preset=paper`` used to drop the overlay's axes silently.
    Here every overlay axis whose values differ from the shipped top level is set in (or, with
    ``null``, removed from) ``presets[preset].axes``, and overlay exclude entries not in the
    shipped file are added to ``presets[preset].exclude``. Returns what was applied, e.g.
    ``["axes.cfl", "exclude[0]"]`` (empty when the preset has no grid of its own).
    """
    name = config.get("preset", "default")
    preset = (config.get("presets") or {}).get(name) or {}
    applied = []
    axes = _changed(overlay.get("axes"), shipped.get("axes"))
    if axes and isinstance(preset.get("axes"), dict):
        preset["axes"] = {**preset["axes"], **axes}
        applied += [f"axes.{k}" for k in sorted(axes)]
    extra = [e for e in _as_list(overlay.get("exclude")) if e not in _as_list(shipped.get("exclude"))]
    if extra and "exclude" in preset:
        first = len(_as_list(preset["exclude"]))
        preset["exclude"] = _as_list(preset["exclude"]) + extra
        applied += [f"exclude[{first + i}]" for i in range(len(extra))]
    return applied


def overlay_analysis_onto_preset(config: dict, overlay: dict, shipped: dict) -> list[str]:
    """Apply an overlay's top-level ``analysis`` keys over the selected preset's, in place.

    A preset's mapping wins over the top level when the effective sweep is built, so without
    this ``--config 'analysis={reference: null}'`` would be dropped for a preset that sets
    ``analysis.reference`` itself. Keys whose overlay value equals the shipped top level's count
    as the default sweep's and leave the preset alone. Returns what was applied, e.g.
    ``["analysis.reference"]``.
    """
    name = config.get("preset", "default")
    preset = (config.get("presets") or {}).get(name)
    if not isinstance(preset, dict):
        return []
    changed = _changed(overlay.get("analysis"), shipped.get("analysis"))
    if changed:
        preset["analysis"] = {**(preset.get("analysis") or {}), **copy.deepcopy(changed)}
    return [f"analysis.{k}" for k in sorted(changed)]


def _changed(overlay_map, shipped_map) -> dict:
    """The overlay's entries that the shipped top level does not have with the same value."""
    if not isinstance(overlay_map, dict):
        return {}
    shipped_map = shipped_map if isinstance(shipped_map, dict) else {}
    return {k: v for k, v in overlay_map.items() if k not in shipped_map or shipped_map[k] != v}


def _as_list(value) -> list:
    return list(value) if isinstance(value, list) else []
