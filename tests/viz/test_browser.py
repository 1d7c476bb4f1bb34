"""The tour's pages in a real browser: headless Chromium (the system's, through playwright).

A small tour is written to tmp_path and served on 127.0.0.1; Chromium opens index.html (the
tables and figures load) and a playback (WebGL draws the robot, and the animation moves).
Skipped, with the reason, where playwright or Chromium is missing (`make test` installs Debian's
chromium when run as root).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest

from pinarm.viz import browser

REASON = browser.unavailable()
pytestmark = pytest.mark.skipif(REASON is not None, reason=str(REASON))


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def _foreground(image: np.ndarray) -> float:
    """Share of pixels that differ from their row's background (the page's gradient)."""
    background = np.median(image, axis=1, keepdims=True)
    return float((np.abs(image - background).sum(axis=2) > 40).mean())


@pytest.fixture(scope="module")
def chromium():
    with browser.launch() as instance:
        yield instance


@pytest.fixture
def site(tmp_path: Path, fake_tour):
    out = tmp_path / "tour"
    fake_tour.tour(["planar_2r_computed_torque", "fake_motion"], out=out, progress=False)
    with browser.serve(out) as base:
        yield base


def test_index_and_playback_render(chromium, site: str) -> None:
    page = chromium.new_page(viewport={"width": 960, "height": 640})
    foreign: list[str] = []
    page.on(
        "request", lambda r: None if r.url.startswith((site, "data:")) else foreign.append(r.url)
    )
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))

    page.goto(f"{site}/index.html")
    page.wait_for_load_state("load")
    assert "231.96" in page.inner_text("#planar_2r_computed_torque ~ table")
    assert page.locator("tr.erratum").count() >= 3
    sizes = page.evaluate(
        "Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.naturalHeight])"
    )
    assert len(sizes) >= 5
    assert all(complete and w > 0 and h > 0 for complete, w, h in sizes), sizes

    page.click("text=fake: computed-torque tracking")
    page.wait_for_selector("body[data-pinarm-ready='1']", timeout=30_000)
    assert page.url == f"{site}/fake_motion/tracking.html"
    assert page.evaluate("viewer.animator.actions.length") > 5
    assert page.evaluate("window.pinarm.frames") == 61
    # The canvas alone: hide the caption and meshcat's control panel.
    page.add_style_tag(content="#pinarm-info, .dg { display: none !important; }")
    canvas = page.locator("canvas")
    # On a loaded machine the headless compositor may lag: look again, up to 8 s, for a drawn
    # robot and then for a frame that differs from it.
    for _ in range(16):
        page.wait_for_timeout(500)
        first = _pixels(canvas.screenshot())
        if _foreground(first) > 0.003:
            break
    assert first.shape[0] > 300 and first.shape[1] > 500
    assert _foreground(first) > 0.003, "WebGL drew nothing but the background"
    moved = 0.0
    for _ in range(16):
        page.wait_for_timeout(500)
        second = _pixels(canvas.screenshot())
        moved = float((np.abs(first - second).sum(axis=2) > 40).mean())
        if moved > 0.0005:
            break
    assert moved > 0.0005, "screenshots up to 8 s apart are the same: the animation does not play"
    assert errors == []
    assert foreign == []
    page.close()


def test_a_playback_without_meshes_draws_its_joints_and_links(chromium, tmp_path: Path) -> None:
    import warnings

    import pinarm
    from pinarm.errors import MeshWarning
    from pinarm.sim import Trajectory
    from pinarm.viz import export_html

    urdf = Path(__file__).resolve().parents[1] / "data/packages/mesh_arm/urdf/mesh_arm.urdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshWarning)  # the point: its meshes do not resolve
        robot = pinarm.load(urdf, package_dirs=tmp_path)
    t = np.linspace(0.0, 1.0, 11)
    trajectory = Trajectory.from_samples(t, np.column_stack([t, t]), robot=robot)
    export_html(robot, trajectory, tmp_path / "bare.html", meshes=False)
    errors: list[str] = []
    with browser.serve(tmp_path) as base:
        page = chromium.new_page(viewport={"width": 800, "height": 600})
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(f"{base}/bare.html")
        page.wait_for_selector("body[data-pinarm-ready='1']", timeout=30_000)
        kinds = page.evaluate(
            "() => { const k = []; viewer.scene.getObjectByName('robot').traverse("
            "o => { if (o.isMesh) k.push(o.geometry.type); }); return k.sort(); }"
        )
        page.close()
    assert kinds == ["CylinderGeometry", "SphereGeometry", "SphereGeometry"]
    assert errors == []
