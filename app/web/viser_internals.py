"""The only module that touches viser's private attributes, checked against the installed viser.

viser 1.1.1 has no public hook for what the designer must do to be safe on a shared screen:
run each browser's callbacks in the order it sent them, drop GUI updates it cannot cast, refuse oversized uploads before they are buffered, close a
websocket from another site's page, remove the share tunnel, name a GUI input by its id, and
run a script in one browser's page (its rendering quality, :mod:`app.web.render_quality`);
and its public pose setters cost ~100 us a write, which a drag pays some 60 times per update
(:func:`set_node_pose` sends the same messages for a third of that). Every such access is a small typed function here; the rest of ``app`` calls these and never
a private viser name (``tests/test_architecture_and_docs.py`` scans for it).

Supported versions: :data:`SUPPORTED_VISER` (``viser>=1.1.1,<1.2``, pinned in
``pyproject.toml``). :func:`check_viser_internals` runs when the app starts and raises
:class:`ViserInternalsError` naming the first attribute, message field or handler this
module relies on that the installed viser lacks, with viser's version. To upgrade viser:
widen the pin, then run ``tests/web`` (``tests/web/test_viser_internals.py`` fails naming
what moved) and ``tests/e2e`` (a real browser) before merging; a private attribute can keep
its name and change its meaning, which only those suites show.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Any, Literal, Protocol, cast

import numpy as np
import numpy.typing as npt
import viser
import viser._gui_api as viser_gui_api
import viser._messages as viser_messages
import viser._scene_handles as viser_scene_handles

SUPPORTED_VISER = ">=1.1.1,<1.2"
"""The viser versions this module was written and tested against (the pyproject pin)."""


class ViserInternalsError(RuntimeError):
    """The installed viser lacks a private attribute the designer relies on."""


Handler = Callable[[int, Any], Any]
"""One of viser's incoming-message handlers: ``handler(client_id, message)``, plain or async."""


def _message_class(name: str) -> type[Any]:
    cls = getattr(viser_messages, name, None)
    if not isinstance(cls, type):
        raise ViserInternalsError(_missing(f"viser._messages.{name}"))
    return cls


def _missing(what: str) -> str:
    return (
        f"viser {viser.__version__} has no {what}, which app/web/viser_internals.py relies on "
        f"(written for viser{SUPPORTED_VISER}); pin viser{SUPPORTED_VISER} or adapt that module"
    )


GuiUpdateMessage = _message_class("GuiUpdateMessage")
"""A browser's change of a GUI input: ``uuid`` and ``updates`` (property name -> value)."""
FileTransferStartUpload = _message_class("FileTransferStartUpload")
"""The first message of an upload: ``source_component_uuid``, ``transfer_uuid``, ``filename``,
``size_bytes`` (declared)."""
FileTransferPart = _message_class("FileTransferPart")
"""One part of an upload: ``transfer_uuid`` and ``content``."""
ShareUrlRequest = _message_class("ShareUrlRequest")
"""A browser asking for a public share tunnel."""
ShareUrlDisconnect = _message_class("ShareUrlDisconnect")
"""A browser closing the share tunnel."""
SetPositionMessage = _message_class("SetPositionMessage")
"""Server -> client: a scene node's position (``name``, ``position``)."""
SetOrientationMessage = _message_class("SetOrientationMessage")
"""Server -> client: a scene node's orientation (``name``, ``wxyz``)."""
RunJavascriptMessage = _message_class("RunJavascriptMessage")
"""Server -> client: JavaScript the page runs (``source``); viser sends plotly.js with it."""

PAGE_STORAGE_PREFIX = "viser-user:"
"""The prefix viser's page puts before every ``client.local_storage`` key (page side, checked
by ``tests/e2e/test_render_quality_browser.py``): script sent with :func:`run_javascript`
writes ``PAGE_STORAGE_PREFIX + key`` for the server to read with ``local_storage.get_item(key)``."""
PAGE_DEV_SETTINGS = "window.__viserTestpoints?.devSettings"
"""The page's store of viser's developer settings (``fixedDpr``: the canvas pixel ratio, null
for viser's adaptive one), page side, checked by the same browser test."""


