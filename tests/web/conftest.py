import contextlib
import time

import pytest

from app.web import start_app
from app.web.wsclient import WsClient

TIMEOUT_S = 20.0


@pytest.fixture()
def designer(tmp_path):
    """A running designer (port 0) with its studies folder, its first full result published."""
    server, app = start_app(None, tmp_path / "studies", port=0)
    app.wait_for_version(0, TIMEOUT_S, population=True)
    try:
        yield server, app
    finally:
        app.stop()
        server.stop()


@pytest.fixture()
def ws_clients(designer):
    """Factory of raw websocket clients connected to the designer (closed at the end)."""
    server, _app = designer
    made: list[WsClient] = []

    def make(send_camera: bool = True) -> WsClient:
        client = WsClient(server.get_port(), send_camera=send_camera)
        made.append(client)
        return client

    yield make
    for c in made:
        with contextlib.suppress(Exception):
            c.close()


def wait_clients(server, n: int, timeout_s: float = TIMEOUT_S) -> None:
    deadline = time.monotonic() + timeout_s
    while len(server.get_clients()) < n:
        if time.monotonic() > deadline:
            raise TimeoutError(f"{n} clients did not register")
        time.sleep(0.01)
