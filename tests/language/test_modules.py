"""Modules: (import 'path.lrp') and (export ...), linked into one program; every error names
the right file and place; spans know their file; live updates through a module edit."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import lrp
from lrp.language.check import check
from lrp.language.diff import diff, elements
from lrp.language.errors import Codes
from lrp.language.modules import link, load

MOVES = """; a module
(export walk)
(var pace := [7])
(machine step (state s (onentry [steps.append(pace)])) (state t) (eps s -> t))
(machine walk
  (state going (onentry (spawn step s)))
  (state rest)
  (ontime 10 going -> rest))
(spawn walk going)
"""
MAIN = """(import 'moves.lrp')
(var steps := [[]])
(machine top (state a (onentry (spawn walk going))))
(spawn top a)
"""


def files(tmp_path: Path, **texts: str) -> Path:
    for name, text in texts.items():
        path = tmp_path / name.replace("__", "/").replace("_lrp", ".lrp")
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path


def error_of(path: Path) -> lrp.LRPSyntaxError:
    with pytest.raises(lrp.LRPSyntaxError) as caught:
        load(str(path))
    return caught.value


def test_an_importer_sees_exported_machines_and_module_globals_and_module_spawns_do_not_run(
        tmp_path):
    files(tmp_path, moves_lrp=MOVES, main_lrp=MAIN)
    program = load(str(tmp_path / "main.lrp"))
    assert [m.name for m in program.machines] == ["step", "walk", "top"]
    assert [v.name for v in program.variables] == ["pace", "steps"]
    assert [(s.machine, s.state) for s in program.spawns] == [("top", "a")]
    assert [m.filename for m in program.modules] == [str(tmp_path / "moves.lrp")]
    assert program.modules[0].exports == ("walk",)
    steps: list[int] = []
    it = lrp.Interpreter(program, {"steps": steps}, lrp.ManualClock())
    it.step()
    it.step()
    assert it.notifications == []
    assert sorted(it.active_states()) == ["top/a", "top/a/walk/going", "top/a/walk/going/step/t"]
    assert it.variables()["pace"] == 7
    assert check(program) == []


def test_every_span_of_a_module_knows_its_file_and_the_programs_own_spans_do_not(tmp_path):
    files(tmp_path, moves_lrp=MOVES, main_lrp=MAIN)
    program = load(str(tmp_path / "main.lrp"))
    module = str(tmp_path / "moves.lrp")
    walk = next(m for m in program.machines if m.name == "walk")
    assert walk.span.file == walk.name_span.file == module
    assert walk.states[0].onentry[0].machine_span.file == module
    assert walk.transitions[0].target_span.file == module
    assert program.variables[0].init.span.file == module
    top = next(m for m in program.machines if m.name == "top")
    assert top.span.file is None and program.file_of(top.span) == program.filename
    assert program.file_of(walk.span) == module


def test_checker_findings_in_a_module_name_the_module_file(tmp_path):
    files(tmp_path, moves_lrp=MOVES.replace("(eps s -> t)", "(eps s -> tt)"), main_lrp=MAIN)
    [finding] = check(load(str(tmp_path / "main.lrp")))
    assert finding.headline().startswith(f"{tmp_path / 'moves.lrp'}:4:")
    assert "(eps s -> tt)" in str(finding)  # the excerpt is the module's line


def test_a_missing_module_is_reported_at_the_import(tmp_path):
    files(tmp_path, main_lrp="(var x := [1])\n  (import 'nope.lrp')\n")
    error = error_of(tmp_path / "main.lrp")
    assert error.diagnostic.code == Codes.MISSING_MODULE
    assert (error.filename, error.line, error.column) == (str(tmp_path / "main.lrp"), 2, 11)
    assert "cannot import 'nope.lrp': no such file" in error.message


def test_an_import_cycle_is_an_error_listing_the_cycle(tmp_path):
    files(tmp_path, a_lrp="(import 'b.lrp')\n", b_lrp="(import 'sub/c.lrp')\n",
          sub__c_lrp="(import '../a.lrp')\n")
    error = error_of(tmp_path / "a.lrp")
    assert error.diagnostic.code == Codes.IMPORT_CYCLE
    a, b, c = (str(tmp_path / n) for n in ("a.lrp", "b.lrp", "sub/c.lrp"))
    assert error.message == f"import cycle: {a} -> {b} -> {c} -> {a}"
    assert (error.filename, error.line, error.column) == (c, 1, 9)


def test_a_syntax_error_inside_a_module_is_reported_at_the_modules_own_position(tmp_path):
    files(tmp_path, moves_lrp="(machine m\n  (state a)\n  (stat b))\n", main_lrp=MAIN)
    error = error_of(tmp_path / "main.lrp")
    assert (error.filename, error.line, error.column) == (str(tmp_path / "moves.lrp"), 3, 4)
    assert str(error).splitlines()[1].strip() == "(stat b))"


def test_an_export_of_a_missing_machine_is_reported_in_the_module(tmp_path):
    files(tmp_path, moves_lrp=MOVES.replace("(export walk)", "(export walk run)"),
          main_lrp=MAIN)
    error = error_of(tmp_path / "main.lrp")
    assert error.diagnostic.code == Codes.MISSING_EXPORT
    assert (error.filename, error.line, error.column) == (str(tmp_path / "moves.lrp"), 2, 14)
    assert error.message == "export of unknown machine 'run'"
    assert "step, walk" in (error.diagnostic.hint or "")


@pytest.mark.parametrize("where", [
    "(spawn step s)\n", "(machine q (state z (onentry (spawn step s))))\n"])
def test_an_importer_may_not_spawn_a_private_machine(tmp_path, where):
    files(tmp_path, moves_lrp=MOVES, main_lrp=MAIN + where)
    error = error_of(tmp_path / "main.lrp")
    assert error.diagnostic.code == Codes.PRIVATE_MACHINE
    assert error.filename == str(tmp_path / "main.lrp") and error.line == 5
    assert (MAIN + where).split("\n")[4][error.column - 1:].startswith("step s)")
    assert f"machine 'step' is private to module '{tmp_path / 'moves.lrp'}'" in error.message
    assert "exports: walk" in (error.diagnostic.hint or "")


def test_a_second_declaration_of_a_global_or_machine_names_both_places(tmp_path):
    twice = MAIN.replace("(var steps", "(var pace := [1])\n(var steps")
    files(tmp_path, moves_lrp=MOVES, main_lrp=twice)
    error = error_of(tmp_path / "main.lrp")
    assert error.diagnostic.code == Codes.DUPLICATE_NAME
    assert error.message == (f"global 'pace' is declared twice: at {tmp_path / 'moves.lrp'}:3:6 "
                             f"and at {tmp_path / 'main.lrp'}:2:6")
    files(tmp_path, main_lrp=MAIN + "(machine walk (state x))\n")
    error = error_of(tmp_path / "main.lrp")
    assert error.message.startswith("machine 'walk' is declared twice: at ")
    assert (error.filename, error.line) == (str(tmp_path / "main.lrp"), 5)


def test_notifications_from_a_modules_blocks_carry_its_file_and_line(tmp_path):
    files(tmp_path, moves_lrp=MOVES.replace("steps.append(pace)", "1 / 0"), main_lrp=MAIN)
    program = load(str(tmp_path / "main.lrp"))
    it = lrp.Interpreter(program, {"steps": []}, lrp.ManualClock(), filename=program.filename)
    it.step()
    [problem] = it.notifications
    assert problem.file == str(tmp_path / "moves.lrp") and problem.line == 4
    assert problem.render(program.filename).startswith(f"{tmp_path / 'moves.lrp'}:4:")
    assert problem.to_dict()["file"] == str(tmp_path / "moves.lrp")


def test_equal_positions_in_two_files_are_different_sites(tmp_path):
    same = "(machine {} (state s (onentry [1 / 0])))\n"
    files(tmp_path, m_lrp="(export one)\n" + same.format("one"),
          main_lrp="(import 'm.lrp')\n" + same.format("two") + "(spawn one s) (spawn two s)\n")
    program = load(str(tmp_path / "main.lrp"))
    it = lrp.Interpreter(program, {}, lrp.ManualClock())
    it.step()
    places = {(n.file or "main", n.line, n.column) for n in it.notifications}
    assert places == {("main", 2, 33), (str(tmp_path / "m.lrp"), 2, 33)}
    keys = list(elements(program))
    assert len(keys) == len(set(keys))


def test_a_module_edit_is_a_live_update_of_the_whole_program(tmp_path):
    files(tmp_path, moves_lrp=MOVES, main_lrp=MAIN)
    program = load(str(tmp_path / "main.lrp"))
    it = lrp.Interpreter(program, {"steps": []}, lrp.ManualClock())
    it.step()
    (tmp_path / "moves.lrp").write_text(MOVES.replace("[7]", "[9]"))
    edited = load(str(tmp_path / "main.lrp"))
    assert [str(e) for e in diff(program, edited).changed] == ["var pace"]
    result = it.update(edited)
    assert result.applied and result.changed == ("var pace",)
    assert it.variables()["pace"] == 9  # a changed initialiser is re-run, as for any program
    assert "top/a/walk/going" in it.active_states()


def test_link_of_a_program_without_imports_is_the_program_itself():
    program = lrp.parse("(machine m (state a)) (spawn m a)")
    assert link(program) is program


def test_lrp_check_and_graph_link_modules_and_report_module_errors(tmp_path):
    files(tmp_path, moves_lrp=MOVES, main_lrp=MAIN)
    run = [sys.executable, "-m", "lrp"]
    done = subprocess.run([*run, "check", str(tmp_path / "main.lrp")], capture_output=True,
                          text=True, check=False)
    assert done.returncode == 0, done.stdout
    graph = subprocess.run([*run, "graph", str(tmp_path / "main.lrp")], capture_output=True,
                           text=True, check=False)
    assert '"state:walk/going"' in graph.stdout and "(moves.lrp)" in graph.stdout
    files(tmp_path, moves_lrp=MOVES.replace("(export walk)", "(export wlak)"))
    done = subprocess.run([*run, "check", str(tmp_path / "main.lrp")], capture_output=True,
                          text=True, check=False)
    assert done.returncode == 1
    assert done.stdout.startswith(f"{tmp_path / 'moves.lrp'}:2:9: error: export of unknown")


def test_the_interpreter_links_a_text_that_imports_and_its_text_updates_keep_the_modules(
        tmp_path):
    files(tmp_path, moves_lrp=MOVES, main_lrp=MAIN)
    main = tmp_path / "main.lrp"
    it = lrp.Interpreter(MAIN, {"steps": []}, lrp.ManualClock(), filename=str(main))
    it.step()
    assert it.notifications == [] and "top/a/walk/going" in it.active_states()
    result = it.update(MAIN.replace("(state a ", "(state b) (state a "))
    assert result.applied and "state top/b" in result.added
    assert "walk" in [m.name for m in it.program.machines]
    assert "top/a/walk/going" in it.active_states()
    broken = it.update(MAIN.replace("moves.lrp", "gone.lrp"))
    assert not broken.applied and "cannot import 'gone.lrp'" in broken.summary()


def test_lrp_run_refuses_an_output_that_is_an_imported_module(tmp_path):
    files(tmp_path, moves_lrp=MOVES, main_lrp=MAIN)
    done = subprocess.run(
        [sys.executable, "-m", "lrp", "run", str(tmp_path / "main.lrp"), "--ticks", "3",
         "--trace", str(tmp_path / "moves.lrp")], capture_output=True, text=True, check=False)
    assert done.returncode == 2
    assert "imported module" in done.stderr and "Traceback" not in done.stderr
    assert (tmp_path / "moves.lrp").read_text() == MOVES
