"""What a page sends, read without a server: a frame is refused when it holds a lone
surrogate or nests too deeply to be written back, however that comes about, and taken
otherwise (whether or not it is checked by writing it back)."""

from __future__ import annotations

import json

import pytest

from lrp.ui.protocol import SHALLOW, ProtocolError, decode


def edit(text: str) -> str:
    return json.dumps({"type": "edit", "seq": 1, "text": text, "base_version": 1},
                      ensure_ascii=False)


@pytest.mark.parametrize("raw", [
    '{"type": "edit", "seq": 1, "text": "a\\ud800b", "base_version": 1}',  # an escape
    '{"type": "edit", "seq": 1, "text": "\\uDFFF", "base_version": 1}',
    '{"type": "edit", "seq": 1, "text": "é\ud800", "base_version": 1}',  # the character
    '{"type": "x", "deep": ' + "[" * 3000 + "]" * 3000 + "}",
])
def test_a_lone_surrogate_or_deep_nesting_is_refused(raw: str) -> None:
    with pytest.raises(ProtocolError) as refused:
        decode(raw)
    assert refused.value.code == "bad-json"


@pytest.mark.parametrize("text", [
    "(machine m (state a))", "(state é) [x = '\\u00e9']", "😀 (state b)",
    "[" * (SHALLOW + 10) + "]" * (SHALLOW + 10),  # checked the slow way, and fine
    "\\u00e9 written as an escape in the program",
])
def test_any_other_text_is_taken_as_it_is(text: str) -> None:
    assert decode(edit(text))["text"] == text
    assert decode(json.dumps({"type": "edit", "text": text}))["text"] == text  # ASCII
