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


class Counted(str):
    """A frame that counts how often it is encoded."""

    encodings = 0

    def encode(self, *args, **kwargs):  # type: ignore[override]
        Counted.encodings += 1
        return super().encode(*args, **kwargs)


@pytest.mark.parametrize("text", ["(state é)", "😀 " * 1000, "(state plain)"])
def test_a_frame_is_encoded_at_most_once_to_measure_and_check_it(text: str) -> None:
    Counted.encodings = 0
    assert decode(Counted(edit(text)))["text"] == text
    assert Counted.encodings == (0 if text.isascii() else 1)


def test_a_frame_is_measured_in_utf8_bytes() -> None:
    from lrp.ui.protocol import MAX_MESSAGE_BYTES

    room = MAX_MESSAGE_BYTES - len(edit(""))
    assert decode(edit("é" * (room // 2)))["text"] == "é" * (room // 2)  # 2 bytes each
    with pytest.raises(ProtocolError) as refused:
        decode(edit("é" * (room // 2 + 1)))
    assert refused.value.code == "too-large"
    with pytest.raises(ProtocolError) as refused:  # a lone surrogate counts its 3 bytes
        decode(edit("\ud800" * (room // 3 + 1)))
    assert refused.value.code == "too-large"
