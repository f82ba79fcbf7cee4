import pytest

from app.web.security import ORIGIN_REJECTED_CODE, origin_allowed, warn_if_exposed
from app.web.wsclient import WsClient

from .conftest import TIMEOUT_S, wait_clients


@pytest.mark.parametrize(
    ("origin", "host", "allowed"),
    [
        (None, "127.0.0.1:8080", True),  # not a browser
        ("http://127.0.0.1:8080", "127.0.0.1:8080", True),
        ("http://localhost:8080", "localhost:8080", True),
        ("http://[::1]:8080", "[::1]:8080", True),
        ("http://192.168.1.20:8080", "192.168.1.20:8080", True),
        ("http://evil.example", "127.0.0.1:8080", False),
        ("http://127.0.0.1:9999", "127.0.0.1:8080", False),  # another local app
        ("http://evil.example:8080", "evil.example:8080", False),  # DNS rebinding
        ("null", "127.0.0.1:8080", False),
        ("file://", "127.0.0.1:8080", False),
        ("http://127.0.0.1:8080", None, False),
    ],
)
def test_origin_rules(origin, host, allowed):
    assert origin_allowed(origin, host) is allowed


def test_an_allow_listed_proxy_origin_passes():
    proxy = "https://designer.example:8443"
    assert origin_allowed(proxy + "/", "127.0.0.1:8080", allowed_origins=[proxy])
    assert not origin_allowed(proxy, "127.0.0.1:8080")


def test_a_page_of_another_site_is_disconnected_before_it_can_edit(designer):
    server, app = designer
    port = server.get_port()
    evil = WsClient(port, origin="http://evil.example")
    try:
        assert evil.wait_closed(TIMEOUT_S) == ORIGIN_REJECTED_CODE
    finally:
        evil.close()
    assert not any(r.message["type"] == "MeshMessage" for r in evil.received)
    same = WsClient(port, origin=f"http://127.0.0.1:{port}")
    try:
        wait_clients(server, 1)
        same.wait_for(lambda m: m["type"] == "ReplayDoneMessage", TIMEOUT_S)
        assert same.close_code is None
    finally:
        same.close()


def test_a_non_loopback_host_prints_a_warning(capsys):
    warn_if_exposed("0.0.0.0")
    assert "WARNING" in capsys.readouterr().err
    warn_if_exposed("127.0.0.1")
    assert capsys.readouterr().err == ""
