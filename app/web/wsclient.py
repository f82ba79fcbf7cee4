"""A minimal viser websocket client for tests and the latency benchmark (no browser).

viser 1.1.1 ships no Python client; this speaks its wire format: the client sends msgpack
messages; the server sends windows ``[u64 raw_len][u64 zstd_len][zstd(msgpack)][buffers]``.
A socket only counts as a client (callbacks fire) after its first camera message.
"""

from __future__ import annotations

import asyncio
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import msgspec
import viser
import websockets
import zstandard

CAMERA_MESSAGE: dict[str, Any] = {
    "type": "ViewerCameraMessage",
    "wxyz": (1.0, 0.0, 0.0, 0.0),
    "position": (3.0, 3.0, 3.0),
    "fov": 1.0,
    "near": 0.01,
    "far": 100.0,
    "image_height": 640,
    "image_width": 1024,
    "look_at": (0.0, 0.0, 0.0),
    "up_direction": (0.0, 0.0, 1.0),
}


def decode_window(raw: bytes) -> list[dict[str, Any]]:
    """The messages of one server window (binary buffers are not resolved)."""
    n = int.from_bytes(raw[:8], "little")
    z = int.from_bytes(raw[8:16], "little")
    payload = zstandard.ZstdDecompressor().decompress(raw[16 : 16 + z], max_output_size=n)
    return list(msgspec.msgpack.decode(payload)["messages"])


@dataclass(frozen=True)
class Received:
    """One message from the server and when it arrived (``time.perf_counter``)."""

    t_s: float
    message: dict[str, Any]


class WsClient:
    """A websocket client on its own thread and event loop.

    Args:
        port: The viser server's port on 127.0.0.1.
        send_camera: Send the camera message first (make this socket a viser client).
        origin: ``Origin`` header to send (browsers always send one), or none.
        timeout_s: How long to wait for the connection.

    Raises:
        TimeoutError: No connection within ``timeout_s``.
    """

    def __init__(
        self,
        port: int,
        send_camera: bool = True,
        timeout_s: float = 10.0,
        origin: str | None = None,
    ) -> None:
        self.port = port
        self.origin = origin
        self.close_code: int | None = None
        """Close code sent by the server, once it closed the connection."""
        self.received: list[Received] = []
        self._cond = threading.Condition()
        self._loop = asyncio.new_event_loop()
        self._ready = threading.Event()
        self._closing: asyncio.Event | None = None
        self._ws: Any = None
        self._send_camera = send_camera
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, daemon=True, name=f"ws-{port}")
        self._thread.start()
        if not self._ready.wait(timeout_s):
            raise TimeoutError(f"no websocket connection to port {port} in {timeout_s} s")
        if self._error is not None:
            raise self._error

    def _run(self) -> None:
        self._loop.run_until_complete(self._main())

    async def _main(self) -> None:
        self._closing = asyncio.Event()
        try:
            ws = await websockets.connect(
                f"ws://127.0.0.1:{self.port}",
                subprotocols=[f"viser-v{viser.__version__}"],  # type: ignore[list-item]
                max_size=None,
                origin=self.origin,  # type: ignore[arg-type]
            )
        except Exception as exc:  # report to the constructor
            self._error = exc
            self._ready.set()
            return
        self._ws = ws
        if self._send_camera:
            try:
                await ws.send(msgspec.msgpack.encode(CAMERA_MESSAGE))
            except websockets.ConnectionClosed:  # refused by the server (e.g. its origin check)
                with self._cond:
                    self.close_code = ws.close_code
                    self._cond.notify_all()
                self._ready.set()
                return
        self._ready.set()
        reader = asyncio.ensure_future(self._read(ws))
        await self._closing.wait()
        reader.cancel()
        await ws.close()

    async def _read(self, ws: Any) -> None:
        try:
            async for raw in ws:
                now = time.perf_counter()
                if isinstance(raw, str):
                    continue
                messages = decode_window(raw)
                with self._cond:
                    self.received.extend(Received(now, m) for m in messages)
                    self._cond.notify_all()
        except websockets.ConnectionClosed:
            pass
        finally:
            with self._cond:
                self.close_code = ws.close_code
                self._cond.notify_all()

    def wait_closed(self, timeout_s: float) -> int | None:
        """Wait until the server closed the connection; returns its close code."""
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while self.close_code is None and time.monotonic() < deadline:
                self._cond.wait(max(deadline - time.monotonic(), 0.0))
            return self.close_code

    def send(self, message: dict[str, Any]) -> None:
        """Send one message (a dict with ``type``), waiting until it is written."""
        data = msgspec.msgpack.encode(message)
        asyncio.run_coroutine_threadsafe(self._ws.send(data), self._loop).result(timeout=10.0)

    def count(self) -> int:
        """Number of messages received so far."""
        with self._cond:
            return len(self.received)

    def wait_for(
        self, predicate: Callable[[dict[str, Any]], bool], timeout_s: float, start: int = 0
    ) -> Received:
        """The first message from index ``start`` on that matches ``predicate``.

        Raises:
            TimeoutError: None arrived in time.
        """
        deadline = time.monotonic() + timeout_s
        i = start
        with self._cond:
            while True:
                while i < len(self.received):
                    if predicate(self.received[i].message):
                        return self.received[i]
                    i += 1
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(f"no matching message in {timeout_s} s")
                self._cond.wait(left)

    def messages(self, start: int = 0) -> list[dict[str, Any]]:
        """The messages received from index ``start`` on."""
        with self._cond:
            return [r.message for r in self.received[start:]]

    def close(self) -> None:
        """Close the connection and stop the thread."""
        if self._closing is not None and self._thread.is_alive():
            self._loop.call_soon_threadsafe(self._closing.set)
        self._thread.join(timeout=10.0)


def upload_messages(
    component_uuid: str,
    transfer_uuid: str,
    filename: str,
    content: bytes,
    part_bytes: int = 512 * 1024,
) -> list[dict[str, Any]]:
    """The messages a browser sends to upload ``content`` through an upload button."""
    parts = [content[i : i + part_bytes] for i in range(0, len(content), part_bytes)]
    out: list[dict[str, Any]] = [
        {
            "type": "FileTransferStartUpload",
            "source_component_uuid": component_uuid,
            "transfer_uuid": transfer_uuid,
            "filename": filename,
            "mime_type": "application/octet-stream",
            "part_count": len(parts),
            "size_bytes": len(content),
        }
    ]
    for i, part in enumerate(parts):
        out.append(
            {
                "type": "FileTransferPart",
                "source_component_uuid": component_uuid,
                "transfer_uuid": transfer_uuid,
                "part_index": i,
                "content": part,
            }
        )
    return out
