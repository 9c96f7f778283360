"""The robot's trajectory as a simulation records it: bounded by default, whole-run when asked.

A sample is taken at the end of every physics substep (about 190 bytes each as a `Sample`:
100 substeps a second make 68 MB an hour). By default at most `DEFAULT_MAX_SAMPLES` are kept:
when that many have been recorded, every other one is dropped and from then on only every
second substep is sampled (then every fourth, ...), so the trajectory always covers the whole
run, at the finest spacing that fits. `max_samples=None` keeps every sample (a bounded run that
is plotted); `limit` keeps only the latest samples instead (a ring buffer). The distance
travelled is summed over every sample taken, so it does not depend on what is kept (a
`Simulation` sums it itself as it takes the samples, the same sum: its trajectory does not
measure).

Taking a sample is cheap on purpose (the simulation calls `append` with a plain tuple every
substep): the thinning and the distance are worked out later, on a chunk of samples at a time
(at most `CHUNK` waiting), with the same result as sample by sample.
"""

from __future__ import annotations

import itertools
from collections import deque
from collections.abc import Callable
from itertools import accumulate
from math import hypot
from operator import add, itemgetter, sub
from typing import NamedTuple

DEFAULT_MAX_SAMPLES = 100_000  # about 19 MB

#: Samples taken but not yet thinned, at most (a power of two: the simulation tests the
#: substep count against `CHUNK - 1`).
CHUNK = 1024

_X, _Y = itemgetter(1), itemgetter(2)

#: A sample as it is taken: ``(t_ms, x, y, theta, label)``, a `Sample` without its class.
RawSample = tuple[float, float, float, float, "str | None"]


class Sample(NamedTuple):
    """One trajectory sample: time (ms), pose, and the label the runner set (the active state)."""

    t_ms: float
    x: float
    y: float
    theta: float
    label: str | None = None


class Trajectory:
    """Samples of one run: the start, then one every `stride` substeps (see the module);
    with `measure` off, `settle` only thins and the caller sums the distance."""

    #: Take one sample (a `RawSample`); call `settle` at least every `CHUNK` samples.
    append: Callable[[RawSample], None]

    def __init__(self, start: Sample, *, limit: int | None = None,
                 max_samples: int | None = DEFAULT_MAX_SAMPLES, measure: bool = True) -> None:
        if limit is not None and limit < 1:
            raise ValueError(f"trajectory_limit must be at least 1, got {limit!r}")
        if max_samples is not None and max_samples < 2:
            raise ValueError(f"trajectory_max_samples must be at least 2, got {max_samples!r}")
        first: RawSample = (start.t_ms, start.x, start.y, start.theta, start.label)
        self._samples: deque[RawSample] = deque([first], limit)
        self._limit = limit
        self.max_samples = max_samples
        self.stride = 1  # substeps per kept sample
        self._skipped = 0  # samples taken since the last one kept
        self._last = first  # the latest sample settled
        self._distance = 0.0
        self._measure = measure  # whether `settle` sums the distance (`distance_mm`)
        self._waiting: list[RawSample] = []
        self.append = self._waiting.append

    def record(self, t_ms: float, x: float, y: float, theta: float,
               label: str | None = None) -> None:
        """Take the sample at the end of a substep (`append`, on separate values)."""
        self._waiting.append((t_ms, x, y, theta, label))
        if len(self._waiting) >= CHUNK:
            self.settle()

    def latest(self) -> RawSample:
        """The latest sample taken (the start before any)."""
        waiting = self._waiting
        return waiting[-1] if waiting else self._last

    def settle(self) -> None:
        """Thin the samples taken since the last call and add up their distance."""
        waiting = self._waiting
        if not waiting:
            return
        if self._measure:
            # The distance: hypot(x - last_x, y - last_y) of each sample, added in order
            # (the same sum as sample by sample), by C-level iterators, not a Python loop.
            xs = list(map(_X, waiting))
            ys = list(map(_Y, waiting))
            last = self._last
            steps = map(hypot, map(sub, xs, [last[1], *xs]), map(sub, ys, [last[2], *ys]))
            self._distance = deque(accumulate(steps, add, initial=self._distance), 1)[0]
        self._last = waiting[-1]
        self._keep(waiting)
        waiting.clear()

    def _keep(self, taken: list[RawSample]) -> None:
        """Keep every `stride`-th of `taken` (counting on from the last one kept), halving
        the kept ones and doubling the stride whenever `max_samples` are kept: what keeping
        them one by one does, a slice at a time."""
        kept, maximum = self._samples, self.max_samples
        position = self.stride - 1 - self._skipped  # index in `taken` of the next to keep
        last_kept = -1 - self._skipped  # index of the last one kept (before `taken`: < 0)
        while position < len(taken):
            stride = self.stride
            room = len(taken) if maximum is None else maximum - len(kept)  # >= 1
            chosen = taken[position:position + room * stride:stride]
            kept.extend(chosen)
            last_kept = position + (len(chosen) - 1) * stride
            if maximum is not None and len(kept) >= maximum:
                kept = self._samples = deque(itertools.islice(kept, 0, None, 2), self._limit)
                self.stride *= 2
            position = last_kept + self.stride
        self._skipped = len(taken) - 1 - last_kept

    @property
    def distance_mm(self) -> float:
        """How far the robot's centre has travelled: the sum of the straight lines between
        consecutive samples taken, kept or not (ValueError if it does not `measure`)."""
        if not self._measure:
            raise ValueError("this trajectory does not measure the distance")
        self.settle()
        return self._distance

    def samples(self) -> tuple[Sample, ...]:
        """The kept samples, ending with the latest one taken (even if it was not kept)."""
        self.settle()
        make = Sample._make
        samples = [make(sample) for sample in self._samples]
        if self._samples[-1] is not self._last:
            samples.append(make(self._last))
        return tuple(samples)
