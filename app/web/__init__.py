"""The viser web UI. The only subpackage of the project that imports viser."""

from .app import run_server as run_server
from .app import start_app as start_app

__all__ = ["run_server", "start_app"]
