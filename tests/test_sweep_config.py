"""The sweep library on its own (workflow/scripts/sweep.py, presets.py, resources.py), no Snakemake.

Labels and --set text, the grid with its excludes, the preset overlay, the cost model, and the
water that each resolution of the shipped Capasso presets builds; the tests that run the
snakemake command are in tests/test_workflow.py.
"""

import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
import resources  # noqa: E402  (workflow/scripts/resources.py)
import sweep  # noqa: E402  (workflow/scripts/sweep.py)
from stub_case import STUB_CASE  # noqa: E402  (tests/stub_case.py)

from solver.case import load_case  # noqa: E402
from solver.defaults import default_values  # noqa: E402
from solver.derived import derive  # noqa: E402
from solver.geometry import fluid_points, model_solids, nominal_fluid_mass  # noqa: E402
from solver.validate import SECTION_KEYS  # noqa: E402


def test_format_label_is_short_and_stable():
    assert sweep.format_label(1.2) == "1.2"
    assert sweep.format_label(2) == sweep.format_label(2.0) == "2"
    assert sweep.format_label(1.25) == "1.25"
    assert sweep.format_label(0.047) == "0.047"
    assert sweep.format_label(2 / 3**0.5) == "1.1547005383792517"
    assert sweep.format_label(True) == "true"
    assert sweep.format_label("dbc_all") == "dbc_all"


def test_format_cli_round_trips_through_yaml():
    for value, like in [(0.01 / 3, 0.005), (1.2, 1.0), (3, 1), (0, 0.01), ("mdbc", "dbc")]:
        text = sweep.format_cli(value, like)
        parsed = yaml.safe_load(text)
        assert parsed == value
        assert type(parsed) is type(like)  # int given for a float key is sent as a float
    assert yaml.safe_load(sweep.format_cli("on", "x")) == "on"  # YAML 1.1 boolean word quoted


def _cfg(**kw):
    cfg = {"case": "capasso2021", "cases_dir": "cases", "s": 0.01, "preset": "default",
           "presets": {"default": {}}, "axes": {}, "exclude": [], "fixed": {}}
    cfg.update(kw)
    return cfg


def test_grid_exclude_and_dp_from_n_p(tmp_path):
    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "capasso2021.yaml").write_text(yaml.safe_dump(STUB_CASE))
    cfg = _cfg(axes={"n_p": [2, 3, 4], "kappa": [1.0, 1.2], "bc": ["dbc", "mdbc"]},
               exclude=[{"n_p": 2, "bc": "mdbc"}])
    sw = sweep.resolve(cfg, str(tmp_path))
    assert len(sw.points) == 12 - 2
    assert "bc~mdbc/kappa~1.2/n_p~2" in sw.excluded
    point = sw.point("bc~dbc/kappa~1.2/n_p~3")
    assert float(dict(point.sets)["dp"]) == pytest.approx(0.01 / 3, rel=1e-14)
    assert dict(sw.point("bc~dbc/kappa~1/n_p~4").sets)["dp"] == "0.0025"
    assert "--set kappa=1.2" in point.set_args


def test_axis_order_does_not_change_labels(tmp_path):
    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "capasso2021.yaml").write_text(yaml.safe_dump(STUB_CASE))
    a = sweep.resolve(_cfg(axes={"n_p": [1, 2], "kappa": [1.0, 1.2], "alpha": [0.01, 0.02]}),
                      str(tmp_path))
    b = sweep.resolve(_cfg(axes={"alpha": [0.01, 0.02], "kappa": [1.0, 1.2], "n_p": [1, 2]}),
                      str(tmp_path))
    assert a.labels == b.labels
    assert [p.set_args for p in a.points] == [p.set_args for p in b.points]


def test_estimates_grow_with_resolution(tmp_path):
    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "capasso2021.yaml").write_text(yaml.safe_dump(STUB_CASE))
    cfg = yaml.safe_load((ROOT / "config" / "sweep.yaml").read_text())
    cfg["cases_dir"] = "cases"
    cfg["preset"] = "paper"
    sw = sweep.resolve(cfg, str(tmp_path))
    est = sweep.apply_preset(cfg)["estimates"]
    coarse = resources.estimate(sw.point("bc~dbc/kappa~1/n_p~2"), est, threads=16)
    fine = resources.estimate(sw.point("bc~dbc/kappa~1/n_p~4"), est, threads=16)
    assert fine["particles"] > coarse["particles"] and fine["mem_mb"] > coarse["mem_mb"]
    assert fine["runtime_min"] >= coarse["runtime_min"] >= est["runtime_min"]
    retry = resources.estimate(sw.point("bc~dbc/kappa~1/n_p~2"), est, threads=16, attempt=2)
    assert retry["mem_mb"] > coarse["mem_mb"]


