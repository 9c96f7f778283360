"""Every value renders in a snapshot, whatever it is: `json.dumps(it.snapshot())` never fails,
and the rendering is bounded (a guarded, bounded repr for anything that is not plain JSON)."""

from __future__ import annotations

import decimal
import fractions
import json

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lrp
from lrp.runtime.values import MAX_JSON_ITEMS, json_value, short_repr

PROGRAM = "(var v := [value])\n(machine m (state a (running [x = value])))\n(spawn m a)\n"


class BrokenRepr:
    def __repr__(self) -> str:
        raise RuntimeError("no repr")


class ReprNotAString:
    def __repr__(self):  # type: ignore[no-untyped-def]
        return 42


class BrokenEverything:
    """Hashable, but str, repr, iteration and attribute access all raise."""

    def __hash__(self) -> int:
        return 1

    def __str__(self) -> str:
        raise ValueError("no str")

    __repr__ = __str__

    def __iter__(self):  # type: ignore[no-untyped-def]
        raise ValueError("no iter")

    def __getattr__(self, name: str) -> object:
        raise ValueError(name)


class SneakyList(list):  # type: ignore[type-arg]
    def __iter__(self):  # type: ignore[no-untyped-def]
        raise RuntimeError("no iteration")


def moduleless_instance() -> object:
    namespace: dict[str, object] = {}
    exec("X = type('X', (), {})", namespace)  # no __name__ in globals: no X.__module__
    return namespace["X"]()  # type: ignore[operator]


def recursive_list() -> list[object]:
    found: list[object] = [1]
    found.append(found)
    return found


def recursive_dict() -> dict[str, object]:
    found: dict[str, object] = {}
    found["self"] = found
    return found


atoms = st.one_of(
    st.none(), st.booleans(), st.integers(), st.floats(), st.text(), st.binary(),
    st.complex_numbers(), st.decimals(), st.fractions(),
    st.builds(lambda: 10**5000), st.builds(lambda: -(10**400)),
    st.sampled_from([float("nan"), float("-inf"), "\ud800"]),
    st.builds(BrokenRepr), st.builds(ReprNotAString), st.builds(BrokenEverything),
    st.builds(moduleless_instance), st.builds(recursive_list), st.builds(recursive_dict),
    st.builds(object), st.just(len), st.just(int), st.just(decimal), st.just(Ellipsis),
    st.builds(lambda: SneakyList([1, 2])), st.builds(lambda: range(10**12)),
)
hashable = st.one_of(st.none(), st.integers(), st.text(), st.floats(), st.builds(BrokenEverything),
                     st.tuples(st.integers(), st.text()), st.frozensets(st.integers()))
values = st.recursive(atoms, lambda inner: st.one_of(
    st.lists(inner, max_size=5), st.tuples(inner, inner), st.sets(hashable, max_size=4),
    st.dictionaries(hashable, inner, max_size=4),
), max_leaves=20)


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(values)
def test_json_dumps_of_a_snapshot_always_works(value):
    it = lrp.Interpreter(PROGRAM, bindings={"value": value})
    it.step()
    text = json.dumps(it.snapshot(), allow_nan=False)
    assert "v" in json.loads(text)["globals"]


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(values)
def test_rendering_any_value_never_raises_and_is_valid_json(value):
    json.dumps(json_value(value), allow_nan=False)
    assert isinstance(short_repr(value), str) and len(short_repr(value)) <= 60


def test_the_values_the_issue_names_render():
    rendered = json_value([moduleless_instance(), 10**5000, BrokenRepr(), ReprNotAString()])
    assert isinstance(rendered, list)
    assert rendered[0].startswith("<X ")
    assert rendered[1] == "<int of about 5001 digits>"
    assert rendered[2] == "<BrokenRepr object; its repr() raised RuntimeError>"
    assert rendered[3] == "<ReprNotAString object; its repr() raised TypeError>"  # not a str
    assert json_value(fractions.Fraction(1, 3)) == "Fraction(1, 3)"


def test_huge_and_recursive_containers_render_bounded():
    huge = json_value(list(range(10**6)))
    assert isinstance(huge, list) and len(huge) == MAX_JSON_ITEMS and huge[-1] == "..."
    assert len(json.dumps(json_value([list(range(1000))] * 1000))) < 20 * MAX_JSON_ITEMS
    assert len(json.dumps(json_value({i: i for i in range(10**5)}))) < 20 * MAX_JSON_ITEMS
    assert json.dumps(json_value(recursive_list())) == '[1, [1, [1, "[1, [1, [1, [...]]]]"]]]'
    assert len(json_value("x" * 10**6)) <= 10_000  # type: ignore[arg-type]
    assert len(short_repr(list(range(10**6)), 10**9)) < 1000  # reprlib: bounded work too


def test_subclasses_of_containers_render_with_the_base_class_iteration():
    assert json_value(SneakyList([1, 2])) == [1, 2]
