"""Messages a browser sends, as the websocket tests build them."""

from collections.abc import Sequence


def click_message(
    name: str,
    origin: Sequence[float] = (0.0, 0.0, 0.0),
    direction: Sequence[float] = (1.0, 0.0, 0.0),
) -> dict:
    """A click on scene node ``name`` along the ray ``origin + t direction``."""
    return {
        "type": "SceneNodeClickMessage",
        "name": name,
        "instance_index": None,
        "ray_origin": tuple(float(c) for c in origin),
        "ray_direction": tuple(float(c) for c in direction),
        "screen_pos": (0.5, 0.5),
        "modifier": None,
        "owner": "",
    }
