"""Headless Chromium for the viewer tests and the README screenshot (no pytest fixtures here).

Chromium comes from Debian (``apt-get install -y chromium``); Playwright only drives it
(never ``playwright install``). WebGL is software-rendered by SwiftShader through ANGLE
(``--use-gl=swiftshader`` would give a blank white picture). The flags that stop
background networking keep Chromium from hanging on a machine without network.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import time
from pathlib import Path

CHROMIUM = os.environ.get("RRRR_PIN_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-default-apps",
    "--disable-extensions",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-dev-shm-usage",
]
VIEWPORT = {"width": 960, "height": 640}


def chromium_missing() -> str | None:
    """Why the browser tests cannot run here, or None when they can."""
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "playwright is not installed (pip install playwright; never 'playwright install')"
    if not Path(CHROMIUM).exists():
        return f"chromium is not installed at {CHROMIUM} (apt-get install -y chromium)"
    return None


@contextlib.contextmanager
def browser():
    """A Playwright Chromium browser (Playwright gives it a fresh temporary profile), closed after."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as play:
        instance = play.chromium.launch(executable_path=CHROMIUM, args=FLAGS, timeout=30_000)
        try:
            yield instance
        finally:
            instance.close()


def open_viewer(instance, url: str, *, attempts: int = 3):
    """A page showing the meshcat viewer at ``url``, once its scene has the arm (retries the load)."""
    last = None
    for _ in range(attempts):
        page = instance.new_page(viewport=VIEWPORT)
        try:
            page.goto(url, wait_until="load", timeout=20_000)
            page.wait_for_function("() => window.viewer && window.viewer.scene", timeout=20_000)
            wait_for_meshes(page, "rrrr/arm", 10)
            return page
        except Exception as exc:  # a slow start: try a fresh page
            last = exc
            page.close()
    raise RuntimeError(f"the viewer at {url} did not load: {last}")


SCENE_QUERY = """(prefix) => {
    const out = [];
    window.viewer.scene.traverse((o) => {
        if (!o.isMesh && !o.isSprite && !o.isLine && !o.isPoints) return;
        let path = [], n = o, visible = true;
        while (n) {
            if (n.name) path.unshift(n.name);
            if (n.visible === false) visible = false;
            n = n.parent;
        }
        const name = path.join('/');
        if (!name.includes(prefix)) return;
        const m = o.material || {};
        const p = new o.position.constructor(); o.getWorldPosition(p);
        out.push({name, visible, type: o.type, colour: m.color ? m.color.getHex() : null,
                  opacity: m.opacity, transparent: !!m.transparent, world: [p.x, p.y, p.z]});
    });
    return out;
}"""


def scene_objects(page, prefix: str = "rrrr") -> list[dict]:
    """The drawable three.js objects whose scene path contains ``prefix``, with colour and position."""
    return page.evaluate(SCENE_QUERY, prefix)


def wait_for_meshes(page, prefix: str, count: int, *, timeout: float = 20.0) -> list[dict]:
    """Wait until at least ``count`` objects under ``prefix`` are in the page's scene."""
    deadline = time.monotonic() + timeout
    while True:
        objects = scene_objects(page, prefix)
        if len(objects) >= count or time.monotonic() > deadline:
            return objects
        time.sleep(0.1)


def wait_for_scene(page, *, timeout: float = 20.0) -> None:
    """Wait until the page's scene is complete (the exported page loads its commands in no fixed order).

    That is: the overlay has read the scene's description and drawn a frame, and every scene
    command of an exported page has been handled (``rrrrOverlay.complete``; a live page
    streams its commands in order: its animation, if any, is loaded).
    """
    page.wait_for_function("() => window.rrrrOverlay && window.rrrrOverlay.fitted > 0", timeout=timeout * 1000)
    page.wait_for_function("""() => { const s = window.rrrrOverlay;
        if (window.rrrrExpected !== undefined) return s.complete === true;
        return !s.info.steps.length || window.viewer.animator.actions.length; }""", timeout=timeout * 1000)
    rendered(page, timeout=timeout)


def rendered(page, *, timeout: float = 20.0) -> None:
    """Wait until the viewer has drawn what was changed (no render pending) and the overlay a frame after it."""
    page.wait_for_function("""(f0) => { const v = window.viewer, s = window.rrrrOverlay;
        return s.frame >= f0 + 2 && !v.needs_render; }""",
                           arg=page.evaluate("() => window.rrrrOverlay.frame"), polling="raf", timeout=timeout * 1000)


