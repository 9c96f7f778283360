"""The listening socket of `lrp edit`: every connection it accepts sends small frames at
once (Nagle's algorithm off), so a `program` after a `check` does not wait for the page's
delayed ACK."""

from __future__ import annotations

import asyncio
import socket

from lrp.ui.serve import bind


def test_connections_accepted_on_the_bound_socket_have_nagle_off():
    listener = bind("127.0.0.1", 0)
    seen: list[int] = []

    async def main() -> None:
        async def accepted(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
            raw = writer.get_extra_info("socket")
            seen.append(raw.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY))
            writer.close()

        # the same transport uvicorn serves on: loop.create_server(sock=...)
        server = await asyncio.start_server(accepted, sock=listener)
        async with server:
            reader, writer = await asyncio.open_connection(*listener.getsockname()[:2])
            await reader.read()
            writer.close()

    asyncio.run(main())
    assert seen and seen[0] != 0
