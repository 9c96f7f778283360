"""examples/modules: the squaredance program drives a square with the movements module."""

from __future__ import annotations

import math
from pathlib import Path

import lrp
from lrp.language.modules import load
from lrp.sim import Simulation

PROGRAM = Path(__file__).resolve().parents[2] / "examples" / "modules" / "squaredance.lrp"


def test_squaredance_draws_its_square_with_the_moves_of_the_module():
    program = load(str(PROGRAM))
    assert [m.filename for m in program.modules] == [str(PROGRAM.with_name("movements.lrp"))]
    simulation = Simulation("line")
    corners: list[lrp.Record] = []
    interpreter = lrp.Interpreter(
        program, simulation.bindings(), simulation.clock, filename=str(PROGRAM),
        subscribers=[lambda r: corners.append(simulation.pose)
                     if getattr(r, "name", None) == "t-next" else None],
    )
    start = simulation.pose
    for _ in range(3000):  # 30 s of simulated time; the square takes about 15
        interpreter.step()
        simulation.clock.advance(10)
        if interpreter.active_states() == ["dance/finished"]:
            break
    assert interpreter.active_states() == ["dance/finished"]
    # no errors (a slow-block warning may come from a loaded machine's wall clock)
    assert [n for n in interpreter.notifications if n.severity == "error"] == []
    assert interpreter.variables()["legs"] == 4
    side = interpreter.variables()["side"]
    heading = start.theta
    x, y = start.x, start.y
    for corner in corners:  # each leg: `side` mm ahead, then a quarter turn left
        x, y = x + side * math.cos(heading), y + side * math.sin(heading)
        heading += math.pi / 2
        assert math.hypot(corner.x - x, corner.y - y) < 5, (corner, x, y)
        assert abs(corner.theta - heading) < 0.05
    assert len(corners) == 4
    end = simulation.pose
    assert math.hypot(end.x - start.x, end.y - start.y) < 5  # back where it started
    path = simulation.trajectory()
    xs, ys = [p.x for p in path], [p.y for p in path]
    assert side - 5 < max(xs) - min(xs) < side + 5  # the drawn path spans the square
    assert side - 5 < max(ys) - min(ys) < side + 5
