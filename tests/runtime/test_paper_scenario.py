"""Section 3 of the paper, replayed: live programming of the looking behaviour.

The line follower runs against a scripted robot while its `lookalgo` machine is written edit
by edit, as the paper tells it. After each edit the test asserts whether the interpreter
restarted and which states are active, under both update policies: `paper` restarts the
program at edit 3, `local` re-enters the active state only. As in the paper's story, the
robot starts in `moving` (``(spawn follower moving)``): it goes forward until it leaves the
line.
"""

from __future__ import annotations

import pytest

from lrp import NotificationKind as Kind

from .helpers import only

HEAD = """
(var lightthresh := [128]) (var maxlook := [{maxlook}])
(var step := [1]) (var back := [10]) (var turn := [100])
(machine follower
  (state moving (running [motors.forward(step)]))
  (on outofline moving -> looking t-looking)
  (on intheline looking -> moving t-moving)
  (event outofline [light.read() > lightthresh + 10])
  (event intheline [light.read() < lightthresh - 10])
  (state looking{looking})
  (var nobump := [True])
  (event bumping [bumper.is_pressed() and nobump])
  (event ending [bumper.is_pressed() and not nobump])
  (on bumping *-> bumpturn t-bumpturn)
  (on ending *-> end t-end)
  (state bumpturn
    (onentry [
      motors.backward(back)
      rightmotor.backward(turn)
      leftmotor.forward(turn)
      nobump = False
      lrp.sleep(2)]))
  (eps bumpturn -> looking t-bumplook)
  (state end))
(spawn follower moving)
"""

LEFT = """
      (state lookleft (running [rightmotor.forward(step)]))
      (state returnleft (running [rightmotor.backward(step)]))"""
RIGHT = """
      (state lookright (running [leftmotor.forward(step)]))
      (state returnright (running [leftmotor.backward(step)]){onexit})"""
LEFT_TIMEOUTS = """
      (var time := [maxlook])
      (ontime time lookleft -> returnleft t-returnleft)
      (ontime time returnleft -> lookright t-lookright)"""
RIGHT_TIMEOUTS = """
      (ontime time lookright -> returnright t-returnright)
      (ontime time returnright -> lookleft t-lookleft)"""
SPAWN = "\n    (onentry (spawn lookalgo lookleft))"
ONEXIT = "\n        (onexit [time = time * 2])"


def program(*, machine: bool = False, left: bool = False, spawn: bool = False,
            right: bool = False, maxlook: int = 100, onexit: bool = False) -> str:
    looking = ""
    if machine:
        body = ""
        if left:
            body += LEFT
        if right:
            body += RIGHT.format(onexit=ONEXIT if onexit else "")
        if left:
            body += LEFT_TIMEOUTS
        if right:
            body += RIGHT_TIMEOUTS
        looking = f"\n    (machine lookalgo{body})"
        if spawn:
            looking += SPAWN
    return HEAD.format(maxlook=maxlook, looking=looking)


LOOKALGO = "follower/looking/lookalgo"


