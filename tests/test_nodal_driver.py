"""The nodal package's public driver (docs/nodal.md, section 5): what it returns obeys the
model's physics (conservation, equilibrium, the event it stops at), whichever entry point."""

from __future__ import annotations

import math

import numpy as np
import pytest

from engine_files import RE1000_2019, SMALL_CELLS
from freepiston import load_engine
from freepiston.nodal import (
    NodalOptions,
    PeriodMap,
    Stepper,
    build_model,
    derivative,
    derivatives,
    integrators,
    jacobians,
    signals,
)
from freepiston.nodal.onset import dominant_mode


@pytest.fixture(scope="module")
def model():
    """The free RE-1000 on 1/2/1 cells (its engine: ``model.engine``)."""
    return build_model(load_engine(RE1000_2019), NodalOptions(**SMALL_CELLS))


@pytest.fixture(scope="module")
def first_cycle(model):
    """Two top dead centres of the free run from the start state (the second ends a cycle)."""
    stepper = Stepper(model, capacity=400)
    period = 1.0 / model.frequency_estimate
    y, t, h = model.y0.copy(), 0.0, period * 1e-4
    segments = []
    for _ in range(2):
        seg = stepper.advance(y, t, h, t + 20.0 * period, period / 20.0, to_crossing=True,
                              arm_level=0.0, sample_start=t, sample_step=period / 360)
        t, h = seg.t, seg.h
        segments.append(seg)
    return segments


def test_accessors_name_the_states(model):
    for name in ("y_p", "v_p", "y_d", "v_d", "x_c", "v_c"):
        assert model.state_names[model.body_index(name)] == name
    assert model.state_names[model.accumulator_index("work_expansion")] == "work_expansion"
    assert model.accumulators.stop == model.y0.size
    masses = model.gas_mass_states()
    assert all(model.state_names[i].startswith("m_") for i in masses)
    assert math.isclose(float(np.sum(model.y0[masses])), model.total_mass(model.y0), rel_tol=1e-15)


def test_active_states_leave_out_what_cannot_move(model):
    free = model
    iso = build_model(model.engine, NodalOptions(**SMALL_CELLS, thermal="isothermal"))
    for m in (free, iso):
        dy = derivative(m, 0.0, m.y0)
        idle = np.setdiff1d(np.arange(m.n_physical), m.active_states())
        assert np.all(dy[idle] == 0.0), [m.state_names[i] for i in idle if dy[i] != 0.0]
    energies = {i for i, n in enumerate(iso.state_names) if n.startswith("U_")}
    assert energies.isdisjoint(iso.active_states())
    assert energies <= set(free.active_states())


def test_a_segment_conserves_the_gas_and_stops_at_top_dead_centre(model, first_cycle):
    masses = model.gas_mass_states()
    scale_vd = model.scale[model.body_index("v_d")]
    for seg in first_cycle:
        assert seg.status == "cycle"
        assert seg.steps > 0
        # the section: displacer at rest (dense output root), at its top position
        assert abs(seg.y_event[model.body_index("v_d")]) < 1e-9 * scale_vd
        assert seg.y_event[model.body_index("y_d")] > 0.0
        total = np.sum(seg.states[:, masses], axis=1)
        assert np.max(np.abs(total / model.charge_mass - 1.0)) < 1e-12
    times = first_cycle[1].times
    assert np.all(np.diff(times) > 0.0) and times[-1] <= first_cycle[1].t_event


def test_batch_and_single_derivatives_are_one_function(model, first_cycle):
    seg = first_cycle[1]
    ts, ys = seg.times[::60], seg.states[::60]
    batch = derivatives(model, ts, ys)
    for t, y, row in zip(ts, ys, batch, strict=True):
        assert np.array_equal(derivative(model, t, y), row)


def test_jacobian_conserves_mass(model, first_cycle):
    """The flows only move gas between cells: every column of the Jacobian sums to zero
    over the mass rows (to the differences' round-off)."""
    active = model.active_states()
    y = first_cycle[1].states[100]
    jac = jacobians(model, np.zeros(1), y[None, :], active, 1e-7 * model.scale[active])[0]
    rows = [int(np.flatnonzero(active == k)[0]) for k in model.gas_mass_states()]
    size = np.max(np.abs(jac[rows]), axis=0)
    assert np.all(np.abs(jac[rows].sum(axis=0)) <= 1e-6 * size + 1e-300)


def test_signals_at_rest_are_the_uniform_mean_pressure(model):
    engine = model.engine
    rest = build_model(engine, NodalOptions(**SMALL_CELLS, initial_displacement=0.0))
    sig = signals(rest, np.zeros(1), rest.y0[None, :])
    p_mean = engine.gas.mean_pressure
    for key in ("pressure_expansion_pa", "pressure_compression_pa", "pressure_gas_spring_pa",
                "pressure_bounce_pa"):
        assert sig[key][0] == pytest.approx(p_mean, rel=1e-12), key
    assert sig["piston_m"][0] == 0.0 and sig["displacer_m"][0] == 0.0
    dy = derivative(rest, 0.0, rest.y0)
    assert np.all(dy[rest.gas_mass_states()] == 0.0)  # at rest nothing flows


def test_period_map_conserves_gas_and_tracks_the_flows(model, first_cycle):
    seg = first_cycle[1]
    period = seg.t_event - first_cycle[0].t_event
    grid = np.linspace(0.0, 1.0, 4001)  # h rho < 2.8: RK4 stable on the flow modes
    traj = np.empty((grid.size, model.y0.size))
    y_end = np.empty(model.y0.size)
    pmap = PeriodMap(model)
    assert pmap.end(first_cycle[0].y_event, period, grid, y_end, traj)
    masses = model.gas_mass_states()
    assert np.max(np.abs(traj[:, masses].sum(axis=1) / model.charge_mass - 1.0)) < 1e-12
    flows = slice(model.offset("flow"), model.offset("flow") + model.n_cells - 1)
    assert np.array_equal(pmap.switches(traj)[:, : model.n_cells - 1], traj[:, flows])
    # the map over the adaptive run's cycle ends where that cycle ended
    vd = model.body_index("y_d")
    assert abs(y_end[vd] / seg.y_event[vd] - 1.0) < 1e-6  # two integrators: 1e-8 apart


def test_dominant_mode_is_the_fastest_growing_in_the_window():
    f = 10.0  # Hz: the window is 2..50 Hz
    w = 2.0 * math.pi * f
    values = np.array([-5.0 + 1e4j, 3.0 + 0.0j, -1.0 + w * 1j, 0.5 + 2.0 * w * 1j,
                       0.2 + 0.5 * w * 1j, 9.0 + 0.1 * w * 1j])
    assert dominant_mode(values, f) == 3
    assert dominant_mode(values[:2], f) is None


def test_one_compiled_loop_serves_every_caller(model, first_cycle):
    """Integer or NumPy-scalar arguments do not compile a second loop (each compilation
    costs seconds; the types are fixed by ``controls``)."""
    before = len(integrators.advance.signatures)
    stepper = Stepper(model, capacity=0, max_steps=10**6)
    y = first_cycle[1].y_event.copy()
    seg = stepper.advance(y, 0, np.float64(1e-7), 1, np.float32(1e-3), to_crossing=1,
                          arm_level=0, sample_start=0, sample_step=1)
    assert seg.status == "cycle" and seg.times.size == 0
    assert len(integrators.advance.signatures) == before
