"""The time loop: particles, cell lists, the symplectic step, sampling and progress."""
from __future__ import annotations

import math
import sys
import time
from typing import Any, Callable

import numba
import numpy as np

from . import cells, eos, guards, integrator, measure, probe_mean
from .boundary import MDBC
from .defaults import ETA2_FACTOR
from .derived import Derived, derive
from .geometry import build_particles, count_inside_solids, geometry_attributes
from .interaction import (boundary_rate_sums, collect_boundary_rates, count_pairs, fixed_point_quantum, fluid_rates,
                          fluid_rates_local_cbar, row_work)
from .kernel import alpha_d
from .mdbc import DET_MIN, find_ghost_stencils, ghost_stencils, mdbc_density, mdbc_work
from .mdbc2 import FREESLIP, NOSLIP, mdbc2_state, no_penetration_velocities
from .output import build_dataset, record_sample, run_attributes
from .parity import hydrostatic_coefficients, parity_constants
from .progress import progress_line
from .sensors import place_sensors
from .single import BOUNDARY_SINGLE_ROWS, aligned_rows, fill_single, fill_viscous_rows, single_constants, single_view
from .state import (AX, AY, AZ, BODY, BOUND_ROWS, C, DRHO, EOS_ROWS, FLUID_ROWS, GATE, GX, GY, GZ, MODE, ON,
                    RATE_ROWS, RHO, TVX, VISC_DT, VX, VZ, X, Y, Z, Z0, PairConstants, particles)

# where the wall time of a step goes (bench reports the shares)
PHASES = ("sort", "boundary_state", "fluid_loop", "boundary_loop", "integration", "sampling")


class SimulationError(guards.PhysicsError):
    """The run cannot go on (non-finite time step, every particle lost, ...)."""


