"""The progress bar's time-left estimate leaves out the first step (numba's compilation)."""

import io
from types import SimpleNamespace

import pytest

from riverice.observers import ProgressObserver


def _sim(time, step):
    return SimpleNamespace(time=time, step_count=step, dt=10.0, parcels=SimpleNamespace(n=5))


def test_eta_is_unknown_until_a_second_step_and_then_follows_the_warm_pace():
    bar = ProgressObserver(1000.0, stream=io.StringIO())
    bar.start(_sim(0.0, 0))
    assert bar.remaining(_sim(0.0, 0), now=0.0) is None
    # the first step took 60 s of wall time (compilation) for 10 s of simulated time
    assert bar.remaining(_sim(10.0, 1), now=60.0) is None
    # from then on 1 s of wall per 10 s simulated: 890 s simulated left -> 89 s
    assert bar.remaining(_sim(110.0, 11), now=70.0) == pytest.approx(89.0)
    bar.finish(_sim(110.0, 11))


def test_a_resumed_run_measures_from_its_own_first_step():
    bar = ProgressObserver(1000.0, stream=io.StringIO())
    bar.start(_sim(500.0, 40))
    assert bar.remaining(_sim(500.0, 40), now=0.0) is None
    assert bar.remaining(_sim(510.0, 41), now=30.0) is None
    assert bar.remaining(_sim(600.0, 50), now=39.0) == pytest.approx(40.0)
    bar.finish(_sim(600.0, 50))


def test_the_bar_shows_the_estimate(monkeypatch):
    """The drawn bar carries the estimate: after step 1 (500 s of compilation, left out),
    90 s of wall per 10 s simulated; at step 3, 70 s simulated left -> 630 s = 10:30."""
    clock = iter([0.0, 500.0, 590.0, 680.0, 680.0, 680.0])
    monkeypatch.setattr("riverice.observers.wallclock.monotonic", lambda: next(clock))
    out = io.StringIO()
    bar = ProgressObserver(100.0, stream=out)
    sim = _sim(0.0, 0)
    bar.start(sim)
    for step in range(1, 4):
        sim.time, sim.step_count = 10.0 * step, step
        bar._update(sim, force=True)
    bar._bar.refresh()
    assert "eta 10:30, step 3, dt 10 s, 5 parcels]" in out.getvalue()
    bar.finish(sim)
