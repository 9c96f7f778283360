"""The trajectory is bounded by default (decimated, so it still covers the whole run), keeps
every sample when asked (a bounded run that is plotted), and the distance travelled does not
depend on what is kept."""

from __future__ import annotations

import itertools
import math
from collections import deque

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lrp.sim import Pose, Simulation
from lrp.sim.trajectory import CHUNK, DEFAULT_MAX_SAMPLES, Sample, Trajectory

from .helpers import box_ahead_world, empty_world


def walk(trajectory: Trajectory, substeps: int) -> None:
    for step in range(1, substeps + 1):
        trajectory.record(step * 10.0, float(step), 0.0, 0.0)


def test_by_default_a_long_run_keeps_a_bounded_whole_run_trajectory():
    trajectory = Trajectory(Sample(0.0, 0.0, 0.0, 0.0), max_samples=1000)
    walk(trajectory, 300_000)
    samples = trajectory.samples()
    assert len(samples) <= 1000
    assert samples[0].t_ms == 0.0 and samples[-1].t_ms == 3_000_000.0  # start to finish
    spacing = [b.t_ms - a.t_ms for a, b in zip(samples, samples[1:-1], strict=False)]
    assert max(spacing) <= 2 * min(spacing)  # evenly thinned, not a ring buffer
    assert trajectory.distance_mm == pytest.approx(300_000.0)


def test_without_a_maximum_every_substep_is_kept():
    trajectory = Trajectory(Sample(0.0, 0.0, 0.0, 0.0), max_samples=None)
    walk(trajectory, 5_000)
    assert [s.t_ms for s in trajectory.samples()] == [i * 10.0 for i in range(5_001)]


def test_a_limit_keeps_only_the_latest_samples():
    trajectory = Trajectory(Sample(0.0, 0.0, 0.0, 0.0), limit=10, max_samples=None)
    walk(trajectory, 100)
    assert [s.t_ms for s in trajectory.samples()] == [i * 10.0 for i in range(91, 101)]
    assert trajectory.distance_mm == pytest.approx(100.0)


def test_the_simulation_bounds_its_trajectory_by_default_and_can_keep_all():
    assert Simulation(empty_world())._trajectory.max_samples == DEFAULT_MAX_SAMPLES
    bounded = Simulation(empty_world(), trajectory_max_samples=50)
    everything = Simulation(empty_world(), trajectory_max_samples=None)
    for simulation in (bounded, everything):
        simulation.bindings()["motors"].forward(200)
        simulation.advance(2_000)
    assert len(bounded.trajectory()) <= 50 and len(everything.trajectory()) == 201
    assert bounded.trajectory()[-1] == everything.trajectory()[-1]
    assert bounded.distance_mm == pytest.approx(everything.distance_mm)
    assert everything.distance_mm == pytest.approx(math.fsum(
        math.hypot(b.x - a.x, b.y - a.y)
        for a, b in zip(everything.trajectory(), everything.trajectory()[1:], strict=False)))


def test_bad_bounds_are_refused():
    with pytest.raises(ValueError, match="trajectory_max_samples"):
        Simulation(empty_world(), trajectory_max_samples=1)
    with pytest.raises(ValueError, match="trajectory_limit"):
        Simulation(empty_world(), trajectory_limit=0)


@pytest.mark.parametrize(("limits", "plot", "whole"), [
    ({"duration": 60.0}, True, True), ({"ticks": 100}, True, True),
    ({"until": "m/b"}, True, True), ({}, True, False), ({"duration": 60.0}, False, False),
])
def test_lrp_run_keeps_every_sample_only_for_the_plot_of_a_bounded_run(tmp_path, limits, plot,
                                                                       whole):
    from lrp.cli import backends
    from lrp.cli.run_command import RunOptions

    options = RunOptions("prog.lrp", sim_world="line", **limits)
    choice = backends.choose("sim", options, tmp_path / "run.png" if plot else None)
    choice.backend.setup()
    maximum = choice.backend.simulation._trajectory.max_samples
    assert maximum == (None if whole else DEFAULT_MAX_SAMPLES)


class _OneByOne:
    """The trajectory kept sample by sample, as it was before samples were settled in
    chunks: the reference the chunked thinning must match exactly."""

    def __init__(self, start: Sample, limit: int | None, max_samples: int | None) -> None:
        self.samples = deque([start], limit)
        self.limit, self.max_samples = limit, max_samples
        self.stride, self.skipped, self.last, self.distance = 1, 0, start, 0.0

    def record(self, sample: Sample) -> None:
        self.distance += math.hypot(sample.x - self.last.x, sample.y - self.last.y)
        self.last = sample
        self.skipped += 1
        if self.skipped < self.stride:
            return
        self.skipped = 0
        self.samples.append(sample)
        if self.max_samples is not None and len(self.samples) >= self.max_samples:
            self.samples = deque(itertools.islice(self.samples, 0, None, 2), self.limit)
            self.stride *= 2

    def kept(self) -> tuple[Sample, ...]:
        if self.samples[-1] is self.last:
            return tuple(self.samples)
        return (*self.samples, self.last)


@settings(max_examples=200, deadline=None)
@given(count=st.integers(0, 3000), limit=st.none() | st.integers(1, 40),
       max_samples=st.none() | st.integers(2, 50),
       reads=st.lists(st.integers(0, 3000), max_size=6))
