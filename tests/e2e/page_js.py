"""Page-side snippets the browser tests and the browser benchmark share."""

JS_PROJECT = """([name, off]) => { const m = window.__viserMutable, o = m.nodeRefFromName[name];
  const V = o.position.constructor; const v = new V(off[0], off[1], off[2]);
  o.localToWorld(v); v.project(m.camera);
  const r = document.querySelector('canvas').getBoundingClientRect();
  return [r.left + (v.x + 1) / 2 * r.width, r.top + (1 - v.y) / 2 * r.height]; }"""
"""``page.evaluate(JS_PROJECT, [node, offset])``: the screen pixel of a point given in a scene
node's frame, through the page's live camera (to aim the real mouse at a gizmo arrow)."""


def wait_row_changed(page, dof: str, before: str, timeout_ms: float) -> None:
    """Wait until the Results table row of ``dof`` reads otherwise than ``before``."""
    page.wait_for_function(
        """([dof, before]) => { const r = [...document.querySelectorAll('tr')]
             .find(t => t.innerText.includes(dof));
           return r && r.innerText !== before; }""",
        arg=[dof, before],
        timeout=timeout_ms,
    )


def mouse_drag(page, node: str, start_offset, end_offset, steps: int, pause_ms: float = 40) -> None:
    """A real mouse drag in ``steps`` moves from one point of ``node``'s frame to another.

    The points are projected through the live camera (:data:`JS_PROJECT`), e.g. two points on a
    gizmo's arrow.
    """
    sx, sy = page.evaluate(JS_PROJECT, [node, list(start_offset)])
    ex, ey = page.evaluate(JS_PROJECT, [node, list(end_offset)])
    page.mouse.move(sx, sy)
    page.mouse.down()
    for i in range(1, steps + 1):
        page.mouse.move(sx + (ex - sx) * i / steps, sy + (ey - sy) * i / steps)
        page.wait_for_timeout(pause_ms)
    page.mouse.up()
