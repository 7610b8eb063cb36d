"""The time loop: particles, cell lists, the symplectic step, sampling and progress."""
from __future__ import annotations

import math
import sys
import time
from typing import Any, Callable

import numba
import numpy as np

from . import cells, eos, guards, integrator, measure
from .case import Derived, derive
from .defaults import ETA2_FACTOR, PROBE_MIN_SHEPARD
from .geometry import build_particles
from .interaction import boundary_rates, count_pairs, fluid_rates
from .boundary import MDBC
from .kernel import alpha_d
from .mdbc import DET_MIN, mdbc_density, mdbc_work
from .output import build_dataset, run_attributes
from .sensors import place_sensors


class SimulationError(guards.PhysicsError):
    """The run cannot go on (non-finite time step, every particle lost, ...)."""


class Simulation:
    """One WCSPH run of a validated case; ``run()`` returns the measurement Dataset."""

    def __init__(self, case: dict[str, Any], progress: bool = False, progress_every: float = 10.0):
        self.case = case
        self.d: Derived = derive(case)
        self.progress = progress
        self.progress_every = progress_every
        if case["threads"]:
            numba.set_num_threads(min(case["threads"], numba.config.NUMBA_NUM_THREADS))
        self._init_particles()
        self._init_constants()
        self.sensors = place_sensors(case, self.d.h)
        self.t = 0.0
        self.steps = 0
        self.dt = 0.0        # last step taken [s]
        self.dt_cfl = 0.0    # last CFL step, before cutting to land on an output time [s]
        self.excluded = 0
        # reliability state (solver/guards.py, solver/checkpoint.py)
        self.fid = np.arange(self.nf, dtype=np.int64)[None, :]   # initial index of each fluid particle
        self._fidscratch = np.empty_like(self.fid)
        self.excluded_domain = 0      # of `excluded`: left the domain
        self.excluded_density = 0     # of `excluded`: density outside rho_min..rho_max
        self.dt_min = guards.resolve_dt_min(case, self.d.h, self.d.c0)
        self.samples: dict[str, list] = {}   # measurements so far (restored on resume)
        self.wall_before = 0.0        # wall time of earlier segments of a resumed run [s]
        self.restarts = 0             # times this run was resumed from a checkpoint

    # ---------------------------------------------------------------- set-up
    def _init_particles(self) -> None:
        parts = build_particles(self.case, self.d)
        self.parts = parts
        self.nf = len(parts.fluid_pos)
        self.nb = len(parts.bound_pos)
        self.n_fluid0 = self.nf
        self.fs = np.zeros((integrator.FLUID_ROWS, self.nf))
        self.fs[0:3] = parts.fluid_pos.T
        self.fs[6] = parts.fluid_rho
        self.bs = np.zeros((integrator.BOUND_ROWS, self.nb))
        self.bs[0:3] = parts.bound_pos.T
        self.bs[6] = parts.bound_rho
        self.bs[8] = parts.bound_pos[:, 2]
        self.bs[9:12] = parts.bound_ghost.T
        self.bi = np.vstack([parts.bound_body, parts.bound_gate, parts.bound_mode]).astype(np.int64)
        self.has_mdbc = bool(np.any(parts.bound_mode == MDBC))
        self._mdbc_work = mdbc_work()
        self.grid = self._make_grid()
        self.fcells = cells.CellList(self.grid, self.nf)
        self.bcells = cells.CellList(self.grid, self.nb)
        self._fscratch = np.empty_like(self.fs)
        self._bscratch = np.empty_like(self.bs)
        self._biscratch = np.empty_like(self.bi)
        self.rates = np.zeros((5, self.nf))        # ax, ay, az, drho, visc_dt
        self.brates = np.zeros(self.nb)
        self.fpc = np.zeros((2, self.nf))          # pressure, sound speed
        self.bpc = np.zeros((2, self.nb))

    def _make_grid(self) -> cells.Grid:
        """Cells of side 2h over every place a particle may legitimately be (gate fully lifted)."""
        pos = self.parts.bound_pos
        lower = pos.min(axis=0) - 0.5 * self.case["dp"]
        upper = pos.max(axis=0) + 0.5 * self.case["dp"]
        if self.case["gate"] is not None:
            upper[2] += self.case["gate"]["lift"]
        tank = self.case["tank"]
        if not tank.get("lid", False):   # room above an open tank for splashes
            upper[2] = max(upper[2], tank["height"] + 0.5 * tank["height"])
        return cells.make_grid(lower, upper, 2.0 * self.d.h)

    def _init_constants(self) -> None:
        c, d = self.case, self.d
        self.a_d = alpha_d(d.h)
        self.eta2 = ETA2_FACTOR * d.h * d.h
        self.ddt_coef = 0.0 if c["diffusion"] == "none" else 2.0 * c["delta"] * d.h * d.c0
        self.hydro_coef = c["rho0"] * c["gravity"] / d.c0**2 if c["diffusion"] == "fourtakas" else 0.0
        self.alpha_bound = c["alpha"] * c["visco_bound_factor"]

    # ---------------------------------------------------------------- one step
    def _sort(self) -> None:
        """Reorder fluid and boundary by cell; fluid that left the domain or density range is dropped."""
        c = self.case
        active = self.fcells.sort(self.fs, self._fscratch, self.nf, 6, (c["rho_min"], c["rho_max"]),
                                  self.fid, self._fidscratch)
        if active < self.nf:
            guards.record_excluded(self, active)
        self.excluded += self.nf - active
        self.nf = active
        if self.nf == 0:
            raise SimulationError(f"every fluid particle has left the domain by t = {self.t:.6g} s")
        self.bcells.sort(self.bs, self._bscratch, self.nb, 6, (0.0, math.inf), self.bi, self._biscratch)

    def _boundary_state(self) -> None:
        """mDBC densities from the ghost nodes, then pressure and sound speed of every particle."""
        c, d, g = self.case, self.d, self.grid
        fs, bs = self.fs, self.bs
        if self.has_mdbc:
            mdbc_density(self.nb, bs[0], bs[1], bs[2], bs[9], bs[10], bs[11], self.bi[2], bs[6],
                         fs[0], fs[1], fs[2], fs[6], self.fcells.start, g.origin[0], g.origin[1], g.origin[2],
                         1.0 / g.size, g.nx, g.ny, g.nz, d.h, self.a_d, d.mass, c["rho0"], DET_MIN,
                         self._mdbc_work)
        eos.pressure_and_sound_speed(fs[6], self.nf, c["rho0"], d.b, d.c0, self.fpc[0], self.fpc[1])
        eos.pressure_and_sound_speed(bs[6], self.nb, c["rho0"], d.b, d.c0, self.bpc[0], self.bpc[1])

    def _rates(self) -> None:
        """Boundary state, then the fluid and boundary pair loops at the current state."""
        c, d, g = self.case, self.d, self.grid
        fs, bs, nf, nb = self.fs, self.bs, self.nf, self.nb
        self._boundary_state()
        r = self.rates
        fluid_rates(nf, fs[0], fs[1], fs[2], fs[3], fs[4], fs[5], fs[6], self.fpc[0], self.fpc[1],
                    self.fcells.sorted_cell, self.fcells.start,
                    bs[0], bs[1], bs[2], bs[3], bs[4], bs[5], bs[6], self.bpc[0], self.bpc[1], self.bcells.start,
                    g.nx, g.nx * g.ny, d.h, self.a_d, d.mass, c["alpha"], self.alpha_bound, self.eta2,
                    self.ddt_coef, self.hydro_coef, c["gravity"], r[0], r[1], r[2], r[3], r[4])
        boundary_rates(nb, bs[0], bs[1], bs[2], bs[3], bs[4], bs[5], self.bi[2], self.bcells.sorted_cell,
                       fs[0], fs[1], fs[2], fs[3], fs[4], fs[5], self.fcells.start,
                       g.nx, g.nx * g.ny, d.h, self.a_d, d.mass, self.brates)

    def _time_step(self) -> float:
        nf = self.nf
        r = self.rates
        c_max = float(np.max(self.fpc[1, :nf]))
        dt = integrator.variable_dt(self.d.h, self.case["cfl"], r[0, :nf], r[1, :nf], r[2, :nf], r[4, :nf], c_max)
        guards.check_time_step(self, dt)
        return dt

    def _move_gate(self, t: float) -> None:
        gate = self.case["gate"]
        if gate is not None:
            integrator.move_gate(self.bs, self.bi[1], self.nb, t, gate["acceleration"], gate["lift"])

    def step(self, dt_limit: float = math.inf) -> None:
        """One symplectic step; dt is cut to dt_limit so that samples land on output times."""
        rho0 = self.case["rho0"]
        self._sort()
        self._rates()
        self.dt_cfl = self._time_step()
        dt = min(self.dt_cfl, dt_limit)
        r = self.rates
        integrator.predict_fluid(self.nf, self.fs, r[0], r[1], r[2], r[3], dt)
        integrator.predict_boundary(self.nb, self.bs, self.brates, dt, rho0)
        self._move_gate(self.t + 0.5 * dt)
        guards.check_finite(self, "predictor")
        self._sort()
        self._rates()
        integrator.correct_fluid(self.nf, self.fs, r[0], r[1], r[2], r[3], dt)
        integrator.correct_boundary(self.nb, self.bs, self.brates, dt, rho0)
        self.t += dt
        self._move_gate(self.t)
        self.dt = dt
        self.steps += 1
        guards.check_finite(self, "corrector")

    # ---------------------------------------------------------------- sampling
    def sample(self) -> dict[str, Any]:
        """Every measurement at the current state (DESIGN.md section 4)."""
        self._sort()
        self._boundary_state()
        c, d = self.case, self.d
        s = self.sensors
        ng, nz = len(s.gauge_xy), len(s.gauge_z)
        points = np.concatenate([
            np.column_stack([np.repeat(s.gauge_xy, nz, axis=0), np.tile(s.gauge_z, ng)]).reshape(-1, 3),
            s.probe_pos]) if ng + len(s.probe_pos) else np.zeros((0, 3))
        sm, sv, spv = self._kernel_sums(points)
        levels = measure.free_surface_levels(sm[: ng * nz].reshape(ng, nz), s.gauge_z,
                                             c["gauge_mass_limit"] * c["rho0"])
        pressure = measure.shepard_pressure(sv[ng * nz:], spv[ng * nz:], PROBE_MIN_SHEPARD)
        v = self.fs[3:6, : self.nf]
        return {"time": self.t, "water_level": levels, "pressure": pressure, "force": self._body_force(),
                "dt": self.dt_cfl, "fluid_mass": self.nf * d.mass, "kinetic_energy": 0.5 * d.mass * float(np.sum(v * v)),
                "excluded": self.excluded}

    def _kernel_sums(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        g, fs = self.grid, self.fs
        out = np.zeros((3, len(points)))
        pts = np.ascontiguousarray(points.T)
        measure.kernel_sums(pts[0], pts[1], pts[2], fs[0], fs[1], fs[2], fs[6], self.fpc[0], self.fcells.start,
                            g.origin[0], g.origin[1], g.origin[2], 1.0 / g.size, g.nx, g.ny, g.nz,
                            self.d.h, self.a_d, self.d.mass, out[0], out[1], out[2])
        return out[0], out[1], out[2]

    def _body_force(self) -> np.ndarray:
        if not self.case["bodies"]:
            return np.zeros(3)
        g, fs, bs = self.grid, self.fs, self.bs
        out = np.zeros((3, self.nb))
        measure.boundary_forces(self.nb, bs[0], bs[1], bs[2], bs[3], bs[4], bs[5], bs[6], self.bpc[0], self.bpc[1],
                                self.bi[0], fs[0], fs[1], fs[2], fs[3], fs[4], fs[5], fs[6], self.fpc[0],
                                self.fpc[1], self.fcells.start, self.bcells.sorted_cell, g.nx, g.nx * g.ny,
                                self.d.h, self.a_d, self.d.mass, self.alpha_bound, self.eta2, out)
        return out[:, self.bi[0, : self.nb] >= 0].sum(axis=1)

    def pairs_per_interaction(self) -> int:
        """Pairs within 2h that one evaluation of the rates visits (fluid-fluid, fluid-boundary, boundary-fluid)."""
        self._sort()
        g, fs, bs = self.grid, self.fs, self.bs
        nxy = g.nx * g.ny
        ff = count_pairs(self.nf, fs[0], fs[1], fs[2], self.fcells.sorted_cell, fs[0], fs[1], fs[2],
                         self.fcells.start, g.nx, nxy, self.d.h)
        bf = count_pairs(self.nb, bs[0], bs[1], bs[2], self.bcells.sorted_cell, fs[0], fs[1], fs[2],
                         self.fcells.start, g.nx, nxy, self.d.h)
        return int(ff + 2 * bf)

    # ---------------------------------------------------------------- the run
    def run(self, hook: Callable[["Simulation"], None] | None = None,
            checkpoint: Callable[["Simulation"], None] | None = None):
        """Integrate to t_end, sampling every output_interval; returns the measurement Dataset.

        Starts from the current state and ``self.samples``, so a simulation restored from a
        checkpoint (solver/checkpoint.py) goes on where it stopped. ``hook`` is called after every
        sample, ``checkpoint`` after every step and sample (it decides when to write one).
        """
        c = self.case
        n_out = int(round(c["t_end"] / c["output_interval"]))
        samples = self.samples
        wall0 = time.perf_counter()
        last_report = wall0
        self._segment = (wall0, self.t, self.steps)
        guards.check_finite(self, "set-up" if self.steps == 0 else "restore")
        for k in range(len(samples.get("time", ())), n_out + 1):
            t_out = min(k * c["output_interval"], c["t_end"])
            while self.t < t_out - 1e-12:
                self.step(dt_limit=t_out - self.t)
                now = time.perf_counter()
                if self.progress and now - last_report >= self.progress_every:
                    self._report_progress(now - wall0)
                    last_report = now
                if checkpoint is not None:
                    checkpoint(self)
            for key, value in self.sample().items():
                samples.setdefault(key, []).append(value)
            if hook is not None:
                hook(self)
            if checkpoint is not None:
                checkpoint(self)
        self.wall_time = self.elapsed()
        return self.dataset()

    def elapsed(self) -> float:
        """Wall time of the run so far, earlier segments of a resumed run included [s]."""
        start = getattr(self, "_segment", None)
        return self.wall_before + (time.perf_counter() - start[0] if start else 0.0)

    def dataset(self, extra_attrs: dict[str, Any] | None = None):
        """The measurements sampled so far as the run's Dataset (a partial one after a failure)."""
        attrs = run_attributes(self.case, self.d, self.counts(), self.sensors)
        attrs.update(extra_attrs or {})
        return build_dataset(self.samples, self.sensors, attrs)

    def counts(self) -> dict[str, Any]:
        return {"n_fluid": self.n_fluid0, "n_boundary": self.nb, "steps": self.steps,
                "wall_time_s": getattr(self, "wall_time", self.elapsed()), "excluded_particles": self.excluded,
                "excluded_left_domain": self.excluded_domain, "excluded_density": self.excluded_density,
                "dt_min_used": self.dt_min, "restarts": self.restarts}

    def _report_progress(self, wall: float) -> None:
        _, t0, steps0 = self._segment
        rate = (self.steps - steps0) / wall if wall > 0 else 0.0
        t_end = self.case["t_end"]
        eta = wall * (t_end - self.t) / (self.t - t0) if self.t > t0 else math.nan
        print(f"t = {self.t:.4f} / {t_end:.4f} s  step {self.steps}  dt {self.dt:.3e} s  {rate:.2f} steps/s  "
              f"ETA {_hms(eta)}  excluded {self.excluded}", file=sys.stderr, flush=True)


def _hms(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--:--"
    s = int(seconds)
    return f"{s // 3600:d}:{s % 3600 // 60:02d}:{s % 60:02d}"