def test_settling_in_chunks_keeps_what_keeping_one_by_one_keeps(count, limit, max_samples,
                                                                 reads):
    trajectory = Trajectory(Sample(0.0, 0.0, 0.0, 0.0), limit=limit, max_samples=max_samples)
    reference = _OneByOne(Sample(0.0, 0.0, 0.0, 0.0), limit, max_samples)
    for step in range(1, count + 1):
        sample = Sample(step * 10.0, float(step % 7), float(step % 3) * 0.5, 0.0, str(step))
        trajectory.record(*sample)
        reference.record(sample)
        if step in reads:  # reading settles whatever waits, at any point of a chunk
            assert trajectory.samples() == reference.kept()
    assert trajectory.samples() == reference.kept()
    assert trajectory.distance_mm == reference.distance  # the same sum, in the same order


@settings(max_examples=150, deadline=None)
@given(count=st.integers(0, 3000), limit=st.none() | st.integers(1, 40),
       max_samples=st.none() | st.integers(2, 50),
       relabels=st.lists(st.integers(0, 3000), max_size=8),
       reads=st.lists(st.integers(0, 3000), max_size=4))
def test_samples_taken_as_floats_carry_the_label_set_last(count, limit, max_samples, relabels,
                                                          reads):
    # What the simulation does: `take` four floats a substep, `relabel` now and then (a label
    # holds from then on, also across a settle), `settle` every `CHUNK`: the same samples, with
    # the same labels, as keeping `Sample`s one by one.
    trajectory = Trajectory(Sample(0.0, 0.0, 0.0, 0.0), limit=limit, max_samples=max_samples,
                            measure=False)
    reference = _OneByOne(Sample(0.0, 0.0, 0.0, 0.0), limit, max_samples)
    label = None
    for step in range(1, count + 1):
        if step in relabels:
            label = f"state {step}"
            trajectory.relabel(label)
            trajectory.relabel(label)  # (again: nothing changes)
        sample = Sample(step * 10.0, float(step % 7), float(step % 3) * 0.5, step * 0.25, label)
        trajectory.take(sample[:4])
        if step % CHUNK == 0:
            trajectory.settle()
        reference.record(sample)
        assert trajectory.latest() == reference.last
        if step in reads:
            assert trajectory.samples() == reference.kept()
    assert trajectory.samples() == reference.kept()
    assert trajectory.latest() == reference.last


def _measured(samples: tuple[Sample, ...]) -> float:
    """The distance a measuring `Trajectory` sums over `samples` (the reference)."""
    trajectory = Trajectory(samples[0], max_samples=None)
    for sample in samples[1:]:
        trajectory.record(*sample)
    return trajectory.distance_mm


def test_the_simulation_sums_the_distance_its_samples_make():
    # The simulation sums the distance as it takes each sample, reusing a lone free piece's
    # step: the same sum, bit for bit, as the trajectory's over the samples, through
    # straight runs, turns in place (no step), pieces that end inside a substep, idle
    # substeps, jumps (`place`) and pushing into a box (contact).
    simulation = Simulation(box_ahead_world(gap=30.0), trajectory_max_samples=None)
    devices = simulation.bindings()
    devices["motors"].forward(12.5)
    simulation.advance(55.0)
    devices["rightmotor"].forward(3.0)
    devices["leftmotor"].backward(3.0)  # in place
    simulation.advance(40.0)
    simulation.advance(3.3)
    devices["leftmotor"].forward(0.7)
    simulation.advance(3.3)
    simulation.advance(100.0)  # the rest of it, then idle
    simulation.place(Pose(simulation.pose.x - 5.0, simulation.pose.y, 0.0))
    assert not simulation.observe().moving
    simulation.advance(13.4)  # idle, after a jump
    devices["motors"].forward(60.0)  # into the box, and on pushing
    for _ in range(100):
        simulation.advance(10.0)
        devices["leftmotor"].forward(0.5)
    samples = simulation.trajectory()
    assert len(samples) == 1 + 121 and simulation.time_ms == 1215.0  # (the start, substeps)
    assert simulation.bindings()["bumper"].is_pressed()
    assert simulation.distance_mm == _measured(samples)
    assert simulation.distance_mm > 30.0 + 5.0


def test_the_distance_after_a_jump_right_after_the_samples_settle():
    # A substep whose step must be worked out from the sample before (a jump) right after
    # the waiting samples were settled (every `CHUNK` substeps): that sample is the settled
    # one, not one still waiting.
    simulation = Simulation(empty_world(), trajectory_max_samples=None)
    simulation.bindings()["motors"].forward(50.0)
    simulation.advance(CHUNK * 10.0)  # (exactly `CHUNK` substeps: they settle)
    assert not simulation._trajectory._waiting
    simulation.place(Pose(simulation.pose.x + 7.0, simulation.pose.y - 3.0, 0.5))
    simulation.advance(10.0)
    samples = simulation.trajectory()
    assert len(samples) == CHUNK + 2
    assert simulation.distance_mm == _measured(samples)
    assert simulation.distance_mm > 50.0 + 7.0


def test_the_trajectory_does_not_measure_for_a_simulation():
    trajectory = Simulation(empty_world())._trajectory
    with pytest.raises(ValueError, match="does not measure"):
        _ = trajectory.distance_mm
