"""The built site in a real browser: headless Chromium (the system's, through playwright).

The site of the small tour is served on 127.0.0.1; Chromium opens the home page, the Robot API
page and an example page, and checks that each renders with its navigation, its search box
(which finds pages: the search index and its worker load) and its images, and that nothing is
requested from anywhere but the local server.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pinarm.viz import browser

REASON = browser.unavailable()
pytestmark = pytest.mark.skipif(REASON is not None, reason=str(REASON))

IMAGES = "Array.from(document.images).map(i => [i.currentSrc, i.complete, i.naturalWidth])"


@pytest.fixture(scope="module")
def chromium():
    with browser.launch() as instance:
        yield instance


def _open(page, url: str) -> None:
    page.goto(url)
    page.wait_for_load_state("load")


def _navigation(page) -> list[str]:
    return page.locator("nav.md-nav--primary a.md-nav__link").evaluate_all(
        "links => links.map(a => a.textContent.trim())"
    )


def _images_loaded(page) -> list[tuple[str, bool, int]]:
    images = page.evaluate(IMAGES)
    assert all(complete and width > 0 for _, complete, width in images), images
    return images


def test_home_api_and_example_pages_render(chromium, site: Path) -> None:
    page = chromium.new_page(viewport={"width": 1280, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    with browser.serve(site) as base:
        foreign: list[str] = []
        page.on(
            "request",
            lambda r: None if r.url.startswith((base, "data:", "blob:")) else foreign.append(r.url),
        )
        _open(page, f"{base}/index.html")
        assert page.locator("article h1").first.inner_text().startswith("pinarm")
        links = _navigation(page)
        for title in ("Getting started", "Concepts", "Dynamics", "Worked examples", "pinarm.robot"):
            assert title in links, links
        assert len(_images_loaded(page)) >= 2  # the tour's index page and a playback

        search = page.locator("input.md-search__input")
        assert search.count() == 1
        search.click()  # opens the search panel (Material's search toggle)
        # The search worker builds its index first ("Initializing search"); then a query.
        page.wait_for_function(
            "() => { const m = document.querySelector('.md-search-result__meta');"
            " return m && m.textContent.trim() && !/initializing/i.test(m.textContent); }",
            timeout=60_000,
        )
        search.press_sequentially("aba", delay=50)  # key events: the search listens to keys
        page.wait_for_selector(".md-search-result__item", timeout=30_000)
        found = page.locator(".md-search-result__item").all_inner_texts()
        assert any("aba" in text for text in found), found[:3]

        _open(page, f"{base}/reference/pinarm/robot/")
        assert page.locator('[id="pinarm.robot.Robot"]').count() == 1
        assert page.locator('[id="pinarm.robot.Robot.rnea"]').count() == 1
        assert "pinarm.robot" in _navigation(page)
        assert page.locator("input.md-search__input").count() == 1
        assert "M(q) a + C(q, v) v + g(q)" in page.inner_text("article")

        _open(page, f"{base}/examples/planar_2r_tracking/")
        assert "Worked examples" in _navigation(page)
        assert page.locator("article table tbody tr").count() >= 1
        figures = _images_loaded(page)
        assert len(figures) >= 3 and all(src.endswith(".png") for src, _, _ in figures)
        playback = page.locator("article a[href$='.html']").first
        target = playback.get_attribute("href")
        playback.click()
        page.wait_for_selector("body[data-pinarm-ready='1']", timeout=30_000)
        assert page.url.endswith(target)
        assert page.evaluate("viewer.animator.actions.length") > 0
    assert errors == []
    assert foreign == []
    page.close()
