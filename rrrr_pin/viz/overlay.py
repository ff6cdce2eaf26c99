"""The viewer page's overlay: a panel of numbers, a legend, labels that never overlap, a framing camera.

:func:`publish` stores the scene's description (JSON) on the meshcat node ``rrrr/info`` (as the
property ``rrrr_info``), so it reaches the exported page and the live page alike, in the
scene's own commands. :data:`PAGE_HTML` is the ``<style>`` and ``<script>`` that read it, put
into the exported page (:func:`inject`) and into the live server's viewer page. The script:

* fits the camera once per description (and on resize): it looks along ``view.direction``
  and backs off until every point of ``view.points`` projects inside the part of the window
  the panel leaves free, with a margin; the orbit controls then turn about the scene's centre;
* shows the panel (title, rows, the current step of the animation, read from meshcat's own
  animation actions) and the legend;
* places each label near the projection of its 3-D anchor, joined to it by a leader line,
  at the first of a ring of candidate spots that stays in the window and clears the target,
  the panel, the legend, meshcat's controls and the labels already placed (every frame the
  camera or an anchor moves). A label with a ``node`` follows the animation: its anchor is
  ``local`` in that scene node's frame, read from the node's current (animated) transform.

``window.rrrrOverlay`` gives the page's state to tests: ``info`` (the description),
``fitted`` (how many times the camera was fitted), ``frame`` (frames drawn), ``time`` (the
animation's time [s] at the last frame drawn, or null) and ``complete`` (an exported page: every
scene command handled; they load in no fixed order, so the animation's pose is then written
again over any transform handled after it; null on the live page). Nothing here prints.
"""

from __future__ import annotations

import json

__all__ = ["INFO_PATH", "INFO_PROPERTY", "PAGE_HTML", "publish", "inject"]

INFO_PATH = "rrrr/info"
INFO_PROPERTY = "rrrr_info"

_STYLE = """<style>
#rrrr-overlay { position: fixed; inset: 0; pointer-events: none; font: 13px/1.35 system-ui, sans-serif;
  color: #1d2330; z-index: 5; }
#rrrr-overlay .rrrr-box { position: absolute; background: rgba(255,255,255,0.88); border-radius: 6px;
  box-shadow: 0 1px 4px rgba(0,0,0,0.25); padding: 8px 10px; }
#rrrr-overlay .rrrr-panel { left: 10px; top: 10px; max-width: 330px; font-size: 12px; }
#rrrr-overlay .rrrr-panel h1 { font-size: 14px; margin: 0 0 4px 0; }
#rrrr-overlay .rrrr-panel td { padding: 0 6px 0 0; vertical-align: top; white-space: nowrap; }
#rrrr-overlay .rrrr-panel td:first-child { color: #5a6273; }
#rrrr-overlay .rrrr-step { margin-top: 4px; font-variant-numeric: tabular-nums; color: #7a3800; }
#rrrr-overlay .rrrr-legend { left: 10px; bottom: 10px; }
#rrrr-overlay .rrrr-legend div { white-space: nowrap; }
#rrrr-overlay .rrrr-swatch { display: inline-block; width: 18px; height: 10px; margin-right: 6px;
  border-radius: 2px; vertical-align: middle; }
#rrrr-overlay .rrrr-label { position: absolute; padding: 2px 7px; border-radius: 10px; border: 2px solid;
  background: rgba(255,255,255,0.92); white-space: nowrap; font-weight: 600; }
#rrrr-overlay svg { position: absolute; left: 0; top: 0; width: 100%; height: 100%; }
</style>"""

