"""`lrp edit` on a program that imports modules: it runs linked, and a module saved on disk
is a live update of the whole program (issue 11, Modules, Live)."""

from __future__ import annotations

import shutil
import signal

from .helpers import ROOT, start_server

EXAMPLE = ROOT / "examples" / "modules"


def _leg_states(message):
    return next((m["states"] for m in message["machines"] if m["name"] == "leg"), [])


def test_a_module_saved_on_disk_is_a_live_update_of_the_program(tmp_path):
    for name in ("squaredance.lrp", "movements.lrp"):
        shutil.copy(EXAMPLE / name, tmp_path / name)
    program_file = tmp_path / "squaredance.lrp"
    original = program_file.read_text()
    server = start_server(program_file, "--sim", "line")
    try:
        page = server.page()
        assert page.hello["text"] == original  # the page edits FILE, not the module
        page.until(lambda m: m["type"] == "state"
                   and any(i["machine"] == "leg" for i in m.get("instances", [])),
                   "the imported machine leg running")
        movements = tmp_path / "movements.lrp"
        text = movements.read_text()
        done = "(state done (onentry [legs += 1]))"
        assert done in text
        movements.write_text(text.replace(done, done + "\n  (state resting)"))
        update = page.of("update", applied=True)
        assert update["restarted"] is False
        program = page.until(lambda m: m["type"] == "program" and "resting" in
                             [s["name"] for s in _leg_states(m)], "the new structure")
        assert program["program_version"] == update["program_version"]
        # the notification may come before the update it announces
        page.seen_or_until(lambda m: m["type"] == "notifications" and any(
            "movements.lrp changed on disk" in item["message"] for item in m["items"]),
            "the module change notified")
        movements.write_text("(export leg)\n(machine leg (state s)\n")  # unbalanced
        broken = page.until(lambda m: m["type"] == "check" and not m["ok"], "the module's error")
        [diagnostic] = broken["diagnostics"]
        assert diagnostic["line"] == 1 and "movements.lrp:" in diagnostic["message"]
        assert page.of("state")["program_version"] == update["program_version"]  # still runs
        page.close()
    finally:
        assert server.stop(signal.SIGTERM) == 0
    assert program_file.read_text() == original  # the module's save is not FILE's edit
