"""Locking down a viser server: loopback by default, no share tunnel, an Origin check."""

from __future__ import annotations

import ipaddress
import sys
from collections.abc import Collection
from urllib.parse import urlsplit

import viser
import viser._messages as viser_messages

LOOPBACK_HOSTS = frozenset({"127.0.0.1", "localhost", "::1"})


def is_loopback(host: str) -> bool:
    """Whether ``host`` only accepts connections from this machine."""
    if host in LOOPBACK_HOSTS:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def warn_if_exposed(host: str) -> None:
    """Print a warning when the server listens beyond the loopback interface."""
    if not is_loopback(host):
        print(
            f"WARNING: listening on {host}: anyone who can reach this machine can view and edit "
            "the study. viser has no login; put an authenticating reverse proxy in front "
            "(see README, 'Showing it on a LAN').",
            file=sys.stderr,
        )


def remove_share_tunnel(server: viser.ViserServer) -> None:
    """Hide the share button and unregister the share-URL handlers (no public tunnel).

    Idempotent. Note that a later ``server.gui.configure_theme(...)`` call shows the button
    again unless it passes ``show_share_button=False`` (the handlers stay removed).
    """
    server.gui.configure_theme(show_share_button=False)
    websock = server._websock_server  # private API: viser has no public switch (1.1.1)
    for message in (viser_messages.ShareUrlRequest, viser_messages.ShareUrlDisconnect):
        try:
            websock.unregister_handler(message)
        except (KeyError, ValueError, AssertionError):  # not registered (any more)
            pass


ORIGIN_REJECTED_CODE = 1008
"""Websocket close code for a connection from a page of another site (policy violation)."""


def _host_of(netloc: str) -> str:
    """Hostname of ``host[:port]`` or ``[v6]:port``, lower case."""
    netloc = netloc.strip().lower()
    if netloc.startswith("["):
        return netloc[1:].split("]", 1)[0]
    return netloc.rsplit(":", 1)[0] if netloc.count(":") == 1 else netloc


def _trusted_host(hostname: str, bound_host: str) -> bool:
    """Hosts that cannot be a DNS-rebinding name: IP literals, localhost, the bound name."""
    if hostname in ("localhost", bound_host.lower()):
        return True
    try:
        ipaddress.ip_address(hostname)
    except ValueError:
        return False
    return True


def origin_allowed(
    origin: str | None,
    host_header: str | None,
    bound_host: str = "127.0.0.1",
    allowed_origins: Collection[str] = (),
) -> bool:
    """Whether a websocket handshake may proceed (cross-site websocket hijacking check).

    Allowed: no ``Origin`` header (not a browser: browsers always send one); an origin in
    ``allowed_origins`` (e.g. an authenticating reverse proxy's ``https://host:port``); or an
    origin naming the same ``host:port`` as the ``Host`` header when that host is an IP
    literal, ``localhost`` or the bound host name (a DNS-rebinding name is refused).
    """
    if origin is None:
        return True
    origin = origin.strip().rstrip("/").lower()
    if origin in {o.strip().rstrip("/").lower() for o in allowed_origins}:
        return True
    parsed = urlsplit(origin)
    if parsed.scheme not in ("http", "https") or not parsed.netloc or host_header is None:
        return False
    if parsed.netloc != host_header.strip().lower():
        return False
    return _trusted_host(_host_of(parsed.netloc), bound_host)


def install_origin_check(
    server: viser.ViserServer, bound_host: str, allowed_origins: Collection[str] = ()
) -> None:
    """Close websocket connections whose ``Origin`` fails :func:`origin_allowed`.

    viser 1.1.1 has no origin check; this hooks its websocket layer (private API) so the
    connection is closed before any of its messages is handled.
    """
    websock = server._websock_server  # private API: viser has no public hook (1.1.1)

    async def check(connection: object) -> None:
        client_id = getattr(connection, "client_id", None)
        live = websock._live_connections.get(client_id)  # type: ignore[arg-type]
        if live is None:
            return
        headers = live.request.headers if live.request is not None else {}
        origin, host = headers.get("Origin"), headers.get("Host")
        if not origin_allowed(origin, host, bound_host, allowed_origins):
            print(f"Refused a websocket from origin {origin!r} (host {host!r})", file=sys.stderr)
            await live.close(ORIGIN_REJECTED_CODE, "origin not allowed")

    # Registered first, so it runs before viser's own connect callbacks.
    websock._client_connect_cb.insert(0, check)
