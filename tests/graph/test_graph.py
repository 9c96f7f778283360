"""lrp graph: DOT that Graphviz accepts, Mermaid that fits its grammar, every state and
transition drawn, checker findings greyed, golden files for the examples, the command line."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import lrp
from lrp.graph import UnknownMachine, to_dot, to_mermaid
from lrp.graph.facts import trigger_label
from lrp.language.modules import load

from .helpers import dot_edges, parse_mermaid

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").rglob("*.lrp"))
GOLDEN = Path(__file__).parent / "golden"
FOLLOWER = ROOT / "examples" / "line_follower.lrp"

GREYED = """
(machine m
  (event used [True])
  (event spare [False])
  (state a) (state b) (state orphan)
  (on used a -> b))
(machine lonely (state z))
(spawn m a)
"""


def program(path: Path) -> lrp.Program:
    """The example, linked with the modules it imports."""
    return load(str(path))


def dot_svg(text: str) -> str:
    done = subprocess.run(["dot", "-Tsvg"], input=text, capture_output=True, text=True,
                          check=False)
    assert done.returncode == 0, done.stderr
    assert not done.stderr.strip(), done.stderr  # no Graphviz warnings either
    return done.stdout


def test_the_line_followers_dot_parses_with_graphviz_and_has_every_state_and_transition():
    parsed = program(FOLLOWER)
    text = to_dot(parsed)
    svg = dot_svg(text)
    edges = dot_edges(text)
    for machine in parsed.all_machines():
        for state in machine.states:
            node = f"state:{machine.path}/{state.name}"
            assert f'"{node}" [label="{state.name}"' in text
            assert f"<title>{node}</title>" in svg
        for transition in machine.transitions:
            source = (f"any:{machine.path}" if transition.kind == "wildcard"
                      else f"state:{machine.path}/{transition.source}")
            wanted = (source, f"state:{machine.path}/{transition.target}",
                      trigger_label(transition))
            assert wanted in edges, wanted
    wildcards = [e for e in edges if e[0] == "any:follower"]
    assert len(wildcards) == 2  # drawn once each, not expanded to every state
    assert ("start:follower/looking", "state:follower/looking", None) in edges
    assert ("state:follower/looking", "start:follower/looking/lookalgo/lookleft",
            "spawn") in edges


def test_nested_machines_are_clusters_inside_the_cluster_of_their_state():
    text = to_dot(program(FOLLOWER))
    holder = text.index('subgraph "cluster:holder:follower/looking"')
    nested = text.index('subgraph "cluster:follower/looking/lookalgo"')
    assert text.index('subgraph "cluster:follower"') < holder < nested


def test_triggers_are_labelled_by_event_inline_source_timeout_and_eps():
    text = """
(var wait := [100])
(machine m
  (event go [True])
  (state a) (state b) (state c) (state d)
  (on go a -> b) (on [x > 1 and "q" != '<&>'] b -> c) (ontime 500 c -> d)
  (ontime wait d -> a) (eps b -> a))
