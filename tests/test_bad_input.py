"""Bad input stops the run before any work, with one message per problem naming the file, the key
and what is allowed, exit code 2 and no output (solver/case.py, solver/validate.py); bad sweep
configs stop ``snakemake -n`` with a message naming the key (workflow/schemas, workflow/scripts/sweep.py).

The solver CLI runs in-process (``solver.cli.main``): validation comes before any particle is built.
"""
import copy
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from solver.cli import main

ROOT = Path(__file__).resolve().parents[1]
HYDRO = ROOT / "config" / "cases" / "hydrostatic.yaml"
CAPASSO = ROOT / "config" / "cases" / "capasso2021.yaml"


def hydro_with(edit):
    case = yaml.safe_load(HYDRO.read_text())
    edit(case)
    return case


def capasso_with(edit):
    case = yaml.safe_load(CAPASSO.read_text())
    edit(case)
    return case


def _set(path, value):
    def edit(case):
        node = case
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return edit


def _two_fluid_blocks(case):
    case["fluid"].append({"name": "more", "min": [0.0, 0.0, 0.05], "max": [0.05, 0.1, 0.12]})


def _twin_gauges(case):
    case["gauges"].append({"name": "G1", "x": 0.02, "y": 0.02})


# (id, case source: file path or an edited case dict, --set overrides, words the message must hold)
BAD = [
    ("type-float", HYDRO, ["dp=abc"], ["--set dp=", "expected a value of type float, got str"]),
    ("negative-dp", HYDRO, ["dp=-0.01"], ["dp=-0.01: must be > 0"]),
    ("kappa-zero", HYDRO, ["kappa=0"], ["kappa=0.0: must be > 0"]),
    ("unknown-bc", HYDRO, ["bc=mirror"], ["bc='mirror': allowed values are ['dbc_all', 'dbc', 'mdbc']"]),
    ("unknown-diffusion", HYDRO, ["diffusion=fast"], ["diffusion='fast': allowed values are"]),
    ("cfl-above-1", HYDRO, ["cfl=1.5"], ["cfl=1.5: must be <= 1.0"]),
    ("threads-float", HYDRO, ["threads=1.5"], ["threads=1.5: expected int"]),
    ("bool-for-number", HYDRO, ["alpha=true"], ["--set alpha=True: expected a value of type float, got bool"]),
    ("interval-above-t_end", HYDRO, ["output_interval=2.0"], ["output_interval=2.0 must not exceed t_end=1.0"]),
    ("rho0-outside-range", HYDRO, ["rho_min=1100.0"], ["rho0=1000.0: must lie inside rho_min..rho_max"]),
    ("excluded-fraction-above-1", HYDRO, ["max_excluded_fraction=1.5"], ["max_excluded_fraction=1.5: must be <= 1.0"]),
    ("negative-dt_min", HYDRO, ["dt_min=-1e-6"], ["dt_min=-1e-06: must be >= 0.0"]),
    ("negative-checkpoint-interval", HYDRO, ["checkpoint_interval=-0.1"], ["checkpoint_interval=-0.1: must be >= 0.0"]),
    ("unknown-top-key", hydro_with(_set(["viscosity_model"], "laminar")), [],
     ["unknown key(s) ['viscosity_model']", "allowed keys are"]),
    ("unknown-key-in-tank", hydro_with(_set(["tank", "depth"], 1.0)), [],
     ["tank.depth: unknown key; allowed keys here are ['length', 'width', 'height', 'lid'"]),
    ("unknown-key-in-probe", hydro_with(_set(["probes", 0, "colour"], "red")), [],
     ["probes.0.colour: unknown key; allowed keys here are"]),
    ("lid-not-bool", HYDRO, ["tank.lid=1"], ["--set tank.lid=1: expected a value of type bool"]),
    ("fluid-not-a-list", hydro_with(_set(["fluid"], {"min": [0, 0, 0], "max": [0.1, 0.1, 0.1]})), [],
     ["fluid: must be a list of mappings"]),
    ("fluid-partly-outside", HYDRO, ["fluid.0.max=[0.2, 0.1, 0.1]"], ["fluid.0: box", "does not fit in the tank"]),
    ("fluid-thinner-than-dp", HYDRO, ["fluid.0.max=[0.1, 0.1, 0.005]"], ["fluid.0: thinner than dp = 0.01 m along z"]),
    ("fluid-blocks-overlap", hydro_with(_two_fluid_blocks), [], ["fluid.1: overlaps fluid.0 by"]),
    ("gauge-outside-tank", HYDRO, ["gauges.0.x=5.0"], ["gauges.0 (G1): (5.0, 0.05) lies outside the tank"]),
    ("gauge-without-name", hydro_with(lambda c: c["gauges"][0].pop("name")), [], ["gauges.0: needs a name"]),
    ("duplicate-gauge-names", hydro_with(_twin_gauges), [], ["gauges.1.name='G1': the same name as gauges.0"]),
    ("probe-outside-tank", HYDRO, ["probes.0.z=0.5"], ["probes.0 (bottom): (0.05, 0.05, 0.5) lies outside the tank"]),
    ("unknown-body", HYDRO, ["bodies=[hull]"], ["bodies: 'hull' is not an obstacle, a wall or a tank face"]),
    ("obstacle-overlaps-reservoir-wall", CAPASSO, ["obstacles.0.center=[0.3, 0.25]"],
     ["obstacles.0: obstacle 'obstacle' overlaps wall 'wall_left' (walls.1)", "solids may touch but not overlap"]),
    ("obstacle-outside-tank", CAPASSO, ["obstacles.0.center=[0.97, 0.25]"],
     ["obstacles.0: the obstacle", "does not fit in the tank [0, 1] x [0, 0.5] x [0, 0.35]"]),
    ("obstacle-in-the-fluid", CAPASSO, ["obstacles.0.center=[0.1, 0.25]"],
     ["fluid.0: fluid block 'reservoir' overlaps obstacle 'obstacle' (obstacles.0)"]),
    ("fluid-into-the-wall", CAPASSO, ["fluid.0.max=[0.3, 0.5, 0.15]"],
     ["fluid.0: fluid block 'reservoir' overlaps wall 'wall_right' (walls.0)", "overlaps gate 'gate' (gate)"]),
    ("gate-not-part-of-a-wall", CAPASSO, ["gate.min=[0.25, 0.21, 0.0]"],
     ["gate: not part of a wall: its side(s) at y = 0.21 touch neither a wall nor the tank side"]),
    ("gate-off-the-floor", CAPASSO, ["gate.min=[0.25, 0.2, 0.05]"], ["gate.min=[0.25, 0.2, 0.05]: the gate must stand on the floor"]),
    ("gate-overlaps-wall", CAPASSO, ["gate.min=[0.25, 0.15, 0.0]"], ["gate: gate 'gate' overlaps wall 'wall_right' (walls.0)"]),
    ("gauge-inside-obstacle", CAPASSO, ["gauges.2.y=0.25"], ["gauges.2 (P3): (0.595, 0.25) lies inside obstacle 'obstacle'"]),
    ("probe-above-obstacle", CAPASSO, ["obstacles.0.height=0.02"], ["probes.0.z=0.03: must lie on the face, 0 < z < 0.02 m"]),
    ("unknown-key-in-obstacle", capasso_with(_set(["obstacles", 0, "colour"], "red")), [],
     ["obstacles.0.colour: unknown key; allowed keys here are ['name', 'center', 'size', 'height', 'angle_deg'"]),
    ("unknown-probe-face", CAPASSO, ["probes.0.face=top"], ["probes.0: obstacle must name an obstacle", "face be one of"]),
]


