"""``lrp run --watch`` applies saved edits through the one run loop's `Runner.update`, as
`lrp edit` does (issue 8: one run loop, not two): numbered, published, held for the log."""

from __future__ import annotations

import queue

import lrp
from lrp.cli.report import InOrder, Tally
from lrp.cli.runner import Limits, make_runner, no_pacing
from lrp.cli.watch import Edit
from lrp.runtime.backend import HeadlessBackend
from lrp.runtime.records import UpdateResult

FIRST = "(machine m (state a))\n(spawn m a)\n"
SECOND = FIRST + "(machine n (state b))\n(spawn n b)\n"


def run(*edits: Edit) -> tuple[lrp.runtime.runner.Runner, list[object]]:
    seen: list[object] = []
    outputs = InOrder([seen.append])
    pending: queue.Queue[Edit] = queue.Queue()
    for edit in edits:
        pending.put(edit)
    runner = make_runner(lrp.parse(FIRST, "p.lrp"), HeadlessBackend(manual=True),
                         [outputs], step_ms=10.0, pacer=no_pacing(), limits=Limits(ticks=3),
                         tally=Tally(), edits=pending, holding=outputs.holding)
    runner.run()
    return runner, seen


def test_saved_edits_are_the_runners_numbered_updates():
    broken = Edit("(machine m (state a)\n")  # a save with a syntax error: refused
    linked = Edit(SECOND, program=lrp.parse(SECOND, "p.lrp"))
    runner, seen = run(Edit(SECOND), broken, linked)
    view = runner.view()
    assert runner.last_update_number == view.last_update_number == 3
    assert view.run is not None and sorted(view.run.active_states()) == ["m/a", "n/b"]
    updates = [r for r in seen if isinstance(r, UpdateResult)]
    assert [u.applied for u in updates] == [True, False, True]


def test_a_saved_edit_is_printed_before_the_records_it_caused():
    _, seen = run(Edit(SECOND))
    kinds = [getattr(r, "kind", type(r).__name__) for r in seen]
    update = next(i for i, r in enumerate(seen) if isinstance(r, UpdateResult))
    assert kinds[update + 1:update + 3] == ["spawn", "enter"]
