"""The numeric option types of the command line: finite numbers within stated bounds.

Every numeric option goes through one of these, so ``nan``, ``inf`` and out-of-range values
are click usage errors (one line, status 2) before anything runs, never a traceback later.
"""

from __future__ import annotations

import math
from typing import Any

import click

#: The longest delay between two steps (``--delay``), ms: one day.
MAX_DELAY_MS = 86_400_000.0
#: The longest run (``--duration``), s: about 31 years of interpreter time.
MAX_DURATION_S = 1e9
#: ``--block-timeout`` of ``lrp run`` and ``lrp edit``, ms (0 turns the watchdog off).
DEFAULT_BLOCK_TIMEOUT_MS = 2000.0
BLOCK_TIMEOUT_HELP = ("Interrupt any block busy longer than MS ms (lrp.sleep not counted); "
                      f"0 turns it off [default: {DEFAULT_BLOCK_TIMEOUT_MS:g}].")


def block_timeout(value: float) -> float | None:
    """The interpreter's `block_timeout_ms` for an option value (0: off)."""
    return None if value == 0 else value


#: ``--speed`` bounds: a thousand times slower than real time to a million times faster.
MIN_SPEED, MAX_SPEED = 1e-3, 1e6


class FiniteFloat(click.FloatRange):
    """A float in a range that must also be finite: ``nan`` and ``inf`` are refused."""

    name = "number"

    def convert(self, value: Any, param: click.Parameter | None,
                ctx: click.Context | None) -> Any:
        number = click.FLOAT.convert(value, param, ctx)
        if not math.isfinite(number):
            self.fail(f"expected a finite number, got {value!r}", param, ctx)
        return super().convert(number, param, ctx)


def parse_speed(ctx: click.Context, param: click.Parameter, value: str | None) -> float | None:
    """``--speed``: a real-time factor within bounds, or ``max`` (no pacing, as infinity)."""
    if value is None:
        return None
    if value.strip().lower() == "max":
        return math.inf
    try:
        speed = float(value)
    except ValueError:
        speed = math.nan
    if not MIN_SPEED <= speed <= MAX_SPEED:
        raise click.BadParameter(
            f"expected a number from {MIN_SPEED:g} to {MAX_SPEED:g}, or 'max', got {value!r}"
        )
    return speed
