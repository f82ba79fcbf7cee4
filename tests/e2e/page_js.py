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
