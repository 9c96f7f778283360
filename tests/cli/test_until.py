"""``--until`` accepts only state paths the program's structure can produce, with the
closest one as a suggestion (issue 6: ``follower/moving/lookalgo/lookleft`` was accepted
and never matched, since `lookalgo` is spawned in `looking`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from lrp import parse
from lrp.cli.until import until_problem

from .helpers import invoke

FOLLOWER = (Path(__file__).resolve().parents[2] / "examples" / "line_follower.lrp").read_text()
SHARED = """\
(machine helper (state idle) (state busy))
(machine outer
  (state s (onentry (spawn helper idle)))
  (state t))
(spawn outer s)
"""


@pytest.mark.parametrize(("path", "problem"), [
    ("follower/moving/lookalgo/lookleft",
     "no machine 'lookalgo' runs in state 'follower/moving' "
     "(did you mean 'follower/looking/lookalgo/lookleft'?)"),
    ("lookalgo/lookleft",
     "no machine 'lookalgo' runs at top level "
     "(did you mean 'follower/looking/lookalgo/lookleft'?)"),
    ("follower/end/lookalgo/returnleft",
     "no machine 'lookalgo' runs in state 'follower/end' "
     "(did you mean 'follower/looking/lookalgo/returnleft'?)"),
    ("follower/lookin", "machine 'follower' has no state 'lookin' (did you mean 'looking'?)"),
    ("follower/looking/lookalgo/zzz",
     "machine 'lookalgo' has no state 'zzz'; its states: lookleft, returnleft, lookright, "
     "returnright"),
    ("folower/looking", "no machine 'folower' runs at top level (did you mean "
                        "'follower/looking'?)"),
])
def test_paths_the_structure_cannot_produce_are_refused(path, problem):
    assert until_problem(parse(FOLLOWER, "f.lrp"), path) == problem


@pytest.mark.parametrize("path", [
    "follower/looking/lookalgo/lookleft", "follower/end", "follower/bumpturn",
])
def test_paths_the_structure_produces_are_accepted(path):
    assert until_problem(parse(FOLLOWER, "f.lrp"), path) is None


def test_a_top_level_machine_spawned_in_a_state_nests_under_it():
    program = parse(SHARED, "s.lrp")
    assert until_problem(program, "outer/s/helper/busy") is None
    assert until_problem(program, "helper/busy") == (
        "no machine 'helper' runs at top level (did you mean 'outer/s/helper/busy'?)"
    )
    assert until_problem(program, "outer/t/helper/busy") == (
        "no machine 'helper' runs in state 'outer/t' (did you mean 'outer/s/helper/busy'?)"
    )


def test_a_self_spawning_machine_still_gets_a_bounded_answer():
    program = parse("(machine m (state a (onentry (spawn m a))) (state b))\n(spawn m a)\n")
    assert until_problem(program, "m/a/m/a/m/b") is None
    assert "no machine 'q' runs in state 'm/a/m/a'" in until_problem(program, "m/a/m/a/q/b")


def test_the_cli_refuses_it_with_one_line_and_status_2(write):
    result = invoke("run", write(FOLLOWER, "line_follower.lrp"), "--clock", "manual",
                    "--until", "follower/moving/lookalgo/lookleft")
    assert result.exit_code == 2
    assert result.stderr.splitlines() == [
        "error: Invalid value for '--until': no machine 'lookalgo' runs in state "
        "'follower/moving' (did you mean 'follower/looking/lookalgo/lookleft'?) "
        "(see 'main run --help')"
    ]


def test_with_watch_it_only_warns(write):
    result = invoke("run", write(FOLLOWER, "line_follower.lrp"), "--clock", "manual",
                    "--ticks", "1", "--watch", "--until", "follower/moving/lookalgo/lookleft")
    assert result.exit_code == 0
    assert result.stderr.startswith("warning: --until: no machine 'lookalgo' runs in state")