(spawn m a)
"""
    labels = {label for _, _, label in dot_edges(to_dot(lrp.parse(text)))}
    assert {"go", "ontime 500", "ontime wait", "eps"} <= labels
    assert '[x > 1 and \\"q\\" != \'<&>\']' in labels
    mermaid = parse_mermaid(to_mermaid(lrp.parse(text)))
    assert {e[2] for e in mermaid["edges"]} >= {"go", "ontime 500", "ontime wait", "eps"}
    assert any("#quot;q#quot;" in (e[2] or "") and "#lt;" in (e[2] or "")
               for e in mermaid["edges"])


def test_long_inline_sources_are_shortened():
    text = "(machine m (state a) (state b) (on [" + "x + " * 40 + "1] a -> b)) (spawn m a)"
    [label] = [lbl for _, _, lbl in dot_edges(to_dot(lrp.parse(text))) if lbl]
    assert len(label) <= 32 and label.endswith("…]")


def test_unreachable_states_unused_events_and_unspawned_machines_are_greyed():
    parsed = lrp.parse(GREYED)
    text = to_dot(parsed)
    dot_svg(text)
    orphan = next(line for line in text.splitlines() if '"state:m/orphan" [' in line)
    assert "#9a9a9a" in orphan and "dashed" in orphan
    plain = next(line for line in text.splitlines() if '"state:m/b" [' in line)
    assert "#9a9a9a" not in plain
    assert '<font color="#9a9a9a">spare (unused)</font>' in text
    assert "used, " in text  # the used event is listed in normal ink
    assert "(never spawned)" in text
    mermaid = parse_mermaid(to_mermaid(parsed))
    orphan_id = next(i for i, label in mermaid["nodes"].items() if label == "orphan")
    b_id = next(i for i, label in mermaid["nodes"].items() if label == "b")
    assert orphan_id in mermaid["classes"]["unreachable"]
    assert b_id not in mermaid["classes"]["unreachable"]
    assert any("spare (unused)" in label for label in mermaid["nodes"].values())


def test_the_line_followers_mermaid_fits_the_grammar_and_has_every_state_and_transition():
    parsed = program(FOLLOWER)
    found = parse_mermaid(to_mermaid(parsed))
    nodes, edges = found["nodes"], found["edges"]
    by_label: dict[str, list[str]] = {}
    for node, label in nodes.items():
        by_label.setdefault(label, []).append(node)
    named = {(nodes[a], label, nodes[b]) for a, _, label, b in edges}
    for machine in parsed.all_machines():
        assert machine.name in found["subgraphs"].values()
        for state in machine.states:
            assert state.name in by_label
        for transition in machine.transitions:
            source = "* (any state)" if transition.kind == "wildcard" else transition.source
            assert (source, trigger_label(transition), transition.target) in named
    starts = found["classes"]["start"]
    assert {nodes[b] for a, _, _, b in edges if a in starts} == {"looking", "lookleft"}


def test_drill_down_draws_one_machine_and_what_is_nested_in_it():
    parsed = program(FOLLOWER)
    text = to_dot(parsed, "follower/looking/lookalgo")
    dot_svg(text)
    assert "state:follower/moving" not in text
    assert "state:follower/looking/lookalgo/lookleft" in text
    assert to_dot(parsed, "lookalgo") == text
    with pytest.raises(UnknownMachine, match="'nope' is not a machine"):
        to_dot(parsed, "nope")


def golden_name(path: Path) -> str:
    """examples/x.lrp is golden/x; examples/ros/x.lrp is golden/ros_x (names repeat)."""
    return "_".join(path.relative_to(ROOT / "examples").with_suffix("").parts)


@pytest.mark.parametrize("path", EXAMPLES, ids=[golden_name(p) for p in EXAMPLES])
@pytest.mark.parametrize("fmt", ["dot", "mmd"])
def test_golden_diagrams_of_the_examples(path, fmt):
    parsed = program(path)
    drawn = to_dot(parsed) if fmt == "dot" else to_mermaid(parsed)
    golden = GOLDEN / f"{golden_name(path)}.{fmt}"
    if os.environ.get("LRP_UPDATE_GOLDEN"):
        golden.write_text(drawn)
    assert drawn == golden.read_text(), f"regenerate with LRP_UPDATE_GOLDEN=1: {golden}"
    if fmt == "dot":
        dot_svg(drawn)
    else:
        parse_mermaid(drawn)


# -- the command line ------------------------------------------------------------------------


def lrp_graph(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "lrp", "graph", *args], capture_output=True,
                          text=True, env=env, check=False, timeout=120)


def test_text_formats_go_to_stdout_and_pictures_to_files(tmp_path):
    done = lrp_graph(str(FOLLOWER), "--format", "mermaid")
    assert done.returncode == 0 and done.stdout.startswith("flowchart LR")
    png, svg = tmp_path / "f.png", tmp_path / "f.svg"
    assert lrp_graph(str(FOLLOWER), "-o", str(png)).returncode == 0
    assert png.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    assert lrp_graph(str(FOLLOWER), "--format", "svg", "-o", str(svg)).returncode == 0
    assert "<svg" in svg.read_text()
    assert set(tmp_path.iterdir()) == {png, svg}  # no temporary file left behind


def test_without_graphviz_svg_and_png_say_what_to_install(tmp_path):
    env = {**os.environ, "PATH": str(tmp_path)}
    for fmt in ("svg", "png"):
        done = lrp_graph(str(FOLLOWER), "--format", fmt, "-o", str(tmp_path / f"x.{fmt}"),
                         env=env)
        assert done.returncode == 2
        [line] = done.stderr.splitlines()
        assert "Graphviz" in line and "apt-get install graphviz" in line
    assert lrp_graph(str(FOLLOWER), "--format", "dot", env=env).returncode == 0


def test_bad_input_is_one_line_and_never_overwrites_the_program(tmp_path):
    source = tmp_path / "p.lrp"
    source.write_text(FOLLOWER.read_text())
    done = lrp_graph(str(source), "-o", str(source))
    assert done.returncode == 2 and "is the program itself" in done.stderr
    assert source.read_text() == FOLLOWER.read_text()
    done = lrp_graph(str(source), "--machine", "ghost")
    assert done.returncode == 2 and len(done.stderr.splitlines()) == 1
    done = lrp_graph(str(source), "-o", str(tmp_path / "no" / "x.dot"))
    assert done.returncode == 2 and "does not exist" in done.stderr
    broken = tmp_path / "broken.lrp"
    broken.write_text("(machine m (stat a))")
    done = lrp_graph(str(broken))
    assert done.returncode == 1 and "broken.lrp:1:13: error:" in done.stderr
    assert "Traceback" not in done.stderr


def test_every_example_is_drawn_in_docs_and_the_pages_show_them():
    top = sorted((ROOT / "examples").glob("*.lrp"))
    for path in top:
        picture = ROOT / "docs" / "diagrams" / f"{path.stem}.png"
        assert picture.read_bytes().startswith(b"\x89PNG"), picture
    assert "docs/diagrams/line_follower.png" in (ROOT / "README.md").read_text()
    language = (ROOT / "docs" / "language.md").read_text()
    assert "diagrams/line_follower.png" in language and "diagrams/escapement.png" in language
