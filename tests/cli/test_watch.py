"""lrp run --watch's file watcher delivers every save, even one watchfiles drops."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from lrp.cli.watch import FileWatcher

TEXT = "(machine m (state a))\n(spawn m a)\n"


def save(path: Path, text: str) -> None:
    """As editors save: a temporary file renamed over the original."""
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(text)
    os.replace(temporary, path)


def test_a_save_whose_change_watchfiles_drops_is_still_delivered(tmp_path):
    """watchfiles clears its pending changes when its wait times out, so a change recorded
    just then is lost (under load it happens); here the filter drops every change on
    purpose, so only the check at each time-out can deliver the saves."""
    path = tmp_path / "main.lrp"
    path.write_text(TEXT)
    watcher = FileWatcher(str(path), TEXT)

    def drop_everything(change: Any, name: str) -> bool:
        return False  # as if the change had been cleared before it was yielded

    watcher._matches = drop_everything  # type: ignore[method-assign]
    assert watcher.start()
    try:
        save(path, TEXT.replace("(state a)", "(state a) (state b)"))
        edit = watcher.edits.get(timeout=30)
        assert edit.text is not None and "(state b)" in edit.text
        path.touch()  # the same text again: no edit
        save(path, TEXT.replace("(state a)", "(state c)"))
        edit = watcher.edits.get(timeout=30)
        assert edit.text is not None and "(state c)" in edit.text
    finally:
        watcher.close()
