"""The robot's trajectory as a simulation records it: bounded by default, whole-run when asked.

A sample is taken at the end of every physics substep (about 190 bytes each: 100 substeps a
second make 68 MB an hour). By default at most `DEFAULT_MAX_SAMPLES` are kept: when that many
have been recorded, every other one is dropped and from then on only every second substep is
sampled (then every fourth, ...), so the trajectory always covers the whole run, at the finest
spacing that fits. `max_samples=None` keeps every sample (a bounded run that is plotted);
`limit` keeps only the latest samples instead (a ring buffer). The distance travelled is
summed as samples are taken, so it does not depend on what is kept.
"""

from __future__ import annotations

import itertools
from collections import deque
from math import hypot
from typing import NamedTuple

DEFAULT_MAX_SAMPLES = 100_000  # about 19 MB

#: `tuple.__new__`, looked up once: a sample is made every substep.
_new_tuple = tuple.__new__


class Sample(NamedTuple):
    """One trajectory sample: time (ms), pose, and the label the runner set (the active state)."""

    t_ms: float
    x: float
    y: float
    theta: float
    label: str | None = None


class Trajectory:
    """Samples of one run: the start, then one every `stride` substeps (see the module)."""

    def __init__(self, start: Sample, *, limit: int | None = None,
                 max_samples: int | None = DEFAULT_MAX_SAMPLES) -> None:
        if limit is not None and limit < 1:
            raise ValueError(f"trajectory_limit must be at least 1, got {limit!r}")
        if max_samples is not None and max_samples < 2:
            raise ValueError(f"trajectory_max_samples must be at least 2, got {max_samples!r}")
        self._samples: deque[Sample] = deque([start], limit)
        self._limit = limit
        self.max_samples = max_samples
        self.stride = 1  # substeps per kept sample
        self._skipped = 0
        self._last = start  # the latest sample taken, kept or not
        self.distance_mm = 0.0

    def record(self, t_ms: float, x: float, y: float, theta: float,
               label: str | None = None) -> None:
        """The sample at the end of a substep (called every substep: takes plain values)."""
        last = self._last
        self.distance_mm += hypot(x - last[1], y - last[2])
        sample: Sample = _new_tuple(Sample, (t_ms, x, y, theta, label))
        self._last = sample
        skipped = self._skipped + 1
        if skipped < self.stride:
            self._skipped = skipped
            return
        self._skipped = 0
        samples = self._samples
        samples.append(sample)
        if self.max_samples is not None and len(samples) >= self.max_samples:
            self._samples = deque(itertools.islice(samples, 0, None, 2), self._limit)
            self.stride *= 2

    def samples(self) -> tuple[Sample, ...]:
        """The kept samples, ending with the latest one taken (even if it was not kept)."""
        if self._samples[-1] is self._last:
            return tuple(self._samples)
        return (*self._samples, self._last)