@pytest.mark.parametrize("policy", ["paper", "local"])
def test_paper_section_3_scenario(make, robot, clock, policy):
    light = robot.light
    it = make(program(), update_policy=policy, **robot.bindings())

    # The robot starts on the line and goes forward until it leaves it; looking does nothing.
    assert it.active_states() == ["follower/moving"]
    light.value = light.ON_LINE
    it.step()
    assert robot.take_commands() == [("motors", "forward", 1)]
    light.value = light.OFF_LINE
    it.step()
    assert it.active_states() == ["follower/looking"]
    assert it.last_transition("follower") == "t-looking"
    for _ in range(5):
        clock.advance(10)
        it.step()
    assert robot.take_commands() == []  # frozen
    assert it.active_states() == ["follower/looking"]

    # 1. An empty nested machine lookalgo is added: an addition, so the run continues.
    result = it.update(program(machine=True))
    assert result.applied and not result.restarted
    assert result.added == ("machine follower/looking/lookalgo",)
    assert it.active_states() == ["follower/looking"]

    # 2. lookleft and returnleft and their timeouts (lines 11, 12, 16-18): more additions.
    result = it.update(program(machine=True, left=True))
    assert not result.restarted
    assert "state follower/looking/lookalgo/lookleft" in result.added
    assert "var follower/looking/lookalgo:time" in result.added
    assert it.active_states() == ["follower/looking"]  # lookalgo is not spawned yet

    # 3. The spawn in looking's onentry changes the active state. The paper restarts the
    # interpreter; the local policy re-enters `looking` only, which spawns lookalgo at once.
    result = it.update(program(machine=True, left=True, spawn=True))
    assert result.restarted
    assert result.reason == "the onentry of active state 'follower/looking' changed"
    assert result.changed == ("state follower/looking",)
    if policy == "paper":
        assert result.restarts == [("", "program", result.reason)]
        assert it.active_states() == ["follower/moving"]
        it.step()  # still out of the line: moving briefly, then looking, sweeping left
    else:
        assert result.restarts == [("follower", "reentered", result.reason)]
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/lookleft"]
    it.step()
    assert robot.take_commands() == [("rightmotor", "forward", 1)]
    light.value = light.ON_LINE  # the left sweep finds the line
    it.step()
    assert it.active_states() == ["follower/moving"]
    assert it.last_transition("follower") == "t-moving"

    # The line is lost on the other side: the left sweep times out, then returnleft has no way
    # out, because t-lookright names a state that does not exist yet (section 4.2).
    light.value = light.OFF_LINE
    it.step()
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/lookleft"]
    clock.advance(100)
    it.step()
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/returnleft"]
    for _ in range(10):
        clock.advance(50)
        it.step()
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/returnleft"]
    assert "unknown state 'lookright'" in only(it, Kind.MISSING_STATE).message
    assert ("rightmotor", "backward", 1) in robot.take_commands()  # it never stops returning

    # 4. Paused, the programmer adds lookright and returnright (without line 15's onexit).
    it.pause()
    result = it.update(program(machine=True, left=True, spawn=True, right=True))
    assert not result.restarted
    assert set(result.added) == {
        f"state {LOOKALGO}/lookright", f"state {LOOKALGO}/returnright",
        "transition follower/looking/lookalgo (ontime time lookright -> returnright "
        "t-returnright)",
        "transition follower/looking/lookalgo (ontime time returnright -> lookleft t-lookleft)",
    }
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/returnleft"]
    it.resume()
    it.step()  # returnleft's timeout has long passed: on to the right
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/lookright"]
    it.step()
    assert robot.take_commands()[-1] == ("leftmotor", "forward", 1)
    light.value = light.ON_LINE  # the right sweep finds the line
    it.step()
    assert it.active_states() == ["follower/moving"]

    # The line curves too much: the robot sweeps left and right endlessly.
    light.value = light.OFF_LINE
    it.step()
    sweep = []
    for _ in range(8):
        clock.advance(100)
        it.step()
        sweep.append(it.active_states()[-1].rsplit("/", 1)[1])
    assert sweep == ["returnleft", "lookright", "returnright", "lookleft"] * 2

    # 5. maxlook goes from 100 to 300: the global is reset, the sweep breadth in the running
    # lookalgo stays, as `time` merely uses maxlook; the next looking spawn uses 300.
    result = it.update(program(machine=True, left=True, spawn=True, right=True, maxlook=300))
    assert not result.restarted
    assert result.changed == ("var maxlook",)
    assert it.variables()["maxlook"] == 300
    assert it.variables(LOOKALGO) == {"time": 100}
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/lookleft"]
    light.value = light.ON_LINE
    it.step()
    light.value = light.OFF_LINE
    it.step()
    assert it.variables(LOOKALGO) == {"time": 300}

    # 6. The onexit of returnright doubles the sweep each round: hot-swapped, no restart,
    # even while returnright is the active state.
    for _ in range(3):
        clock.advance(300)
        it.step()
    assert it.active_states()[-1] == f"{LOOKALGO}/returnright"
    result = it.update(program(machine=True, left=True, spawn=True, right=True, maxlook=300,
                               onexit=True))
    assert not result.restarted
    assert result.changed == (f"state {LOOKALGO}/returnright",)
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/returnright"]
    clock.advance(300)
    it.step()
    assert it.active_states()[-1] == f"{LOOKALGO}/lookleft"
    assert it.variables(LOOKALGO) == {"time": 600}
    assert it.last_transition(LOOKALGO) == "t-lookleft"


def test_paper_section_2_bump_turns_around_then_the_second_bump_ends(make, robot, clock):
    it = make(program(machine=True, left=True, spawn=True, right=True, onexit=True),
              **robot.bindings())
    light, bumper = robot.light, robot.bumper
    light.value = light.ON_LINE
    it.step()
    robot.take_commands()
    bumper.pressed = True
    it.step()
    assert it.active_states() == ["follower/bumpturn"]
    assert robot.take_commands() == [
        ("motors", "backward", 10), ("rightmotor", "backward", 100), ("leftmotor", "forward", 100),
    ]
    assert clock.now() == 2000.0  # lrp.sleep(2) blocked the interpreter for 2 s
    assert it.variables("follower") == {"nobump": False}
    bumper.pressed = False
    it.step()
    assert it.active_states() == ["follower/looking", f"{LOOKALGO}/lookleft"]
    assert it.last_transition("follower") == "t-bumplook"
    it.step()
    assert it.active_states() == ["follower/moving"]
    bumper.pressed = True
    it.step()
    assert it.active_states() == ["follower/end"]
    assert it.last_transition("follower") == "t-end"
