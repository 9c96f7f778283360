"""lrp run --watch follows the modules a program imports: saving one is a live update."""

from __future__ import annotations

from lrp.cli.watch import Edit, FileWatcher
from lrp.language.modules import load

MODULE = "(export blink)\n(var period := [100])\n(machine blink (state on) (state off)\n" \
         "  (ontime period on -> off) (ontime period off -> on))\n"
MAIN = "(import 'parts/blink.lrp')\n(spawn blink on)\n"


def next_edit(watcher: FileWatcher) -> Edit:
    return watcher.edits.get(timeout=30)


def test_saving_an_imported_module_sends_the_relinked_program(tmp_path):
    (tmp_path / "parts").mkdir()
    module, main = tmp_path / "parts" / "blink.lrp", tmp_path / "main.lrp"
    module.write_text(MODULE)
    main.write_text(MAIN)
    program = load(str(main))
    watcher = FileWatcher(str(main), MAIN, [m.filename for m in program.modules])
    assert watcher.start()
    try:
        module.write_text(MODULE.replace("[100]", "[250]"))
        edit = next_edit(watcher)
        assert edit.program is not None and edit.text == MAIN
        [period] = [v for v in edit.program.variables if v.name == "period"]
        assert period.init.text == "250"
        assert period.span.file == str(module)
        module.write_text(MODULE.replace("(state off)", "(stat off)"))
        edit = next_edit(watcher)
        assert edit.program is None and edit.problem is not None
        assert edit.problem.startswith(f"update not applied: {module}:3:")
        main.write_text(MAIN + "; a comment\n")
        edit = next_edit(watcher)
        assert edit.problem is not None and f"{module}:3:" in edit.problem  # still broken
    finally:
        watcher.close()
