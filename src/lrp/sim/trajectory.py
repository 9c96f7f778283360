"""The robot's trajectory as a simulation records it: bounded by default, whole-run when asked.

A sample is taken at the end of every physics substep. By default at most
`DEFAULT_MAX_SAMPLES` are kept: when that many have been recorded, every other one is dropped
and from then on only every second substep is sampled (then every fourth, ...), so the
trajectory always covers the whole run, at the finest spacing that fits.
`max_samples=None` keeps every sample (a bounded run that is plotted); `limit` keeps only the
latest samples instead (a ring buffer). The distance travelled is summed over every sample
taken, so it does not depend on what is kept (a `Simulation` sums it itself as it takes the
samples, the same sum: its trajectory does not measure).

Taking a sample is cheap on purpose, since the simulation takes one every substep: `take`
adds its four floats ``(t_ms, x, y, theta)`` to a flat list of floats (the list's own
``extend``), and its label is the one set last (`relabel`, which notes where the label
changed). No object is kept per sample, only the floats (about 130 bytes a kept sample, in
flat lists of floats and a list of labels): the garbage collector has nothing new to track.
The thinning and the distance are worked out later, on a chunk of samples at a time (at most
`CHUNK` waiting), with the same result as sample by sample.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from itertools import accumulate, repeat
from math import hypot
from operator import add, sub
from typing import NamedTuple

DEFAULT_MAX_SAMPLES = 100_000  # about 12 MB

#: Samples taken but not yet thinned, at most (a power of two: the simulation tests the
#: substep count against it).
CHUNK = 1024

#: A sample as it is taken: ``(t_ms, x, y, theta, label)``, a `Sample` without its class.
RawSample = tuple[float, float, float, float, "str | None"]


class Sample(NamedTuple):
    """One trajectory sample: time (ms), pose, and the label the runner set (the active state)."""

    t_ms: float
    x: float
    y: float
    theta: float
    label: str | None = None


def _every(floats: list[float], start: int, end: int, stride: int) -> list[float]:
    """The floats of every `stride`-th sample of `floats` (four a sample), from sample
    `start` up to `end` (not included)."""
    if stride == 1:
        return floats[4 * start:4 * end]
    picked = [0.0] * (4 * len(range(start, end, stride)))
    for column in range(4):
        picked[column::4] = floats[4 * start + column:4 * end:4 * stride]
    return picked


class Trajectory:
    """Samples of one run: the start, then one every `stride` substeps (see the module);
    with `measure` off, `settle` only thins and the caller sums the distance."""

    #: Take one sample, ``(t_ms, x, y, theta)`` (its label is the one `relabel` set last):
    #: the waiting floats' own ``extend``. Call `settle` at least every `CHUNK` samples.
    take: Callable[[tuple[float, float, float, float]], None]

    def __init__(self, start: Sample, *, limit: int | None = None,
                 max_samples: int | None = DEFAULT_MAX_SAMPLES, measure: bool = True) -> None:
        if limit is not None and limit < 1:
            raise ValueError(f"trajectory_limit must be at least 1, got {limit!r}")
        if max_samples is not None and max_samples < 2:
            raise ValueError(f"trajectory_max_samples must be at least 2, got {max_samples!r}")
        # The kept samples: their floats, four a sample (t_ms, x, y, theta) in one flat list,
        # and their labels. With a `limit`, up to twice as many are held (the oldest are
        # dropped in bulk, not a few every chunk); only the latest `limit` count.
        self._kept: list[float] = [start.t_ms, start.x, start.y, start.theta]
        self._kept_labels: list[str | None] = [start.label]
        self._limit = limit
        self.max_samples = max_samples
        self.stride = 1  # substeps per kept sample
        self._skipped = 0  # samples taken since the last one kept
        self._last: RawSample = (start.t_ms, start.x, start.y, start.theta, start.label)
        self._last_kept = True  # whether the latest sample settled ends the kept ones
        self._distance = 0.0
        self._measure = measure  # whether `settle` sums the distance (`distance_mm`)
        # The samples taken since the last `settle`: their floats, four a sample, the label
        # of the first of them and where the label changed since: (sample index, label).
        self._waiting: list[float] = []
        self._first_label: str | None = None
        self._relabelled: list[tuple[int, str | None]] = []
        self._label: str | None = None  # the label of the samples taken from now on
        self.take = self._waiting.extend

    def relabel(self, label: str | None) -> None:
        """Label the samples taken from now on."""
        if label is not self._label:
            self._relabelled.append((len(self._waiting) >> 2, label))
            self._label = label

    def record(self, t_ms: float, x: float, y: float, theta: float,
               label: str | None = None) -> None:
        """Take the sample at the end of a substep, with its label; settles every `CHUNK`."""
        if label is not self._label:
            self.relabel(label)
        self._waiting.extend((t_ms, x, y, theta))
        if len(self._waiting) >= 4 * CHUNK:
            self.settle()

    def append(self, sample: RawSample) -> None:
        """Take one sample given as a `RawSample` (`record`)."""
        self.record(*sample)

    def latest(self) -> RawSample:
        """The latest sample taken (the start before any)."""
        waiting = self._waiting
        if not waiting:
            return self._last
        count, label = len(waiting) >> 2, self._first_label
        for at, new_label in self._relabelled:
            if at >= count:
                break
            label = new_label
        return (*waiting[-4:], label)  # type: ignore[return-value]

    def _labels(self, count: int) -> list[str | None]:
        """The labels of the first `count` samples waiting."""
        labels: list[str | None] = []
        label, start = self._first_label, 0
        for at, new_label in self._relabelled:
            if at >= count:
                break
            labels.extend(repeat(label, at - start))
            label, start = new_label, at
        labels.extend(repeat(label, count - start))
        return labels

    def settle(self) -> None:
        """Thin the samples taken since the last call and add up their distance."""
        waiting = self._waiting
        if not waiting:
            if self._relabelled:
                self._first_label = self._label
                self._relabelled.clear()
            return
        count = len(waiting) >> 2
        labels = self._labels(count)
        if self._measure:
            # The distance: hypot(x - last_x, y - last_y) of each sample, added in order
            # (the same sum as sample by sample), by C-level iterators, not a Python loop.
            xs = waiting[1::4]
            ys = waiting[2::4]
            last = self._last
            steps = map(hypot, map(sub, xs, [last[1], *xs]), map(sub, ys, [last[2], *ys]))
            self._distance = deque(accumulate(steps, add, initial=self._distance), 1)[0]
        self._last = (*waiting[-4:], labels[-1])  # type: ignore[assignment]
        self._keep(waiting, labels)
        waiting.clear()
        self._first_label = self._label
        self._relabelled.clear()

    def _keep(self, taken: list[float], labels: list[str | None]) -> None:
        """Keep every `stride`-th of the samples `taken` (their floats, four a sample, and
        their `labels`), counting on from the last one kept, halving the kept ones and
        doubling the stride whenever `max_samples` are kept: what keeping them one by one
        does, a slice at a time."""
        kept, kept_labels, maximum, limit = self._kept, self._kept_labels, self.max_samples, \
            self._limit
        count = len(labels)
        position = self.stride - 1 - self._skipped  # index in `taken` of the next to keep
        last_kept = -1 - self._skipped  # index of the last one kept (before `taken`: < 0)
        while position < count:
            stride = self.stride
            size = len(kept_labels) if limit is None else min(len(kept_labels), limit)
            room = count if maximum is None else maximum - size  # >= 1
            end = min(position + room * stride, count)
            chosen = labels[position:end:stride]
            kept += _every(taken, position, end, stride)
            kept_labels += chosen
            self._last_kept = True
            last_kept = position + (len(chosen) - 1) * stride
            if limit is not None and len(kept_labels) >= 2 * limit:  # drop the oldest
                del kept[:4 * (len(kept_labels) - limit)]
                del kept_labels[:len(kept_labels) - limit]
            size += len(chosen)
            if limit is not None and size > limit:
                size = limit
            if maximum is not None and size >= maximum:  # (so no more are held than count)
                self._last_kept = len(kept_labels) % 2 == 1  # (is its index even?)
                kept = self._kept = _every(kept, 0, len(kept_labels), 2)
                kept_labels = self._kept_labels = kept_labels[::2]
                self.stride *= 2
            position = last_kept + self.stride
        self._skipped = count - 1 - last_kept
        if self._skipped:
            self._last_kept = False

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
        kept, labels = self._kept, self._kept_labels
        if self._limit is not None and len(labels) > self._limit:
            kept, labels = kept[-4 * self._limit:], labels[-self._limit:]
        samples = list(map(Sample, kept[0::4], kept[1::4], kept[2::4], kept[3::4], labels))
        if not self._last_kept:
            samples.append(Sample._make(self._last))
        return tuple(samples)