_SCRIPT = r"""<script>
(function () {
  const state = { info: null, text: null, fitted: 0, key: "", last: 0, frame: 0, time: null, complete: null };
  window.rrrrOverlay = state;
  const FOV = 40;  // degrees, vertical: less distortion than meshcat's 75
  const root = document.createElement("div"); root.id = "rrrr-overlay";
  const make = (tag, cls, parent, text) => { const e = document.createElement(tag);
    if (cls) e.className = cls; if (text !== undefined) e.textContent = text; parent.appendChild(e); return e; };
  const svgNS = "http://www.w3.org/2000/svg";
  function node(v, names) { let n = v.scene_tree; for (const k of names) { n = n && n.children[k]; } return n; }
  function V3(v, p) { return new v.camera.position.constructor(p[0], p[1], p[2]); }
  function frame(v) { const m = node(v, ["meshcat"]).object; m.updateMatrixWorld(); return m.matrixWorld; }
  function W(v, p) { return V3(v, p).applyMatrix4(frame(v)); }  // the arm's z-up frame to three.js's world
  function Wd(v, p) { return V3(v, p).transformDirection(frame(v)); }
  function size(v) { const d = v.dom_element; return [d.offsetWidth || innerWidth, d.offsetHeight || innerHeight]; }
  function screen(v, p) { const [w, h] = size(v); const q = W(v, p).project(v.camera);
    return [(q.x + 1) / 2 * w, (1 - q.y) / 2 * h, q.z]; }
  function boxOf(e) { const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; }
  const hit = (a, b) => a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
  function build(v, info) {
    root.textContent = ""; if (!root.parentNode) document.body.appendChild(root);
    const panel = make("div", "rrrr-box rrrr-panel", root);
    make("h1", "", panel, info.title);
    const table = make("table", "", panel);
    for (const [k, val] of info.rows) {
      const tr = make("tr", "", table); make("td", "", tr, k); make("td", "", tr, val); }
    state.step = make("div", "rrrr-step", panel, "");
    const legend = make("div", "rrrr-box rrrr-legend", root);
    for (const item of info.legend) { const row = make("div", "", legend);
      const sw = make("span", "rrrr-swatch", row); sw.style.background = item.colour;
      if (item.opacity !== undefined) sw.style.opacity = item.opacity;
      if (item.kind === "ghost") { sw.style.height = "6px"; sw.style.border = "1px solid " + item.colour; }
      if (item.kind === "line") { sw.style.height = "3px"; }
      if (item.kind === "dot") { sw.style.width = sw.style.height = "10px"; sw.style.borderRadius = "5px"; }
      make("span", "", row, item.text); }
    state.svg = document.createElementNS(svgNS, "svg"); root.appendChild(state.svg);
    state.labels = info.labels.map((l) => { const e = make("div", "rrrr-label", root, l.text);
      e.style.borderColor = l.colour; return e; });
    state.panel = panel; state.legend = legend; state.key = "";
    const folder = v.gui && v.gui.__folders && v.gui.__folders.Scene; if (folder) folder.close();
    if (!state.listening) { state.listening = true;
      v.controls.addEventListener("start", () => { state.touched = true; }); }
    state.touched = false; fit(v, info); state.fitted += 1;
  }
  function meshes(v) { const out = [], top = node(v, ["meshcat", "rrrr"]);
    if (top && top.object) top.object.traverse((o) => { let n = o, skip = false;
      while (n) { if (n.name === "floor" || n.visible === false) skip = true; n = n.parent; }
      if (o.isMesh && !skip) out.push(o); });
    return out; }
  function corners(v) { const out = [];  // of every mesh's bounding box, in the world
    for (const o of meshes(v)) { const g = o.geometry; if (!g.boundingBox) g.computeBoundingBox();
      const b = g.boundingBox; o.updateMatrixWorld();
      for (let i = 0; i < 8; i++) out.push(V3(v, [i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y,
                                                  i & 4 ? b.max.z : b.min.z]).applyMatrix4(o.matrixWorld)); }
    return out; }
  function fit(v, info) {
    state.meshes = meshes(v).length;
    const view = info.view, cam = v.camera, [w, h] = size(v);
    cam.fov = FOV;
    const d = Wd(v, view.direction), up = Wd(v, [0, 0, 1]);
    const right = d.clone().negate().cross(up).normalize(), upv = right.clone().cross(d.clone().negate());
    const pts = view.points.map((p) => W(v, p)).concat(corners(v));
    const left = boxOf(state.panel)[2] + 16, free = [left, 12, w - 12, h - 12];
    const rx = [2 * free[0] / w - 1, 2 * free[2] / w - 1], ry = [1 - 2 * free[3] / h, 1 - 2 * free[1] / h];
    const tanV = Math.tan(cam.fov * Math.PI / 360), tanH = tanV * w / h, margin = 0.86;
    const aim = V3(v, [0, 0, 0]);
    pts.forEach((p) => aim.add(p)); aim.multiplyScalar(1 / pts.length);
    let dist = 1e-6;
    for (const p of pts) { const r = p.clone().sub(aim);
      dist = Math.max(dist, r.dot(d) + 2 * Math.abs(r.dot(right)) / (tanH * (rx[1] - rx[0]) * margin),
                      r.dot(d) + 2 * Math.abs(r.dot(upv)) / (tanV * (ry[1] - ry[0]) * margin)); }
    cam.parent.updateMatrixWorld();
    const put = () => { cam.position.copy(cam.parent.worldToLocal(aim.clone().add(d.clone().multiplyScalar(dist))));
      v.controls.target.copy(cam.parent.worldToLocal(aim.clone())); cam.near = dist / 200; cam.far = dist * 50;
      cam.updateProjectionMatrix(); v.controls.update(); cam.updateMatrixWorld(); };
    for (let pass = 0; pass < 6; pass++) {  // refine on the real projection (perspective)
      put();
      const ndc = pts.map((p) => p.clone().project(cam)).filter((q) => q.z < 1);
      const xs = ndc.map((q) => q.x), ys = ndc.map((q) => q.y);
      const x0 = Math.min(...xs), x1 = Math.max(...xs), y0 = Math.min(...ys), y1 = Math.max(...ys);
      const grow = Math.max((x1 - x0) / ((rx[1] - rx[0]) * margin), (y1 - y0) / ((ry[1] - ry[0]) * margin));
      aim.add(right.clone().multiplyScalar(((x0 + x1) / 2 - (rx[0] + rx[1]) / 2) * tanH * dist))
         .add(upv.clone().multiplyScalar(((y0 + y1) / 2 - (ry[0] + ry[1]) / 2) * tanV * dist));
      dist *= Math.min(Math.max(grow, 0.5), 2);
    }
    put(); v.set_dirty();
  }
  function now(v) { const a = v.animator; if (!a || !a.actions.length) return null;
    let t = Math.max(...a.actions.map((x) => x.time));
    if (!a.playing && t === 0 && state.last > 0) t = state.last;
    state.last = t; return t; }
  function stepText(v, info) { if (!info.steps.length) return "";
    const t = now(v); if (t === null) return info.steps[info.steps.length - 1].text;
    let s = info.steps[0]; for (const x of info.steps) { if (x.t <= t + 1e-6) s = x; } return s.text; }
  function anchorOf(v, l) {  // [x, y, depth] on screen of a label's anchor, animated when it has a node
    const n = l.node ? node(v, ["meshcat", ...l.node.split("/")]) : null;
    if (!n || !n.object) return screen(v, l.anchor);
    n.object.updateWorldMatrix(true, false);
    const [w, h] = size(v), q = V3(v, l.local).applyMatrix4(n.object.matrixWorld).project(v.camera);
    return [(q.x + 1) / 2 * w, (1 - q.y) / 2 * h, q.z]; }
  function place(v, info) {
    const [w, h] = size(v), cam = v.camera; cam.updateMatrixWorld();
    const anchors = info.labels.map((l) => anchorOf(v, l));
    const key = [w, h, ...cam.matrixWorld.elements.map((x) => x.toFixed(5)),
                 ...anchors.map((a) => a[0].toFixed(1) + ":" + a[1].toFixed(1))].join(",");
    if (key === state.key) return; state.key = key;
    const blocked = [boxOf(state.panel), boxOf(state.legend)].map((b) => [b[0] - 6, b[1] - 6, b[2] + 6, b[3] + 6]);
    if (v.gui && v.gui.domElement) blocked.push(boxOf(v.gui.domElement));
    if (info.target) { const c = screen(v, info.target.centre);
      const up = new v.camera.position.constructor(0, 1, 0).applyQuaternion(cam.quaternion);
      const q = W(v, info.target.centre).add(up.multiplyScalar(info.target.radius)).project(cam);
      const r = 1.2 * Math.hypot((q.x + 1) / 2 * w - c[0], (1 - q.y) / 2 * h - c[1]) + 6;
      blocked.push([c[0] - r, c[1] - r, c[0] + r, c[1] + r]); }
    while (state.svg.firstChild) state.svg.removeChild(state.svg.firstChild);
    const turns = [45, 135, -45, -135, 90, -90, 0, 180, 22, 158, -22, -158, 68, 112, -68, -112];
    info.labels.forEach((l, i) => {
      const e = state.labels[i], a = anchors[i], lw = e.offsetWidth, lh = e.offsetHeight;
      let best = null;
      for (const r of [28, 44, 64, 88, 116, 150, 190, 240, 300]) { for (const deg of turns) {
        const x = a[0] + r * Math.cos(deg * Math.PI / 180), y = a[1] - r * Math.sin(deg * Math.PI / 180);
        const b = [x - lw / 2, y - lh / 2, x + lw / 2, y + lh / 2];
        if (b[0] < 4 || b[1] < 4 || b[2] > w - 4 || b[3] > h - 4) continue;
        if (blocked.some((o) => hit(o, b))) continue; best = b; break; } if (best) break; }
      if (!best) best = [a[0] + 20, a[1] - 20 - lh, a[0] + 20 + lw, a[1] - 20];
      e.style.left = best[0] + "px"; e.style.top = best[1] + "px";
      blocked.push([best[0] - 3, best[1] - 3, best[2] + 3, best[3] + 3]);
      const px = Math.min(Math.max(a[0], best[0]), best[2]), py = Math.min(Math.max(a[1], best[1]), best[3]);
      const line = document.createElementNS(svgNS, "line");
      for (const [k, val] of [["x1", a[0]], ["y1", a[1]], ["x2", px], ["y2", py]]) line.setAttribute(k, val);
      line.setAttribute("stroke", l.colour); line.setAttribute("stroke-width", "2"); state.svg.appendChild(line);
      const dot = document.createElementNS(svgNS, "circle");
      for (const [k, val] of [["cx", a[0]], ["cy", a[1]], ["r", 3.5]]) dot.setAttribute(k, val);
      dot.setAttribute("fill", l.colour); state.svg.appendChild(dot);
    });
  }
  function resync(v) {  // the animation's pose written again, over any transform handled after it
    const a = v.animator; if (!a || !a.actions.length) return;
    const t = Math.max(...a.actions.map((x) => x.time));
    a.mixer.stopAllAction(); for (const x of a.actions) x.play(); a.seek(t); }
  function tick() {
    const v = window.viewer;
    try {
      if (v && v.scene_tree && v.camera) {
        const n = node(v, ["meshcat", "rrrr", "info"]), text = n && n.object ? n.object.rrrr_info : null;
        if (text && text !== state.text) { state.text = text; state.info = JSON.parse(text); build(v, state.info); }
        if (state.info && !state.touched && meshes(v).length !== state.meshes) { fit(v, state.info); state.key = ""; }
        if (state.info) { state.step.textContent = stepText(v, state.info); place(v, state.info); }
        const a = v.animator;
        state.time = a && a.actions.length ? Math.max(...a.actions.map((x) => x.time)) : null;
        if (window.rrrrExpected !== undefined && !state.complete) {
          state.complete = (window.rrrrHandled || 0) >= window.rrrrExpected;
          if (state.complete) resync(v);
        }
        state.frame += 1;
      }
    } catch (e) { console.error("rrrr overlay:", e); }
    requestAnimationFrame(tick);
  }
  addEventListener("resize", () => { const v = window.viewer;
    if (state.info && v) { fit(v, state.info); state.key = ""; } });
  requestAnimationFrame(tick);
})();
</script>"""

PAGE_HTML = _STYLE + _SCRIPT
"""The overlay's ``<style>`` and ``<script>``, to put just before a viewer page's ``</body>``."""


def publish(vis, info: dict) -> None:
    """Store ``info`` (JSON-able: title, rows, steps, labels, target, legend, view) for the page's overlay."""
    vis[INFO_PATH].set_property(INFO_PROPERTY, json.dumps(info, separators=(",", ":")))


_HANDLE = ".then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));"
"""How meshcat's exported page hands each of its scene commands to the viewer."""
_COUNTED = (".then(buffer => { viewer.handle_command_bytearray(new Uint8Array(buffer));"
            " window.rrrrHandled = (window.rrrrHandled || 0) + 1; });")


def inject(html: str) -> str:
    """``html`` (a meshcat viewer page) with the overlay put before its last ``</body>``.

    Each scene command the page loads is counted, so that the overlay knows when the scene
    is complete (``window.rrrrOverlay.complete``).
    """
    expected = html.count(_HANDLE)
    html = html.replace(_HANDLE, _COUNTED)
    page = f"<script>window.rrrrExpected = {expected};</script>" + PAGE_HTML
    at = html.rfind("</body>")
    return html + page if at < 0 else html[:at] + page + html[at:]