def test_cost_factors_scale_the_runtime_of_matching_points_only(tmp_path):
    """A cost factor of 3 for mDBC triples the run time above the start-up allowance of the mDBC
    points (within the minute of rounding) and leaves DBC alone; an entry that names an axis the
    grid lacks matches nothing."""
    (tmp_path / "cases").mkdir()
    (tmp_path / "cases" / "capasso2021.yaml").write_text(yaml.safe_dump(STUB_CASE))
    cfg = yaml.safe_load((ROOT / "config" / "sweep.yaml").read_text())
    cfg["cases_dir"], cfg["preset"] = "cases", "paper"
    sw = sweep.resolve(cfg, str(tmp_path))
    est = dict(sweep.apply_preset(cfg)["estimates"], runtime_max=10**9)
    scaled = dict(est, cost_factors=[{"match": {"bc": "mdbc"}, "factor": 3.0},
                                     {"match": {"mdbc_slip": "noslip"}, "factor": 10.0}])
    start = est["startup_min"]
    for label, factor in (("bc~mdbc/kappa~1/n_p~3", 3.0), ("bc~dbc/kappa~1/n_p~3", 1.0)):
        plain = resources.estimate(sw.point(label), est, threads=16)["runtime_min"]
        more = resources.estimate(sw.point(label), scaled, threads=16)["runtime_min"]
        assert more - start == pytest.approx(factor * (plain - start), abs=factor + 1), label


def test_overlay_equal_to_the_shipped_top_level_leaves_the_preset():
    shipped = yaml.safe_load((ROOT / "config" / "sweep.yaml").read_text())
    config = yaml.safe_load((ROOT / "config" / "sweep.yaml").read_text())
    config["preset"] = "paper"
    overlay = {"axes": dict(shipped["axes"], cfl=[0.1]), "exclude": [], "preset": "paper"}
    assert sweep.overlay_grid_onto_preset(config, overlay, shipped) == ["axes.cfl"]
    assert config["presets"]["paper"]["axes"] == {**shipped["presets"]["paper"]["axes"],
                                                  "cfl": [0.1]}
    assert config["presets"]["paper"]["exclude"] == shipped["presets"]["paper"]["exclude"]


def test_overlay_analysis_key_wins_over_the_presets():
    """The default preset sets analysis.reference; an overlay's own value must not be dropped,
    and an overlay equal to the shipped top level leaves the preset's value."""
    shipped = yaml.safe_load((ROOT / "config" / "sweep.yaml").read_text())
    config = yaml.safe_load((ROOT / "config" / "sweep.yaml").read_text())
    overlay = {"analysis": {"reference": {"bc": "dbc"}, "window": shipped["analysis"]["window"]}}
    assert sweep.overlay_analysis_onto_preset(config, overlay, shipped) == ["analysis.reference"]
    assert sweep.apply_preset(config)["analysis"]["reference"] == {"bc": "dbc"}
    untouched = yaml.safe_load((ROOT / "config" / "sweep.yaml").read_text())
    assert sweep.overlay_analysis_onto_preset(untouched, {"analysis": shipped["analysis"]},
                                              shipped) == []
    assert (sweep.apply_preset(untouched)["analysis"]["reference"]
            == shipped["presets"]["default"]["analysis"]["reference"])


def test_preset_axis_wins_over_inherited_fixed_key():
    cfg = _cfg(fixed={"bc": "dbc_all", "t_end": 1.0},
               presets={"default": {}, "p": {"axes": {"bc": ["dbc", "mdbc"]}, "fixed": {"t_end": 6.0}}},
               preset="p")
    eff = sweep.apply_preset(cfg)
    assert eff["axes"] == {"bc": ["dbc", "mdbc"]} and eff["fixed"] == {"t_end": 6.0}
    # a preset that sets the key itself keeps it (and the conflict is reported by resolve)
    cfg["presets"]["p"]["fixed"]["bc"] = "dbc"
    assert sweep.apply_preset(cfg)["fixed"]["bc"] == "dbc"
    # without the preset axis the inherited fixed key stays
    assert sweep.apply_preset(_cfg(fixed={"bc": "dbc_all"}))["fixed"] == {"bc": "dbc_all"}


@pytest.mark.parametrize("preset", ["default", "paper"])
def test_every_shipped_capasso_resolution_builds_the_nominal_water(preset):
    """On the dp lattice a reservoir extent that is not a whole number of dp loses or gains up to
    dp/2 per face (docs/case-geometry.md): n_p = 0.5 (dp 20 mm) built 0.24 x 0.5 x 0.14 m of the
    0.25 x 0.5 x 0.15 m reservoir, 10 % of the water short. Every resolution a shipped Capasso
    preset runs must hold the nominal mass, so that its rows compare like with like."""
    config = yaml.safe_load((ROOT / "config" / "sweep.yaml").read_text())
    config["preset"] = preset
    sw = sweep.resolve(config, str(ROOT), default_values(), SECTION_KEYS)
    geometry = {}     # the --set list without the keys that leave the geometry alone
    for point in sw.points:
        sets = [f"{k}={v}" for k, v in point.sets if k == "dp" or k.endswith("thicken")]
        geometry[tuple(sets)] = point.label
    assert len({s for sets in geometry for s in sets if s.startswith("dp=")}) == 3
    for sets, label in geometry.items():
        case = load_case(sw.case_file, list(sets))
        built = len(fluid_points(case, model_solids(case))) * derive(case).mass
        assert built == pytest.approx(nominal_fluid_mass(case), rel=1e-3), label