def show_time(page, seconds: float, *, timeout: float = 20.0) -> float | None:
    """Pause the animation at ``seconds`` [s] (clamped to it), then wait for a frame drawn at that time.

    That frame's overlay (panel, labels) and the arm's pose are the animation's at that time;
    returns the time [s] shown (None: the scene has no animation, nothing to seek).
    """
    shown = page.evaluate("""(t) => { const a = window.viewer.animator; if (!a.actions.length) return null;
        a.pause(); a.seek(t); window.viewer.set_dirty(); return Math.max(...a.actions.map((x) => x.time)); }""",
                          seconds)
    if shown is None:  # no animation: the scene as drawn
        rendered(page, timeout=timeout)
        return None
    page.wait_for_function("""([t, f0]) => { const s = window.rrrrOverlay;
        return s.frame > f0 && s.time !== null && Math.abs(s.time - t) < 1e-9 && !window.viewer.needs_render; }""",
                           arg=[shown, page.evaluate("() => window.rrrrOverlay.frame")], polling="raf",
                           timeout=timeout * 1000)
    return shown


def seek(page, fraction: float) -> float | None:
    """Pause the scene's animation at ``fraction`` (0..1) of its duration; waits for that frame (:func:`show_time`)."""
    return show_time(page, fraction * page.evaluate("() => window.viewer.animator.duration"))


def seek_end(page) -> None:
    """Show the last frame of the animation (the solution)."""
    seek(page, 1.0)


def screenshot(page, path: Path | None = None) -> bytes:
    """A PNG of the page (also written to ``path`` when given), once what was changed is drawn."""
    rendered(page)
    data = page.screenshot(type="png")
    if path is not None:
        Path(path).write_bytes(data)
    return data


def render_html(html_path: Path, png_path: Path | None = None) -> bytes:
    """Render an exported HTML scene file in headless Chromium; the screenshot's PNG bytes."""
    with browser() as instance:
        page = instance.new_page(viewport=VIEWPORT)
        page.goto(Path(html_path).resolve().as_uri(), wait_until="load", timeout=30_000)
        page.wait_for_function("() => window.viewer && window.viewer.scene", timeout=20_000)
        wait_for_meshes(page, "rrrr/arm", 10)
        wait_for_scene(page)
        seek_end(page)
        return screenshot(page, png_path)


def require_chromium() -> None:
    """Skip (locally) or fail (in CI, env CI=true) when headless Chromium cannot run."""
    import pytest

    why = chromium_missing()
    if why is None:
        return
    if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
        pytest.fail(f"browser tests need Chromium in CI: {why}")
    pytest.skip(why)


ARM_POINT_JS = """(path) => { const root = window.viewer.scene_tree.find(['meshcat', 'rrrr']).object;
    let found = null;
    window.viewer.scene.traverse((o) => {
        let names = [], n = o; while (n) { if (n.name) names.unshift(n.name); n = n.parent; }
        if (found === null && names.join('/').endsWith(path)) {
            const p = new o.position.constructor(); o.getWorldPosition(p); root.worldToLocal(p);
            found = [p.x, p.y, p.z]; }
    }); return found; }"""


def arm_point(page, path: str) -> list[float] | None:
    """Position [m] of the object at scene path ``path`` in the arm's own (URDF world) frame.

    Measured in the page, so it includes meshcat's z-up rotation and the viewer's
    centring shift, undone through the ``meshcat/rrrr`` node.
    """
    return page.evaluate(ARM_POINT_JS, path)


def changed_pixels(png_a: bytes, png_b: bytes, *, threshold: int = 40) -> int:
    """How many pixels differ by more than ``threshold`` (sum over RGB) between two PNGs."""
    import io

    import numpy as np
    from PIL import Image

    a = np.asarray(Image.open(io.BytesIO(png_a)).convert("RGB"), dtype=int)
    b = np.asarray(Image.open(io.BytesIO(png_b)).convert("RGB"), dtype=int)
    return int((np.abs(a - b).sum(axis=2) > threshold).sum())


def listening_sockets(pid: int) -> list[tuple[str, int]]:
    """(address, port) of every TCP socket in LISTEN state that process ``pid`` holds (from /proc)."""
    import ipaddress

    inodes = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    for fd in fd_dir.iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = []
    for table, size in (("/proc/net/tcp", 4), ("/proc/net/tcp6", 16)):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            local, state, inode = fields[1], fields[3], fields[9]
            if state != "0A" or inode not in inodes:  # 0A = LISTEN
                continue
            hex_addr, hex_port = local.split(":")
            raw = bytes.fromhex(hex_addr)
            # /proc prints the address as host-order 32-bit words
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            address = ipaddress.ip_address(raw) if size == 4 else ipaddress.IPv6Address(raw)
            found.append((str(address), int(hex_port, 16)))
    return found


def is_loopback(address: str) -> bool:
    """True for 127.0.0.0/8 and ::1 (and IPv4-mapped loopback)."""
    import ipaddress

    ip = ipaddress.ip_address(address)
    if getattr(ip, "ipv4_mapped", None) is not None:
        ip = ip.ipv4_mapped
    return ip.is_loopback
