"""The site's build: strict, offline, every page generated, every public object documented."""

from __future__ import annotations

import html
import importlib
import inspect
import json
import pkgutil
import re
from pathlib import Path
from types import SimpleNamespace

import griffe
import pinarm_site
import pytest
from mkdocs.exceptions import PluginError

import pinarm
from pinarm.examples import tour


def _html(site: Path, page: str) -> str:
    return (site / page / "index.html").read_text(encoding="utf-8")


def test_pages_of_every_area_and_example(site: Path, tour_dir: Path) -> None:
    for page in (
        "",
        "getting-started",
        "concepts",
        "guide/robots",
        "guide/dynamics",
        "guide/closed-forms",
        "guide/simulation",
        "guide/controllers",
        "guide/qp",
        "guide/analysis",
        "guide/visualisation",
        "guide/benchmarks",
        "benchmarks/RESULTS",
        "changelog",
        "examples",
        "reference",
    ):
        assert (site / page / "index.html").is_file(), page
    assert (site / "tour-index.png").is_file() and (site / "playback.png").is_file()
    assert (site / "benchmarks" / "results" / "scaling.png").is_file()
    assert "Unreleased" in _html(site, "changelog")
    results = json.loads((tour_dir / "results.json").read_text())
    overview = _html(site, "examples")
    for key in results:
        page = _html(site, f"examples/{key}")
        title = re.search(r"<h1[^>]*>(.*?)<", page, re.S).group(1)
        assert html.unescape(title).strip() == results[key]["title"]
        assert f'href="{key}/"' in overview
        for path in results[key]["playbacks"] + results[key]["shown_figures"]:
            assert (site / "examples" / key / Path(path).name).is_file(), path
            assert f'"{Path(path).name}"' in page, path


def test_example_page_shows_the_tour_numbers(site: Path, tour_dir: Path) -> None:
    """The notes' computed torque: τ(1 s) beside the printed value, errata marked."""
    page = _html(site, "examples/planar_2r_computed_torque")
    entry = json.loads((tour_dir / "results.json").read_text())["planar_2r_computed_torque"]
    rows = re.findall(r"<tr>(.*?)</tr>", page, re.S)
    assert len(rows) == len(entry["rows"]) + 1  # the header
    assert "231.96" in page
    assert page.count("<strong>erratum</strong>") == sum(
        r["verdict"] == "erratum" for r in entry["rows"]
    )
    tracking = _html(site, "examples/planar_2r_tracking")
    assert tracking.count("<img ") == len(
        json.loads((tour_dir / "results.json").read_text())["planar_2r_tracking"]["shown_figures"]
    )
    assert re.search(r'<a href="[^"]+\.html">', tracking)


def test_example_markdown_escapes_cells() -> None:
    entry = {
        "title": "t",
        "source": "notes §1 | exam",
        "rows": [
            {
                "quantity": "M [kg m²]",
                "value": [[1.0, 2.0]],
                "printed": ["1.00"],
                "verdict": "erratum",
                "note": "a | b [1] [m/s²] *x* <b>",
            },
        ],
        "checks": {"ok": True, "bad": False},
    }
    text = pinarm_site.example_markdown("k", entry, Path("."))
    row = next(line for line in text.splitlines() if line.startswith("| M"))
    assert row.count(" | ") == 4  # five cells: every | of the text escaped
    assert r"\[1\] \[m/s²\]" in row and r"\*x\*" in row and "&lt;b&gt;" in row
    assert "`[[1, 2]]`" in row and "**erratum**" in row
    assert "✗ **failed** bad" in text


def test_network_references_are_found() -> None:
    page = """<html><head>
      <link rel="stylesheet" href="https://cdn.example/x.css">
      <link rel="preconnect" href="//fonts.example">
      <script src="http://cdn.example/x.js"></script>
      <style>body { background: url("https://img.example/a.png") } @import 'https://b.example/c.css';</style>
      <meta http-equiv="refresh" content="0; url=https://away.example/">
      </head><body>
      <img src="local.png" srcset="a.png 1x, https://img.example/b.png 2x">
      <div style="background-image: url(//img.example/c.png)"></div>
      <iframe src="https://frame.example/"></iframe>
      <a href="https://github.com/stack-of-tasks/pinocchio">a plain link</a>
      <img src="data:image/png;base64,AAAA"><script src="assets/local.js"></script>
    </body></html>"""
    found = pinarm_site.page_references(page)
    assert len(found) == 9, found
    assert not any("github.com" in f for f in found)
    assert pinarm_site.css_references(
        "a { b: url(x.svg) } c { d: url('https://e.example/f') }"
    ) == ["https://e.example/f"]


def test_network_reference_fails_the_build(tmp_path: Path, tour_dir: Path) -> None:
    site = tmp_path / "site"
    (site / "guide").mkdir(parents=True)
    (site / "guide" / "index.html").write_text('<script src="https://cdn.example/x.js"></script>')
    (site / "assets.css").write_text("x { y: url(https://fonts.example/z.woff2) }")
    pinarm_site._state["results"] = json.loads((tour_dir / "results.json").read_text())
    with pytest.raises(PluginError, match=r"guide/index.html: <script src>: https://cdn"):
        pinarm_site.on_post_build(SimpleNamespace(site_dir=str(site)))
    assert set(pinarm_site.site_references(site)) == {"guide/index.html", "assets.css"}


def test_built_site_is_offline(site: Path) -> None:
    assert pinarm_site.site_references(site) == {}


