"""A step whose new velocities are unbounded is taken again with half the time step.

The check is made on the moved parcels, before any leave at the outflow or through a
bank: a blow-up whose parcels left the channel in the same step used to pass unseen,
counted only as bank escapes (found 2026-12-24 on the small Fig. 4 jam with fixed
boundary particles, tests/test_bank_friction.py).
"""

import numpy as np
import pytest

from riverice.geometry.channel import Channel
from riverice.hydro.prescribed import UniformCurrent
from riverice.integrators.implicit import LeapfrogImplicit
from riverice.simulation import Simulation, SimulationError, lattice_parcels


class UnstableAboveOneSecond(LeapfrogImplicit):
    """The implicit step, but 500 m/s across the channel whenever dt > 1 s.

    It also keeps a memory (a count of the steps it took) so that the test can see the
    simulator put it back before a retry.
    """

    def __init__(self, **kw):
        super().__init__(**kw)
        self.taken = 0

    def new_velocity(self, problem, dt):
        self.taken += 1
        v = super().new_velocity(problem, dt)
        if dt > 1.0:
            v[:, 1] += 500.0  # through the bank within one step
        return v

    def memory(self):
        return (super().memory(), self.taken)

    def restore_memory(self, memory):
        super().restore_memory(memory[0])
        self.taken = memory[1]


def _sim(**kw):
    channel = Channel.straight(400.0, 50.0)
    parcels = lattice_parcels(100.0, 200.0, 0.0, 50.0, 25.0, 0.2, 0.4)
    return Simulation(parcels, channel, hydrodynamics=UniformCurrent((0.5, 0.0)),
                      integrator=UnstableAboveOneSecond(max_time_step=6.0), **kw)


def test_an_unbounded_step_is_retried_with_half_the_time_step():
    sim = _sim()
    dt = sim.step(max_dt=6.0)  # 6 -> 3 -> 1.5 -> 0.75 s: three halvings
    assert dt == pytest.approx(0.75)
    assert sim.state.rejected_steps == 3
    assert sim.integrator.taken == 1  # the memory was put back before each retry
    assert sim.state.bank_escapes == 0 and sim.parcels.n == 8
    assert np.hypot(*sim.parcels.velocity.T).max() < 1.0
    assert sim.time == pytest.approx(0.75)


def test_without_halvings_the_blow_up_stops_the_run_before_parcels_leave():
    sim = _sim(max_step_halvings=0)
    before = sim.state.copy()
    with pytest.raises(SimulationError, match=r"speed of parcel \d+ .* exceeds max_speed"):
        sim.step(max_dt=6.0)
    # the state is the last good one, nothing removed or counted as escaped
    assert sim.state.step_count == before.step_count and sim.parcels.n == 8
    assert sim.state.bank_escapes == 0 and sim.state.mass_out == 0.0
    np.testing.assert_array_equal(sim.parcels.position, before.parcels.position)


def test_the_error_names_the_halvings_when_they_do_not_help():
    sim = _sim(max_step_halvings=2)  # 6 -> 3 -> 1.5 s: still above 1 s
    with pytest.raises(SimulationError, match=r"also after 2 halvings of the step, dt = 1.5 s"):
        sim.step(max_dt=6.0)
    assert sim.state.step_count == 0 and sim.state.rejected_steps == 0  # last good state


@pytest.mark.parametrize("bad", [-1, 1.5, "3", True, None])
def test_max_step_halvings_must_be_a_count(bad):
    with pytest.raises(ValueError, match=r"max_step_halvings = .*allowed: an integer >= 0"):
        _sim(max_step_halvings=bad)


@pytest.mark.parametrize("law", ["viscous-plastic", "elastic-viscous-plastic"])
def test_a_retried_step_is_the_step_taken_at_the_smaller_dt_from_the_same_state(law):
    """The retry starts from the state before evaluate(): a prognostic stress (EVP) is
    advanced once, not once per attempt."""
    retried = _sim(law=law)
    direct = Simulation(retried.parcels.copy(), retried.channel, law=law,
                        hydrodynamics=UniformCurrent((0.5, 0.0)),
                        integrator=LeapfrogImplicit(max_time_step=6.0))
    for _ in range(3):
        dt = retried.step(max_dt=6.0)
        assert direct.step(max_dt=dt) == dt
    assert retried.state.rejected_steps >= 3  # 6 -> 0.75 s, then dt grows back by max_growth
    for name in ("position", "velocity", "sxx", "syy", "sxy", "smoothing_length"):
        np.testing.assert_array_equal(getattr(retried.parcels, name),
                                      getattr(direct.parcels, name), err_msg=name)


def test_a_failed_step_gives_back_the_integrators_memory():
    sim = _sim(max_step_halvings=1)
    with pytest.raises(SimulationError):
        sim.step(max_dt=6.0)
    assert sim.integrator.taken == 0  # as before the step, for a caller who steps again
    assert sim.step(max_dt=1.0) == pytest.approx(1.0) and sim.integrator.taken == 1


def test_a_simulation_from_an_older_checkpoint_steps_with_the_default_halvings():
    sim = _sim()
    del sim.max_step_halvings  # pickled before the attribute existed
    assert sim.max_step_halvings == 3
    assert sim.step(max_dt=6.0) == pytest.approx(0.75)


def test_ice_pushed_back_through_the_inflow_line_is_not_a_bank_escape():
    channel = Channel.straight(400.0, 50.0)
    parcels = lattice_parcels(10.0, 60.0, 0.0, 50.0, 25.0, 0.2, 0.4)
    sim = Simulation(parcels, channel, hydrodynamics=UniformCurrent((-2.0, 0.0)))
    sim.run(120.0)
    assert sim.parcels.n < parcels.n and sim.state.mass_out > 0  # it left upstream
    assert sim.state.bank_escapes == 0 and sim.state.mass_out_banks == 0.0
    assert sim.state.mass_out_upstream == sim.state.mass_out
