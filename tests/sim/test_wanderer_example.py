"""The README's example, examples/wanderer.lrp, wanders the maze without going through walls."""

from __future__ import annotations

import math
from pathlib import Path

import lrp
from lrp.sim import Simulation

PROGRAM = Path(__file__).resolve().parents[2] / "examples" / "wanderer.lrp"


def test_wanderer_drives_backs_off_and_turns_in_the_maze():
    simulation = Simulation("maze")
    fired: list[str] = []
    interpreter = lrp.Interpreter(
        PROGRAM.read_text(), simulation.bindings(), simulation.clock, filename=PROGRAM.name,
        subscribers=[lambda r: fired.append(r.name) if r.kind == "transition" else None],
    )
    start = simulation.pose
    for _ in range(12_000):  # two minutes of simulated time
        interpreter.step()
        simulation.clock.advance(10)
    # no problems; a slow-block warning only says the machine's wall clock was loaded
    assert [n for n in interpreter.notifications if n.kind != "slow-block"] == []
    assert fired.count("t-turn") >= 3 and fired.count("t-go") >= 3
    end = simulation.pose
    assert math.hypot(end.x - start.x, end.y - start.y) > 300
    width, height = simulation.world.size
    radius = simulation.world.robot.body_radius
    assert radius <= end.x <= width - radius and radius <= end.y <= height - radius