class GuiUpdate(Protocol):
    """What the app reads of a :data:`GuiUpdateMessage`."""

    uuid: str
    updates: dict[str, Any]


class UploadStart(Protocol):
    """What the app reads of a :data:`FileTransferStartUpload`."""

    source_component_uuid: str
    transfer_uuid: str
    filename: str
    size_bytes: int


class UploadPart(Protocol):
    """What the app reads of a :data:`FileTransferPart`."""

    transfer_uuid: str
    content: bytes


# ------------------------------------------------------------------ GUI handles
def gui_uuid(handle: Any) -> str:
    """The id viser gives a GUI element (the ``uuid`` of its messages); no public accessor."""
    return str(handle._impl.uuid)


def stored_value(handle: Any) -> Any:
    """The value viser holds for a GUI input, the very object (identity shows a new store)."""
    return handle._impl.value


def gui_input(server: viser.ViserServer, uuid: str) -> Any | None:
    """The server's shared GUI input with id ``uuid``, or None."""
    return server.gui._gui_input_handle_from_uuid.get(uuid)


# ----------------------------------------------------------------- scene nodes
def set_node_pose(
    handle: viser.SceneNodeHandle, position_m: npt.ArrayLike, wxyz: npt.ArrayLike
) -> None:
    """Set a scene node's position and orientation, sending only the parts that changed.

    What ``handle.position = p; handle.wxyz = q`` does, at about a third of the cost: the
    public setters go through viser's generic property machinery and an ``np.allclose``
    per write (about 100 us each on this 2-core machine), and a drag writes some 50 poses
    per update. Here a part is sent when it differs exactly (viser's setter skips changes
    within ``allclose``'s tolerance, about 1e-8), through the same queue, so the message,
    its coalescing, the replay to a browser that connects later and ``handle.position``
    are the same.

    Args:
        handle: A scene node (frame, mesh, label, gizmo...).
        position_m: Its new position in its parent's frame (3 values).
        wxyz: Its new orientation, a unit quaternion (w, x, y, z).

    Raises:
        ValueError: ``position_m`` does not have 3 values or ``wxyz`` 4.
        RuntimeError: The node was removed (as viser's setter does).
    """
    impl = _live_node(handle)
    _write(impl, "position", _floats(position_m, 3, "position_m"), SetPositionMessage)
    _write(impl, "wxyz", _floats(wxyz, 4, "wxyz"), SetOrientationMessage)


def set_node_position(handle: viser.SceneNodeHandle, position_m: npt.ArrayLike) -> None:
    """Set a scene node's position only (see :func:`set_node_pose`).

    Raises:
        ValueError: ``position_m`` does not have 3 values.
        RuntimeError: The node was removed.
    """
    impl = _live_node(handle)
    _write(impl, "position", _floats(position_m, 3, "position_m"), SetPositionMessage)


def _live_node(handle: viser.SceneNodeHandle) -> Any:
    impl = handle._impl
    if impl.removed:
        raise RuntimeError(f"Cannot set the pose of the removed scene node {impl.name!r}.")
    return impl


def _write(impl: Any, part: str, value: tuple[float, ...], message_cls: type[Any]) -> None:
    current = getattr(impl, part)
    if value != tuple(current.tolist()):
        current[:] = value
        impl.api._queue_scene_message(message_cls(impl.name, value))


def _floats(values: npt.ArrayLike, length: int, what: str) -> Any:
    out = tuple(np.asarray(values, dtype=float).reshape(-1).tolist())
    if len(out) != length:
        raise ValueError(f"{what} must be {length} numbers, got {values!r}")
    return out


# ------------------------------------------------------------------ page script
def run_javascript(client: viser.ClientHandle, source: str) -> None:
    """Run ``source`` in one browser's page (in order with that client's other messages).

    viser 1.1.1 has the message (it sends plotly.js with it) but no public call; the
    client-scoped scene API holds that browser's connection. The message is not kept for
    browsers that connect later.
    """
    client.scene._websock_interface.queue_message(RunJavascriptMessage(source=source))