def _source(tmp_path, src):
    if isinstance(src, Path):
        return src
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(copy.deepcopy(src), sort_keys=False))
    return path


@pytest.mark.parametrize("src, sets, words", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_is_named_and_leaves_no_output(tmp_path, capsys, src, sets, words):
    case_file = _source(tmp_path, src)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    args = ["run", str(case_file), "--out", str(out_dir / "run.nc")]
    # safety first (the test's own overrides come after and win): should validation let a case
    # through, the run stops at its first step (exit 3) instead of running a full dam break
    safety = ["dt_min=1.0"] + (["dp=0.02"] if src is CAPASSO else [])
    for item in safety + sets:
        args += ["--set", item]
    assert main(args) == 2
    err = capsys.readouterr().err
    for word in words:
        assert word in err, (word, err)
    if "invalid case" in err:         # each problem line names the file
        lines = [line for line in err.splitlines() if line.startswith("  - ")]
        assert lines and all(line.startswith(f"  - {case_file}: ") for line in lines), err
    assert list(out_dir.iterdir()) == [], "bad input must leave nothing behind"


def test_the_table_is_large_and_each_message_is_its_own():
    assert len(BAD) >= 15
    assert len({tuple(b[3]) for b in BAD}) == len(BAD)


def test_every_problem_gets_its_own_line(tmp_path, capsys):
    args = ["run", str(HYDRO), "--out", str(tmp_path / "run.nc"), "--set", "dp=-0.01", "--set", "cfl=2.0",
            "--set", "gauges.0.y=-1.0"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "invalid case, 3 problem(s)" in err
    lines = [line for line in err.splitlines() if line.startswith("  - ")]
    assert len(lines) == 3
    assert any("dp=-0.01" in x for x in lines) and any("cfl=2.0" in x for x in lines)
    assert any("gauges.0" in x for x in lines)
    assert list(tmp_path.iterdir()) == []


def test_bad_cli_option_is_refused(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["run", str(HYDRO), "--out", str(tmp_path / "run.nc"), "--checkpoint-every", "-5"])
    assert info.value.code == 2
    assert "--checkpoint-every: must be a finite number >= 0" in capsys.readouterr().err


def test_exponent_without_dot_is_a_number(tmp_path, capsys):
    """YAML 1.1 reads 1e-9 as a string; an override means the number."""
    from solver.case import parse_override
    assert parse_override("dt_min=1e-9") == (["dt_min"], 1e-9)
    assert parse_override("bc=dbc_all") == (["bc"], "dbc_all")


# ----------------------------------------------------------------------------- sweep configs


def snakemake_dry(tmp_path, overlay):
    path = tmp_path / "overlay.yaml"
    path.write_text(yaml.safe_dump(overlay, sort_keys=False))
    env = dict(os.environ, PATH=os.path.dirname(sys.executable) + os.pathsep + os.environ.get("PATH", ""))
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path), "-n",
           "--configfile", str(path)]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    return proc.returncode, proc.stdout + proc.stderr