def test_missing_tour_results_say_how_to_make_them(tmp_path: Path, build_site) -> None:
    result = build_site(tmp_path / "no-tour", tmp_path / "site")
    assert result.returncode != 0
    assert "run `make tour`" in result.stderr


# ------------------------------------------------------------------------------- reference
def _public_modules() -> list[str]:
    names = ["pinarm"]
    for info in pkgutil.walk_packages(pinarm.__path__, "pinarm."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return names


def _public_objects() -> list[tuple[str, object]]:
    """Every public function and class defined in a public module, and their public methods
    and properties: (dotted path, object), found by importing (not by griffe, which the site
    uses)."""
    found = []
    for name in _public_modules():
        module = importlib.import_module(name)
        for attr, obj in vars(module).items():
            if attr.startswith("_") or getattr(obj, "__module__", None) != name:
                continue
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            found.append((f"{name}.{attr}", obj))
            if inspect.isclass(obj):
                for member, value in vars(obj).items():
                    if member.startswith("_"):
                        continue
                    target = value.fget if isinstance(value, property) else value
                    if isinstance(target, staticmethod | classmethod):
                        target = target.__func__
                    if inspect.isfunction(target):
                        found.append((f"{name}.{attr}.{member}", target))
    return found


def _has_docstring(obj: object) -> bool:
    """Its own docstring (not inherited, not the signature a dataclass writes in its place)."""
    doc = (obj.__doc__ or "").strip()
    return bool(doc) and not (inspect.isclass(obj) and doc.startswith(f"{obj.__name__}("))


def test_every_public_module_has_a_reference_page(site: Path) -> None:
    missing = [
        name
        for name in _public_modules()
        if not (site / "reference" / Path(*name.split(".")) / "index.html").is_file()
    ]
    assert missing == []


def test_every_public_function_and_class_is_documented(site: Path) -> None:
    """Each has a docstring and an anchor (its dotted path) in the API reference."""
    anchors: set[str] = set()
    for page in (site / "reference").rglob("index.html"):
        anchors.update(re.findall(r'id="(pinarm\.[^"]+)"', page.read_text(encoding="utf-8")))
    objects = _public_objects()
    assert len(objects) > 300
    undocumented = [path for path, obj in objects if not _has_docstring(obj)]
    unreferenced = [path for path, _ in objects if path not in anchors]
    assert undocumented == [], f"{len(undocumented)} without a docstring: {undocumented}"
    assert unreferenced == [], f"{len(unreferenced)} missing from the reference: {unreferenced}"


def test_package_pages_link_their_exports(site: Path) -> None:
    page = _html(site, "reference/pinarm")
    assert 'href="robot/#pinarm.robot.Robot"' in page
    control = _html(site, "reference/pinarm/control")
    for name in pinarm.control.__all__:
        assert f"<code>{name}</code>" in control, name


def test_every_example_of_the_tour_gets_a_page() -> None:
    results = {key: {} for key in tour.examples()}
    nav = pinarm_site.examples_nav(results)
    assert [next(iter(item.values())) for item in nav[1:]] == [
        f"examples/{key}/index.md" for key in tour.examples()
    ]


def test_docstring_roles_become_links(caplog: pytest.LogCaptureFixture) -> None:
    modules = {
        "__init__.py": '"""See :mod:`demo.a` and :func:`.a.f`."""\nfrom demo.a import C\n',
        "a.py": (
            '"""Module: :func:`f`, :class:`C`, :meth:`C.m`."""\n'
            "import concurrent.futures\n"
            "def f():\n"
            '    """:class:`~demo.C` (re-exported), :class:`concurrent.futures.Executor`,'
            ' :exc:`OSError`, :func:`_hidden`, :func:`nowhere`."""\n'
            "def _hidden(): ...\n"
            "class C:\n"
            '    """:meth:`m` of the class."""\n'
            "    def m(self): ...\n"
        ),
    }
    extensions = griffe.load_extensions(pinarm_site.RSTRoles())
    with (
        caplog.at_level("WARNING"),
        griffe.temporary_visited_package(
            "demo",
            modules,
            extensions=extensions,
            resolve_aliases=True,
            modules_collection=griffe.ModulesCollection(),
        ) as pkg,
    ):
        assert pkg.docstring.value == "See [`demo.a`][demo.a] and [`a.f`][demo.a.f]."
        a = pkg["a"]
        assert a.docstring.value == (
            "Module: [`f`][demo.a.f], [`C`][demo.a.C], [`C.m`][demo.a.C.m]."
        )
        assert a["f"].docstring.value == (
            "[`C`][demo.a.C] (re-exported), `concurrent.futures.Executor`, `OSError`, "
            "`_hidden`, `nowhere`."
        )
        assert a["C"].docstring.value == "[`m`][demo.a.C.m] of the class."
    unresolved = [r.getMessage() for r in caplog.records if "refers to no" in r.getMessage()]
    assert len(unresolved) == 1
    assert unresolved[0].endswith("demo/a.py:4: :func:`nowhere` refers to no object")


def test_example_pages_show_every_figure_of_the_tour(site: Path, tour_dir: Path) -> None:
    from helpers import assert_every_figure_shown

    pages = sorted((site / "examples").rglob("index.html"))
    assert len(pages) == 1 + len(json.loads((tour_dir / "results.json").read_text()))
    assert_every_figure_shown(tour_dir, pages, shown=site / "examples")