# ---------------------------------------------------------- incoming messages
def wrap_handlers(
    server: viser.ViserServer,
    message_cls: type[Any],
    wrap: Callable[[list[Handler]], list[Handler]],
) -> None:
    """Replace the handlers viser registered for ``message_cls`` by ``wrap(handlers)``.

    viser handles each message in its own task on its event loop, the tasks started in the
    order the messages arrived, and calls the handlers with ``(client_id, message)`` in
    turn (awaiting a coroutine handler).
    """
    handlers = server._websock_server._incoming_handlers.get(message_cls, [])
    handlers[:] = wrap(cast(list[Handler], list(handlers)))


def route_callbacks(server: viser.ViserServer, executor: Executor) -> None:
    """Make ``executor`` run the plain callbacks viser would run on its thread pool.

    viser 1.1.1 submits every synchronous GUI, scene, connect and disconnect callback to
    ``ViserServer._thread_executor`` (its ``GuiApi`` and ``SceneApi`` hold the same pool, and
    each browser's APIs take it when the browser connects). Call this before any browser
    connects; ``server.stop()`` shuts ``executor`` down as it did the pool.
    """
    server._thread_executor = executor  # type: ignore[assignment]
    server.gui._thread_executor = executor  # type: ignore[assignment]
    server.scene._thread_executor = executor  # type: ignore[assignment]


def unregister_handlers(server: viser.ViserServer, message_classes: Iterable[type[Any]]) -> None:
    """Remove every viser handler of ``message_classes`` (idempotent)."""
    websock = server._websock_server
    for message_cls in message_classes:
        try:
            websock.unregister_handler(message_cls)
        except (KeyError, ValueError, AssertionError):  # not registered (any more)
            pass


# ----------------------------------------------------------------- connections
ConnectCallback = Callable[[Any], Any]
"""Called with viser's connection object (it has ``client_id``) when a websocket connects."""


def on_websocket_connect_first(server: viser.ViserServer, callback: ConnectCallback) -> None:
    """Run ``callback`` on each new websocket before viser's own connect callbacks.

    It runs before the socket's first message is handled, and before the connection counts
    as a client (that needs the browser's camera message).
    """
    server._websock_server._client_connect_cb.insert(0, callback)


def live_connection(server: viser.ViserServer, client_id: int) -> Any | None:
    """The ``websockets`` server connection of ``client_id`` (``.request``, ``.close``), or None."""
    return server._websock_server._live_connections.get(client_id)


# --------------------------------------------------------------------- uploads
def upload_in_progress(server: viser.ViserServer, transfer_uuid: str) -> Mapping[str, Any] | None:
    """The state viser keeps of one upload in progress, or None.

    Keys read: ``client_id``, ``filename``, ``total_bytes`` (declared), ``transferred_bytes``.
    """
    state: Mapping[str, Any] | None = server.gui._current_file_upload_states.get(transfer_uuid)
    return state


def uploads_in_progress(server: viser.ViserServer, client_id: int) -> int:
    """How many uploads ``client_id`` has started and not finished."""
    states = server.gui._current_file_upload_states
    return sum(1 for state in list(states.values()) if state["client_id"] == client_id)


def drop_upload(server: viser.ViserServer, transfer_uuid: str) -> None:
    """Forget an upload in progress (its buffered parts are freed; later parts are ignored)."""
    server.gui._current_file_upload_states.pop(transfer_uuid, None)


# ------------------------------------------------------------------- the check
@dataclass(frozen=True)
class Requirement:
    """One private thing this module relies on.

    Attributes:
        name: Dotted name in the error message, e.g. ``ViserServer._websock_server``.
        kind: ``"attribute"`` (``hasattr(owner, attribute)``), ``"instance"`` (an attribute
            set on ``owner`` itself, for names viser's compatibility shim would answer through
            ``__getattr__`` had viser dropped them), ``"field"`` (a dataclass
            field of the class ``owner``), ``"key"`` (a key of the TypedDict ``owner``),
            ``"annotation"`` (an attribute a class in ``owner``'s MRO declares) or
            ``"handler"`` (viser registered a handler for the message class ``attribute``).
        owner: The object holding it, from a server (``None`` only where no server is needed).
        attribute: The attribute, field or key name (for ``"handler"``: the message class name).
    """

    name: str
    kind: Literal["attribute", "instance", "field", "key", "annotation", "handler"]
    owner: Callable[[viser.ViserServer], Any]
    attribute: str