@pytest.mark.parametrize("overlay, words", [
    ({"axes": {"kappa": []}}, ["axes.kappa", "should be non-empty"]),
    ({"axes": {"n_p": [0.5, -1]}}, ["axes.n_p: must be positive numbers, got -1"]),
    ({"axes": {"kappa": [1.0, 1.0]}}, ["axes.kappa", "non-unique"]),
    ({"axes": {"kappa": [1.0, -1.2], "n_p": [0.5], "bc": None}, "exclude": []},   # check_case_values is on by default
     ["grid point kappa~-1.2/n_p~0.5", "kappa=-1.2: must be > 0.0", "1 of 2 grid points"]),
    ({"analysis": {"pressure_mean": -0.01}}, ["analysis.pressure_mean: -0.01 is less than the minimum of 0"]),
], ids=["empty-axis", "negative-n_p", "duplicate-values", "value-rejected-by-solver", "negative-pressure-mean"])
def test_bad_sweep_config_stops_the_dry_run(tmp_path, overlay, words):
    code, text = snakemake_dry(tmp_path, overlay)
    assert code != 0, text
    for word in words:
        assert word in text, (word, text[-3000:])
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize("key, bad, allowed", [
    ("visc_cbar", "mean", "['c0', 'local']"),
    ("continuity", "dsph2", "['dsph', 'monaghan']"),
    ("diffusion", "fourtakas2", "['fourtakas', 'fourtakas_partial', 'molteni', 'none']"),
    ("ddt_hydrostatic", "quadratic", "['exact', 'linear']"),
    ("dt_rule", "c0", "['dsph', 'local']"),
    ("probe_sampling", "mean", "['instant', 'interval_mean']"),
])
def test_parity_option_errors_name_the_key_the_value_and_the_choices(key, bad, allowed):
    from solver.case import CaseError, load_case
    with pytest.raises(CaseError, match=re.escape(f"{key}='{bad}': allowed values are {allowed}")):
        load_case(HYDRO, [f"{key}={bad}"])
