"""`program_delta`: a new `program` as the difference from the one a page was sent last
(docs/protocol.md), for the pages that asked for it.

A keystroke in a 300-state machine changes one state of the 58 kB `program`; sent whole,
every keystroke cost the server its deflate, Chromium its transfer and inflate, and the
page's JavaScript its parse (about 1 ms on a loaded machine) before the diagram could be
drawn. The delta names every machine that did not change and gives, for each that did, its
states and transitions as one splice of the lists the page has. Made from the JSON texts
the `program` was made of (`ProgramEncoder`), so it costs a comparison of those texts,
which are mostly the very same objects.
"""

from __future__ import annotations

import json

from .protocol import Encoded, encode


def splice(before: tuple[str, ...], after: tuple[str, ...]) -> str:
    """The JSON of one splice that turns the list `before` into `after` (lists of JSON
    texts): `{"at", "remove", "insert"}`, keeping their common start and end."""
    size = min(len(before), len(after))
    start = 0
    while start < size and before[start] == after[start]:
        start += 1
    end = 0
    while end < size - start and before[-1 - end] == after[-1 - end]:
        end += 1
    inserted = ",".join(after[start:len(after) - end])
    return f'{{"at":{start},"remove":{len(before) - start - end},"insert":[{inserted}]}}'


def program_delta(base: Encoded, new: Encoded) -> str | None:
    """The JSON of the `program_delta` that turns the `program` `base` into `new`, or None
    when it would not be shorter than `new` itself (or `base` kept no parts)."""
    if not base.machines or not new.machines:
        return None
    known = {machine.path: machine for machine in base.machines}
    entries: list[str] = []
    for machine in new.machines:
        old = known.get(machine.path)
        if old is None:
            entries.append(machine.text)  # a new machine: whole, as in `program`
        elif old.text == machine.text:
            entries.append(json.dumps(machine.path))
        else:
            entries.append(f'{machine.head[:-1]},"states":{splice(old.states, machine.states)},'
                           f'{machine.names[1:-1]},'
                           f'"transitions":{splice(old.transitions, machine.transitions)}}}')
    head = encode({"type": "program_delta", "program_version": new["program_version"],
                   "base_version": base["program_version"]})
    text = f'{head[:-1]},"machines":[{",".join(entries)}]}}'
    return text if len(text) < len(new.text) else None