def _messages(_server: viser.ViserServer) -> Any:
    return viser_messages


def _gui_api(_server: viser.ViserServer) -> Any:
    return viser_gui_api


def _upload_state_type(_server: viser.ViserServer) -> Any:
    return getattr(viser_gui_api, "_FileUploadState", None)


def _websock(server: viser.ViserServer) -> Any:
    return server._websock_server


def _gui(server: viser.ViserServer) -> Any:
    return server.gui


def _first_input(server: viser.ViserServer) -> Any:
    inputs = server.gui._gui_input_handle_from_uuid
    return next(iter(inputs.values()), None)


def _first_input_state(server: viser.ViserServer) -> Any:
    handle = _first_input(server)
    return None if handle is None else handle._impl


def _fields(
    name: str, owner: Callable[[viser.ViserServer], Any], *fields: str
) -> list[Requirement]:
    return [Requirement(f"{name}.{f}", "field", owner, f) for f in fields]


REQUIREMENTS: tuple[Requirement, ...] = (
    *(
        Requirement(f"viser._messages.{cls}", "attribute", _messages, cls)
        for cls in (
            "GuiUpdateMessage",
            "FileTransferStartUpload",
            "FileTransferPart",
            "ShareUrlRequest",
            "ShareUrlDisconnect",
            "SetPositionMessage",
            "SetOrientationMessage",
            "RunJavascriptMessage",
        )
    ),
    *_fields("RunJavascriptMessage", lambda _s: RunJavascriptMessage, "source"),
    Requirement("SceneApi._websock_interface", "instance", lambda s: s.scene, "_websock_interface"),
    Requirement(
        "SceneApi._websock_interface.queue_message",
        "attribute",
        lambda s: s.scene._websock_interface,
        "queue_message",
    ),
    *_fields("SetPositionMessage", lambda _s: SetPositionMessage, "name", "position"),
    *_fields("SetOrientationMessage", lambda _s: SetOrientationMessage, "name", "wxyz"),
    Requirement(
        "viser._scene_handles._SceneNodeHandleState",
        "attribute",
        lambda _s: viser_scene_handles,
        "_SceneNodeHandleState",
    ),
    *_fields(
        "_SceneNodeHandleState",
        lambda _s: getattr(viser_scene_handles, "_SceneNodeHandleState", None),
        "name",
        "api",
        "position",
        "wxyz",
        "removed",
    ),
    Requirement("SceneNodeHandle._impl", "annotation", lambda _s: viser.SceneNodeHandle, "_impl"),
    Requirement(
        "SceneApi._queue_scene_message", "attribute", lambda s: s.scene, "_queue_scene_message"
    ),
    *_fields("GuiUpdateMessage", lambda _s: GuiUpdateMessage, "uuid", "updates"),
    *_fields(
        "FileTransferStartUpload",
        lambda _s: FileTransferStartUpload,
        "source_component_uuid",
        "transfer_uuid",
        "filename",
        "size_bytes",
    ),
    *_fields("FileTransferPart", lambda _s: FileTransferPart, "transfer_uuid", "content"),
    Requirement("viser._gui_api._FileUploadState", "attribute", _gui_api, "_FileUploadState"),
    *(
        Requirement(f"viser._gui_api._FileUploadState[{key!r}]", "key", _upload_state_type, key)
        for key in ("client_id", "filename", "total_bytes", "transferred_bytes")
    ),
    Requirement("ViserServer._websock_server", "attribute", lambda s: s, "_websock_server"),
    Requirement("ViserServer._thread_executor", "instance", lambda s: s, "_thread_executor"),
    Requirement("GuiApi._thread_executor", "instance", _gui, "_thread_executor"),
    Requirement("SceneApi._thread_executor", "instance", lambda s: s.scene, "_thread_executor"),
    Requirement("WebsockServer._incoming_handlers", "attribute", _websock, "_incoming_handlers"),
    Requirement("WebsockServer._client_connect_cb", "attribute", _websock, "_client_connect_cb"),
    Requirement("WebsockServer._live_connections", "attribute", _websock, "_live_connections"),
    Requirement("WebsockServer.unregister_handler", "attribute", _websock, "unregister_handler"),
    *(
        Requirement(f"WebsockServer._incoming_handlers[{cls}]", "handler", _websock, cls)
        for cls in ("GuiUpdateMessage", "FileTransferStartUpload", "FileTransferPart")
    ),
    Requirement(
        "GuiApi._gui_input_handle_from_uuid", "attribute", _gui, "_gui_input_handle_from_uuid"
    ),
    Requirement(
        "GuiApi._current_file_upload_states", "attribute", _gui, "_current_file_upload_states"
    ),
    Requirement("GUI input handle._impl", "attribute", _first_input, "_impl"),
    Requirement("GUI input handle._impl.uuid", "attribute", _first_input_state, "uuid"),
    Requirement("GUI input handle._impl.value", "attribute", _first_input_state, "value"),
)
"""Everything :func:`check_viser_internals` verifies, in the order it checks them."""


