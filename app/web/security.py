"""Locking down a viser server: loopback by default, no share tunnel."""

from __future__ import annotations

import ipaddress
import sys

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
    """Hide the share button and unregister the share-URL handlers (no public tunnel)."""
    server.gui.configure_theme(show_share_button=False)
    websock = server._websock_server  # private API: viser has no public switch (1.1.1)
    for message in (viser_messages.ShareUrlRequest, viser_messages.ShareUrlDisconnect):
        try:
            websock.unregister_handler(message)
        except (KeyError, ValueError):
            pass
