"""A gizmo drag's end over the websocket protocol (viser's drag-end message has no pose)."""

from .conftest import wait_clients
from .test_posture_ws import gizmo, settled, wait_until


def test_a_drag_ends_where_the_browser_last_put_it_even_if_a_sync_moved_the_gizmo(
    designer, ws_clients
):
    """viser's drag-end carries no pose: the end must not take a pose the server wrote since."""
    server, app = designer
    a = ws_clients()
    wait_clients(server, 1)
    settled(app)
    name = "/targets/right_hand"
    sent = (0.45, -0.15, 1.3)
    a.send(gizmo(name, sent, phase="start"))
    a.send(gizmo(name, sent))
    wait_until(lambda: app.state.scenario.task.targets["right_hand"].position_m == sent)
    app.scene.gizmos["right_hand"].position = (0.38, -0.2, 1.25)  # a racing study sync
    version = app.state.version
    a.send(gizmo(name, sent, phase="end"))
    wait_until(lambda: app.state.version > version)
    assert app.state.scenario.task.targets["right_hand"].position_m == sent
