"""Probes sit on the modelled (lattice) face, not the nominal one (solver/sensors.py).

The expected positions are worked out here from the lattice rule alone (a face moves to the
nearest plane k dp of the solid's own lattice), not from the code under test.
"""
import math

import numpy as np
import pytest

from solver.case import load_case
from solver.lattice import model_solids
from solver.sensors import place_sensors

SPHERIC = "config/cases/spheric_test2.yaml"
CAPASSO = "config/cases/capasso2021.yaml"


def _nearest_plane(coord, dp):
    return round(coord / dp) * dp


def test_spheric_box_probes_move_onto_the_lattice_faces():
    dp, h = 0.047, 0.094
    case = load_case(SPHERIC, [f"dp={dp}"])
    s = place_sensors(case, h, model_solids(case))
    names = s.probe_names
    front = [names.index(p) for p in ("P1", "P2", "P3", "P4")]
    top = [names.index(p) for p in ("P5", "P6", "P7", "P8")]
    x_front = _nearest_plane(0.744 + 0.161 / 2, dp)        # 18 dp = 0.846 m, nominal 0.8245 m
    z_top = _nearest_plane(0.161, dp)                      # 3 dp = 0.141 m, nominal 0.161 m
    assert s.probe_face[front, 0] == pytest.approx(x_front, abs=1e-12)
    assert s.probe_face_shift[front] == pytest.approx(x_front - 0.8245, abs=1e-12)
    assert s.probe_pos[front, 0] == pytest.approx(x_front + h, abs=1e-12)
    assert s.probe_face[front, 2] == pytest.approx([0.021, 0.061, 0.101, 0.141])   # along the face: unchanged
    assert s.probe_face[top, 2] == pytest.approx(z_top, abs=1e-12)
    assert s.probe_face_shift[top] == pytest.approx(z_top - 0.161, abs=1e-12)
    assert s.probe_pos[top, 2] == pytest.approx(z_top + h, abs=1e-12)
    assert s.probe_face[top, 0] == pytest.approx([0.8035, 0.7635, 0.7235, 0.6835])


def test_without_solids_the_probes_stay_on_the_nominal_faces():
    case = load_case(SPHERIC, ["dp=0.047"])
    s = place_sensors(case, 0.094)
    assert np.all(s.probe_face_shift == 0.0)
    assert s.probe_face[0, 0] == pytest.approx(0.8245)


def test_rotated_obstacle_probes_follow_its_own_lattice():
    dp = 0.01 / 0.6                               # the default sweep's finest resolution
    case = load_case(CAPASSO, [f"dp={dp}"])
    s = place_sensors(case, 0.05, model_solids(case))
    centre = np.array([0.595, 0.25])
    a = math.radians(-28.0724)
    ex, ey = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])   # obstacle axes
    # in the obstacle's frame each face moves to the nearest plane k dp of the frame's lattice
    half_x = {"-x": 0.595 - _nearest_plane(0.595 - 0.075, dp), "+x": _nearest_plane(0.595 + 0.075, dp) - 0.595}
    half_y = {"-y": 0.25 - _nearest_plane(0.25 - 0.04, dp), "+y": _nearest_plane(0.25 + 0.04, dp) - 0.25}
    for name, face in (("A", "-x"), ("B", "-y"), ("C", "+x"), ("D", "+y")):
        k = s.probe_names.index(name)
        rel = s.probe_face[k, :2] - centre
        if face in half_x:
            assert abs(rel @ ex) == pytest.approx(half_x[face], abs=1e-12)
            assert rel @ ey == pytest.approx(0.0, abs=1e-12)
            assert abs(s.probe_face_shift[k]) == pytest.approx(abs(half_x[face] - 0.075), abs=1e-12)
        else:
            assert abs(rel @ ey) == pytest.approx(half_y[face], abs=1e-12)
            assert rel @ ex == pytest.approx(0.0, abs=1e-12)
        assert s.probe_face[k, 2] == pytest.approx(0.03)
    assert np.any(np.abs(s.probe_face_shift) > 1e-3)      # the case is one where the faces do move


def test_a_probe_off_every_face_is_not_moved():
    case = load_case(SPHERIC, ["dp=0.047"])
    case["probes"] = [{"name": "free", "x": 1.5, "y": 0.5, "z": 0.2, "normal": [1, 0, 0]}]
    s = place_sensors(case, 0.094, model_solids(case))
    assert s.probe_face[0] == pytest.approx([1.5, 0.5, 0.2])
    assert s.probe_face_shift[0] == 0.0