class Simulation:
    """One WCSPH run of a validated case; ``run()`` returns the measurement Dataset."""

    def __init__(self, case: dict[str, Any], progress: bool = False, progress_every: float = 10.0):
        self.case = case
        self.d: Derived = derive(case)
        self.progress = progress
        self.progress_every = progress_every
        # numba's thread count is process-wide: set it for every run, so that threads = 0 (all
        # cores) after an in-process run on fewer threads gets all cores back
        all_cores = numba.config.NUMBA_NUM_THREADS
        numba.set_num_threads(min(case["threads"] or all_cores, all_cores))
        self.threads = numba.get_num_threads()
        self._init_particles()
        self._init_constants()
        self.sensors = place_sensors(case, self.d.h, self.parts.solids)
        # probe_sampling: interval_mean: the running time integrals of the probe readings (probe_mean.py)
        self.averaging = case["probe_sampling"] == probe_mean.INTERVAL_MEAN and len(self.sensors.probe_names) > 0
        self.probe_mean_state = probe_mean.empty_state(len(probe_mean.AVERAGED) * len(self.sensors.probe_names))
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
        self.phase_seconds = dict.fromkeys(PHASES, 0.0)   # wall time per phase, this segment [s]

    # ---------------------------------------------------------------- set-up
    def _init_particles(self) -> None:
        parts = build_particles(self.case, self.d)
        self.parts = parts
        self.nf = len(parts.fluid_pos)
        self.nb = len(parts.bound_pos)
        self.n_fluid0 = self.nf
        self.fs = np.zeros((FLUID_ROWS, self.nf))
        self.fs[X:Z + 1] = parts.fluid_pos.T
        self.fs[RHO] = parts.fluid_rho
        self.bs = np.zeros((BOUND_ROWS, self.nb))
        self.bs[X:Z + 1] = parts.bound_pos.T
        self.bs[RHO] = parts.bound_rho
        self.bs[Z0] = parts.bound_pos[:, 2]
        self.bs[GX:GZ + 1] = parts.bound_ghost.T
        self.bs[ON] = 1.0
        self.bi = np.zeros((3, self.nb), np.int64)
        self.bi[BODY], self.bi[GATE], self.bi[MODE] = parts.bound_body, parts.bound_gate, parts.bound_mode
        self.has_mdbc = bool(np.any(parts.bound_mode == MDBC))
        self.has_dbc = not bool(np.all(parts.bound_mode == MDBC))   # else no DBC density rates to compute
        self.mdbc2 = self.has_mdbc and self.case["mdbc_slip"] != "vel0"     # solver/mdbc2.py
        self.no_penetration = self.mdbc2 and self.case["mdbc_no_penetration"]
        self.bound_moves = bool(np.any(parts.bound_gate == 1))   # else the boundary is sorted once
        self._bound_sorted = False
        self._sorted_rise = 0.0      # the gate's rise when the boundary was last sorted [m]
        self._mdbc_work = mdbc_work()
        self._rows = row_work()
        self.grid = self._make_grid()
        self.fcells = cells.CellList(self.grid, self.nf)
        self.bcells = cells.CellList(self.grid, self.nb)
        self._fscratch = np.zeros_like(self.fs)
        self._bscratch = np.zeros_like(self.bs)
        self._biscratch = np.zeros_like(self.bi)
        self._near = np.zeros(self.nb, np.bool_)
        self._stencils = ghost_stencils(self.nb if self.has_mdbc else 0)     # of the mDBC ghost nodes
        self._stencils_stored = False
        self.rates = np.zeros((RATE_ROWS, self.nf))   # rows state.AX .. state.VISC_DT
        self.brates = np.zeros(self.nb)
        # per-thread fixed-point DBC rates (fluid_rates; none to hold when every boundary particle is mDBC)
        self._brate_sums, self._brate_terms = boundary_rate_sums(self.nb if self.has_dbc else 0)
        self.fpc = np.zeros((EOS_ROWS, self.nf))   # rows state.P, state.C, state.INV_RHO
        self.bpc = np.zeros((EOS_ROWS, self.nb))
        self.f32 = aligned_rows(self.nf)   # float32 copies for the pair loops
        self.b32 = aligned_rows(self.nb, BOUNDARY_SINGLE_ROWS)
        self._nopen = np.zeros((4, self.nf)) if self.no_penetration else None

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
        self.hydro_coef = hydrostatic_coefficients(c, d.b)[0]
        self.alpha_bound = c["alpha"] * c["visco_bound_factor"]
        self.pair_constants = PairConstants(d.h, self.a_d, d.mass, c["alpha"], self.alpha_bound, self.eta2,
                                            self.ddt_coef, self.hydro_coef, c["gravity"], c["rho0"],
                                            *parity_constants(c, d.c0, d.b))
        self.pair_constants32 = single_constants(self.pair_constants)
        self._rate_quantum = fixed_point_quantum(c["rho0"], d.c0, d.h)    # of the DBC density rates [kg/(m^3 s)]
        self.centre = 0.5 * (np.array(self.grid.origin) + np.array(self.grid.upper))   # of the float32 positions
        self.grid_args = self.grid.args()

    def _clock(self, phase: str, since: float) -> float:
        """Add the time since `since` to a phase; returns now."""
        now = time.perf_counter()
        self.phase_seconds[phase] += now - since
        return now

    # ---------------------------------------------------------------- one step
    def _sort(self) -> None:
        """Reorder fluid (and a moving boundary) by cell; fluid that left the domain or density range is dropped."""
        t0 = time.perf_counter()
        c = self.case
        active = self.fcells.sort(self.fs, self._fscratch, self.nf, RHO, (c["rho_min"], c["rho_max"]),
                                  self.fid, self._fidscratch)
        self.fs, self._fscratch = _swap_sorted(self.fs, self._fscratch, self.nf)
        self.fid, self._fidscratch = _swap_sorted(self.fid, self._fidscratch, self.nf)
        if active < self.nf:
            guards.record_excluded(self, active)
        self.excluded += self.nf - active
        self.nf = active
        if self.nf == 0:
            raise SimulationError(f"every fluid particle has left the domain by t = {self.t:.6g} s")
        # the boundary moves only while the gate rises: once it rests, the last sort's order is the
        # one a new (stable) sort would give, so skipping it changes nothing
        rise = integrator.gate_rise(c["gate"], self.t) if self.bound_moves else 0.0
        if not self._bound_sorted or rise != self._sorted_rise:
            self.bcells.sort(self.bs, self._bscratch, self.nb, RHO, (0.0, math.inf), self.bi, self._biscratch)
            self.bs, self._bscratch = _swap_sorted(self.bs, self._bscratch, self.nb)
            self.bi, self._biscratch = _swap_sorted(self.bi, self._biscratch, self.nb)
            self._bound_sorted, self._sorted_rise = True, rise
            # the ghost nodes' stencils, stored once the boundary rests (mdbc.GhostStencils)
            self._stencils_stored = self.has_mdbc and rise >= (c["gate"]["lift"] if self.bound_moves else 0.0)
            if self._stencils_stored:
                find_ghost_stencils(self.nb, self._bound(), self.bs[GX], self.bs[GY], self.bs[GZ], self.bi[MODE],
                                    self.grid_args, self._stencils, self._rows)
        self._clock("sort", t0)

    def _fluid(self):
        return particles(self.fs, self.fpc)

    def _bound(self):
        return particles(self.bs, self.bpc)

    def _boundary_state(self, mdbc: bool = True) -> None:
        """Pressure, sound speed and 1/rho of the fluid, mDBC densities from the ghost nodes, then the
        same EOS rows for the boundary."""
        t0 = time.perf_counter()
        c, d = self.case, self.d
        eos.pressure_and_sound_speed(self.fs[RHO], self.nf, c["rho0"], d.b, d.c0, *self.fpc)
        fill_single(self.fs, self.fpc, self.nf, self.centre, c["rho0"], self.f32)
        if mdbc and self.has_mdbc:     # (after the fluid's EOS rows: it reads the fluid's 1/rho)
            self._mdbc_state()
        eos.pressure_and_sound_speed(self.bs[RHO], self.nb, c["rho0"], d.b, d.c0, *self.bpc)
        fill_single(self.bs, self.bpc, self.nb, self.centre, c["rho0"], self.b32)
        fill_viscous_rows(self.bs, self.bi[MODE], self.nb, self.mdbc2, TVX, ON, MDBC, self.b32)
        self._clock("boundary_state", t0)

    def _mdbc_state(self) -> None:
        """mDBC (or mDBC2) boundary densities, and for mDBC2 the on flags and viscous velocities."""
        bs, c = self.bs, self.case
        args = (single_view(self.f32), self.fcells.start, self.grid_args, self.pair_constants32, self.centre, DET_MIN)
        ghost_rows = (self._rows, self._stencils, self._stencils_stored)   # scratch, stored rows, whether to use them
        if self.mdbc2:       # (the gate's acceleration at t^n: with mdbc_corrector also in the corrector)
            slip = NOSLIP if c["mdbc_slip"] == "noslip" else FREESLIP
            mdbc2_state(self.nb, self._bound(), bs, self.bi[MODE], *args, c["dp"], self.d.c0, c["gravity"],
                        self.bi[GATE], integrator.gate_acceleration(c["gate"], self.t), slip, self._mdbc_work,
                        *ghost_rows, self._near)
        else:
            mdbc_density(self.nb, self._bound(), bs[GX], bs[GY], bs[GZ], self.bi[MODE], *args,
                         self._mdbc_work, *ghost_rows, self._near)

    def _rates(self, corrector: bool = False) -> None:
        """Boundary state, then the pair loop (fluid rates and the boundary's DBC density rates) at
        the current state.

        In the corrector the mDBC densities of the predictor are kept unless ``mdbc_corrector``.
        """
        self._boundary_state(mdbc=not corrector or self.case["mdbc_corrector"])
        t0 = time.perf_counter()
        fluid, bound, g, k = single_view(self.f32), single_view(self.b32), self.grid_args, self.pair_constants32
        rates = fluid_rates_local_cbar if self.case["visc_cbar"] == "local" else fluid_rates
        rates(self.nf, self.fs, fluid, bound, self.fcells.start, self.bcells.start, g, k, self.case["gravity"],
              self._rows, self.rates, self._brate_sums, self._brate_terms, np.float32(1.0 / self._rate_quantum),
              self.has_dbc)
        t0 = self._clock("fluid_loop", t0)
        if self.has_dbc:     # (all mDBC: the rates stay 0)
            largest = collect_boundary_rates(self._brate_sums, self.nb, self.bi[MODE], self._rate_quantum, self.brates)
            guards.check_boundary_rates(self, largest)
        self._clock("boundary_loop", t0)

    def _time_step(self) -> float:
        nf, c = self.nf, self.case
        r = self.rates
        if c["dt_rule"] == "dsph":      # DualSPHysics v5.4 JSphCpu::DtVariable: no gravity, max(c0, 10 v_max)
            v = self.fs[VX:VZ + 1, :nf]
            v_max = math.sqrt(float(np.max(np.einsum("ij,ij->j", v, v)))) if nf else 0.0
            sound, az = integrator.dsph_sound_term(self.d.c0, v_max), r[AZ, :nf] + c["gravity"]
        else:
            sound, az = float(np.max(self.fpc[C, :nf])), r[AZ, :nf]
        dt = integrator.variable_dt(self.d.h, c["cfl"], r[AX, :nf], r[AY, :nf], az, r[VISC_DT, :nf], sound)
        guards.check_time_step(self, dt)
        return dt

    def _no_penetration_corrections(self) -> np.ndarray:
        """mDBC2's no-penetration velocity corrections at the corrector's state t^{n+1/2}
        (mdbc2.no_penetration_velocities), rows 0-2 [m/s] and 3 (count)."""
        corr = self._nopen[:, : self.nf]
        no_penetration_velocities(self.nf, self.fs, self.bs, self.bi[MODE], self.bcells.start, self.grid_args,
                                  self.case["dp"], self.case["mdbc_nopen_ratio"] == "offset", self._rows, corr)
        return corr

    def _move_gate(self, t: float) -> None:
        gate = self.case["gate"]
        if gate is not None:
            integrator.move_gate(self.bs, self.bi[GATE], self.nb, t, gate["acceleration"], gate["lift"])

    def step(self, dt_limit: float = math.inf) -> None:
        """One symplectic step; dt is cut to dt_limit so that samples land on output times."""
        rho0 = self.case["rho0"]
        self._sort()
        self._rates()
        if self.averaging and probe_mean.needs(self.probe_mean_state, self.t):
            t0 = time.perf_counter()
            probe_mean.add(self.probe_mean_state, self.t, np.concatenate(self._probe_readings()))
            self._clock("sampling", t0)
        t0 = time.perf_counter()
        self.dt_cfl = self._time_step()
        dt = min(self.dt_cfl, dt_limit)
        r = self.rates
        integrator.predict_fluid(self.nf, self.fs, r[AX], r[AY], r[AZ], r[DRHO], dt)
        integrator.predict_boundary(self.nb, self.bs, self.bi[MODE], self.brates, dt, rho0)
        self._move_gate(self.t + 0.5 * dt)
        guards.check_finite(self, "predictor")
        self._clock("integration", t0)
        self._sort()
        self._rates(corrector=True)
        t0 = time.perf_counter()
        corr = self._no_penetration_corrections() if self.no_penetration else None
        integrator.correct_fluid(self.nf, self.fs, r[AX], r[AY], r[AZ], r[DRHO], dt)
        if corr is not None:
            integrator.apply_no_penetration(self.nf, self.fs, corr, dt)
        integrator.correct_boundary(self.nb, self.bs, self.bi[MODE], self.brates, dt, rho0)
        self.t += dt
        self._move_gate(self.t)
        self.dt = dt
        self.steps += 1
        guards.check_finite(self, "corrector")
        self._clock("integration", t0)

    # ---------------------------------------------------------------- sampling
    def sample(self) -> dict[str, Any]:
        """Every measurement at the current state (docs/measurements.md)."""
        self._sort()
        self._boundary_state()
        t0 = time.perf_counter()
        c, d = self.case, self.d
        s = self.sensors
        ng, nz = len(s.gauge_xy), len(s.gauge_z)
        points = np.column_stack([np.repeat(s.gauge_xy, nz, axis=0), np.tile(s.gauge_z, ng)]).reshape(-1, 3)
        sm, _, _ = self._kernel_sums(points)
        levels = measure.free_surface_levels(sm.reshape(ng, nz), s.gauge_z, c["gauge_mass_limit"] * c["rho0"])
        probes = self._probe_readings()
        if self.averaging:   # the means over the interval that ends here (probe_mean.py)
            probes = np.split(probe_mean.close(self.probe_mean_state, self.t, np.concatenate(probes)), len(probes))
        pressure, kernel_sum, wall_pressure = probes
        inside = self._fluid_in_solids()
        v = self.fs[VX:VZ + 1, : self.nf]
        self._clock("sampling", t0)
        return {"time": self.t, "water_level": levels, "pressure": pressure,
                "probe_kernel_sum": kernel_sum, "wall_pressure": wall_pressure,
                "force": self._body_force(),
                "dt": self.dt_cfl, "fluid_mass": self.nf * d.mass, "kinetic_energy": 0.5 * d.mass * float(np.sum(v * v)),
                "excluded": self.excluded, "fluid_in_solids": inside}

    def _probe_readings(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The probes' fluid pressure [Pa], Shepard sum [1] and wall pressure [Pa] now, in the order
        of probe_mean.AVERAGED (the state must be sorted and its boundary state current)."""
        _, sv, spv = self._kernel_sums(self.sensors.probe_pos)
        return (measure.shepard_pressure(sv, spv, self.case["probe_min_shepard"]), sv, self._wall_pressures())

    def _fluid_in_solids(self) -> int:
        """Fluid particles whose centre lies inside a modelled solid (geometry.count_inside_solids)."""
        rise = integrator.gate_rise(self.case["gate"], self.t)
        return count_inside_solids(self.fs[X:Z + 1, : self.nf].T, self.parts.solids, rise)

    def _kernel_sums(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        out = np.zeros((3, len(points)))
        pts = np.ascontiguousarray(points.T)
        measure.kernel_sums(pts[0], pts[1], pts[2], self._fluid(), self.fcells.start, self.grid_args,
                            self.pair_constants, self._rows, out[0], out[1], out[2])
        return out[0], out[1], out[2]

    def _wall_pressures(self) -> np.ndarray:
        """Pressure of the first wall layer at each probe's face point [Pa] (measure.wall_pressures)."""
        s = self.sensors
        out = np.zeros(len(s.probe_face))
        if len(out):
            face, normal = np.ascontiguousarray(s.probe_face.T), np.ascontiguousarray(s.probe_normal.T)
            bs = self.bs
            measure.wall_pressures(face[0], face[1], face[2], normal[0], normal[1], normal[2], self._bound(),
                                   bs[GX], bs[GY], bs[GZ], self.bcells.start, self.grid_args, self.pair_constants,
                                   measure.WALL_LAYER_FACTOR * self.case["dp"], self._rows, out)
        return out

    def _body_force(self) -> np.ndarray:
        if not self.case["bodies"]:
            return np.zeros(3)
        out = np.zeros((3, self.nb))
        measure.boundary_forces(self.nb, self._bound(), self.bi[BODY], self._fluid(), self.fcells.start,
                                self.grid_args, self.pair_constants, self._rows, out)
        return out[:, self.bi[BODY, : self.nb] >= 0].sum(axis=1)

    def pairs_per_interaction(self) -> int:
        """Pairs within 2h whose terms one evaluation of the rates computes: fluid-fluid, and each
        fluid-boundary pair twice (its fluid half and its boundary half, both computed in the
        fluid particle's loop)."""
        self._sort()
        fs, bs, g, h = self.fs, self.bs, self.grid_args, self.d.h
        ff = count_pairs(self.nf, fs[X], fs[Y], fs[Z], fs[X], fs[Y], fs[Z], self.fcells.start, g, h, self._rows)
        bf = count_pairs(self.nb, bs[X], bs[Y], bs[Z], fs[X], fs[Y], fs[Z], self.fcells.start, g, h, self._rows)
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
        self._warm = None   # (wall, t, steps) after this segment's first step: numba has compiled
        guards.check_finite(self, "set-up" if self.steps == 0 else "restore")
        for k in range(len(samples.get("time", ())), n_out + 1):
            t_out = min(k * c["output_interval"], c["t_end"])
            while self.t < t_out - 1e-12:
                self.step(dt_limit=t_out - self.t)
                now = time.perf_counter()
                if self._warm is None:
                    self._warm = (now, self.t, self.steps)
                if self.progress and now - last_report >= self.progress_every:
                    self._report_progress(now)
                    last_report = now
                if checkpoint is not None:
                    checkpoint(self)
            record_sample(samples, self.sample(), k)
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
        counts = {**self.counts(), **geometry_attributes(self.parts, self.d.mass)}
        attrs = run_attributes(self.case, self.d, counts, self.sensors)
        attrs.update(extra_attrs or {})
        return build_dataset(self.samples, self.sensors, attrs)

    def counts(self) -> dict[str, Any]:
        return {"n_fluid": self.n_fluid0, "n_boundary": self.nb, "steps": self.steps,
                "wall_time_s": getattr(self, "wall_time", self.elapsed()), "excluded_particles": self.excluded,
                "excluded_left_domain": self.excluded_domain, "excluded_density": self.excluded_density,
                "dt_min_used": self.dt_min, "restarts": self.restarts}

    def _report_progress(self, now: float) -> None:
        """One progress line; rate and ETA from the steps after the first (compiling) one."""
        print(progress_line(self.t, self.case["t_end"], self.steps, self.dt, self.excluded, self._warm, now),
              file=sys.stderr, flush=True)


def _swap_sorted(data: np.ndarray, sorted_: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(sorted, old): the sorted buffer becomes the state; columns past n (excluded before) carry over."""
    if n < data.shape[-1]:
        sorted_[..., n:] = data[..., n:]
    return sorted_, data
