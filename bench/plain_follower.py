"""The paper's line follower written by hand in plain Python: the in-run baseline that
`interpreter_bench.py` compares the interpreter's step with.

The same machine as examples/line_follower.lrp, with the same device calls per step and the
same order of checks (the state's own transitions, then the wildcards; then the running
action, then the nested lookalgo machine with its timeouts), but no interpreter: a state is
a string, a timeout a subtraction.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

LIGHTTHRESH, MAXLOOK, STEP, BACK, TURN = 128, 100, 1, 10, 100
NEXT_LOOK = {"lookleft": "returnleft", "returnleft": "lookright",
             "lookright": "returnright", "returnright": "lookleft"}


class PlainFollower:
    """`step()` does what one interpretation step of the line follower does."""

    def __init__(self, devices: dict[str, Any], now: Callable[[], float],
                 sleep: Callable[[float], None]) -> None:
        self.light = devices["light"]
        self.bumper = devices["bumper"]
        self.motors = devices["motors"]
        self.left = devices["leftmotor"]
        self.right = devices["rightmotor"]
        self.now = now
        self.sleep = sleep
        self.nobump = True
        self.state = "looking"
        self._enter_looking()

    def _enter_looking(self) -> None:
        self.state = "looking"
        self.look = "lookleft"
        self.time = MAXLOOK
        self.look_since = self.now()

    def step(self) -> None:
        state = self.state
        if state == "moving":
            if self.light.read() > LIGHTTHRESH + 10:
                self._enter_looking()
                return
        elif state == "looking":
            if self.light.read() < LIGHTTHRESH - 10:
                self.state = "moving"
                return
        elif state == "bumpturn":
            self._enter_looking()  # the eps transition t-bumplook
            return
        if state != "end":
            if self.bumper.is_pressed() and self.nobump:
                self.state = "bumpturn"
                self.motors.backward(BACK)
                self.right.backward(TURN)
                self.left.forward(TURN)
                self.nobump = False
                self.sleep(2000)
                return
            if self.bumper.is_pressed() and not self.nobump:
                self.state = "end"
                return
        if state == "moving":
            self.motors.forward(STEP)
        elif state == "looking":
            look = self.look
            if self.now() - self.look_since >= self.time:
                if look == "returnright":
                    self.time = self.time * 2
                self.look = NEXT_LOOK[look]
                self.look_since = self.now()
                return
            if look == "lookleft":
                self.right.forward(STEP)
            elif look == "returnleft":
                self.right.backward(STEP)
            elif look == "lookright":
                self.left.forward(STEP)
            else:
                self.left.backward(STEP)