def _present(requirement: Requirement, owner: Any) -> bool:
    if requirement.kind == "attribute":
        try:  # viser's handles answer unknown names through ``__getattr__``, which may recurse
            getattr(owner, requirement.attribute)
        except Exception:
            return False
        return True
    if requirement.kind == "instance":
        return requirement.attribute in vars(owner)
    if requirement.kind == "field":
        return dataclasses.is_dataclass(owner) and requirement.attribute in {
            f.name for f in dataclasses.fields(owner)
        }
    if requirement.kind == "key":
        return requirement.attribute in getattr(owner, "__annotations__", {})
    if requirement.kind == "annotation":
        return any(
            requirement.attribute in vars(cls).get("__annotations__", {}) for cls in owner.__mro__
        )
    cls = getattr(viser_messages, requirement.attribute, None)
    return bool(getattr(owner, "_incoming_handlers", {}).get(cls))


def check_viser_internals(server: viser.ViserServer) -> None:
    """Verify every private thing in :data:`REQUIREMENTS` exists on the installed viser.

    Call it with a started server, after the GUI has at least one input (the GUI handle
    checks are skipped on a server without inputs).

    Raises:
        ViserInternalsError: Naming the first missing attribute, field, key or handler and
            the installed viser version.
    """
    for requirement in REQUIREMENTS:
        try:
            owner = requirement.owner(server)
        except Exception:  # an earlier link of the chain is missing: it is named first
            owner = None
        if owner is None:
            if requirement.name.startswith("GUI input handle") and not _first_input_present(server):
                continue
            raise ViserInternalsError(_missing(requirement.name))
        if not _present(requirement, owner):
            raise ViserInternalsError(_missing(requirement.name))


def _first_input_present(server: viser.ViserServer) -> bool:
    inputs = getattr(getattr(server, "gui", None), "_gui_input_handle_from_uuid", None)
    return isinstance(inputs, Mapping) and len(inputs) > 0


__all__ = [
    "SUPPORTED_VISER",
    "REQUIREMENTS",
    "PAGE_DEV_SETTINGS",
    "PAGE_STORAGE_PREFIX",
    "RunJavascriptMessage",
    "ConnectCallback",
    "FileTransferPart",
    "FileTransferStartUpload",
    "GuiUpdate",
    "GuiUpdateMessage",
    "Handler",
    "Requirement",
    "ShareUrlDisconnect",
    "SetOrientationMessage",
    "SetPositionMessage",
    "ShareUrlRequest",
    "UploadPart",
    "UploadStart",
    "ViserInternalsError",
    "check_viser_internals",
    "drop_upload",
    "gui_input",
    "gui_uuid",
    "live_connection",
    "on_websocket_connect_first",
    "route_callbacks",
    "run_javascript",
    "set_node_pose",
    "set_node_position",
    "stored_value",
    "unregister_handlers",
    "upload_in_progress",
    "uploads_in_progress",
    "wrap_handlers",
]
