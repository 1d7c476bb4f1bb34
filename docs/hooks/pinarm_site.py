"""The MkDocs hook of pinarm's site: generated pages and the offline check.

- **API reference**: one page per public module of pinarm (no part of its dotted path starts
  with ``_``), ``reference/pinarm/.../NAME.md``, rendered by mkdocstrings from the docstrings.
  A package's page shows its docstring, what it defines itself and a table of what it
  re-exports, linked to the definitions (each object is documented once, where it is defined).
- **Worked examples**: one page per example of the tour, ``examples/KEY/index.md``, written
  from the tour's ``results.json`` (its results table, checks, figures and playbacks, copied
  into the site beside the page) and an overview page. The tour's output folder is
  ``$PINARM_DOCS_TOUR``, else ``tour/`` beside ``mkdocs.yml`` (``make tour`` writes it).
- **Offline**: after the build every HTML page of the site is scanned (:func:`site_references`);
  a reference to the network fails the build. Allowed: plain outgoing links (``<a href>``,
  followed only when the reader clicks them). Refused: any ``http(s)://`` or protocol-relative
  (``//host``) address in an attribute that the browser loads by itself (``src``, ``srcset``,
  ``<link href>``, ``poster``, ``data``, ``action``, ``style="...url()"``, a refresh ``<meta>``)
  and in ``url()``/``@import`` of inline styles and of the site's CSS files; the playbacks
  (meshcat pages) must pass :func:`pinarm.viz.network_references` as well.
"""

from __future__ import annotations

import builtins
import functools
import html
import html.parser
import importlib.util
import json
import logging
import os
import re
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import griffe
from mkdocs.config.defaults import MkDocsConfig
from mkdocs.exceptions import PluginError
from mkdocs.plugins import event_priority
from mkdocs.structure.files import File, Files

log = logging.getLogger("mkdocs.hooks.pinarm_site")

TOUR_ENV = "PINARM_DOCS_TOUR"
#: Repository files shown as pages: path in the site -> path beside mkdocs.yml. The images
#: they show (``![...](relative.png)``) are copied along, at the same relative place.
INCLUDED = {"changelog.md": "CHANGELOG.md", "benchmarks/RESULTS.md": "benchmarks/RESULTS.md"}
_IMAGE = re.compile(r"!\[[^\]]*\]\(([^)\s]+)")
_MARKUP = re.compile(r"[\\`*_\[\]|{}#!]")
_CODE = re.compile(r"(`+[^`]+`+)")
PACKAGE = "pinarm"

# ------------------------------------------------------------------------------ reference


@dataclass(frozen=True)
class ModulePage:
    """A public module and the page that documents it."""

    path: str  # dotted: "pinarm.control.pd"
    uri: str  # relative to docs/: "reference/pinarm/control/pd.md"
    is_package: bool


def _public(path: str) -> bool:
    return not any(part.startswith("_") for part in path.split("."))


def load_package(root: str | Path) -> griffe.Module:
    """pinarm as griffe sees it (static analysis of the sources under ``root``)."""
    return griffe.load(
        PACKAGE,
        search_paths=[str(root)],
        resolve_aliases=True,
        extensions=griffe.load_extensions(RSTRoles()),
    )


def _modules(module: griffe.Module) -> Iterator[griffe.Module]:
    yield module
    for name in sorted(module.modules):
        child = module.modules[name]
        if _public(child.path) and not child.is_alias:
            yield from _modules(child)


def module_pages(package: griffe.Module) -> list[ModulePage]:
    """Every public module of pinarm, packages first within their folder."""
    pages = []
    for module in _modules(package):
        is_package = module.filepath is not None and Path(module.filepath).name == "__init__.py"
        parts = module.path.split(".")
        uri = "/".join(["reference", *parts, "index.md"] if is_package else ["reference", *parts])
        pages.append(ModulePage(module.path, uri if is_package else uri + ".md", is_package))
    return pages


def _summary(obj: griffe.Object | griffe.Alias) -> str:
    target = obj.final_target if obj.is_alias else obj
    docstring = target.docstring.value.strip() if target.docstring else ""
    return _cell(docstring.split("\n\n")[0], code=True)


def _cell(text: str, *, code: bool = False) -> str:
    """Plain text safe in one Markdown table cell: no markup, links or HTML made of it
    (``code=True`` keeps its code spans: a docstring's summary)."""
    text = " ".join(text.split())
    parts = _CODE.split(text) if code else [text]  # odd items: code spans
    return "".join(
        part.replace("|", "\\|")
        if i % 2
        else _MARKUP.sub(r"\\\g<0>", html.escape(part, quote=False))
        for i, part in enumerate(parts)
    )


def _link(target: griffe.Object) -> str:
    """Where an object is defined (its module), linked to the object when it is documented."""
    where = target.path if target.kind is griffe.Kind.MODULE else target.parent.path
    if target.kind in (griffe.Kind.CLASS, griffe.Kind.FUNCTION, griffe.Kind.MODULE):
        return f"[`{where}`][{target.path}]"
    return f"`{where}`"


def reference_markdown(package: griffe.Module, page: ModulePage) -> str:
    """The Markdown of one module's page: a mkdocstrings directive (and a package's exports)."""
    module = (
        package.get_member(page.path.removeprefix(PACKAGE + "."))
        if page.path != PACKAGE
        else package
    )
    lines = [
        f"# `{page.path}`",
        "",
        f"::: {page.path}",
        "    options:",
        "      show_root_heading: false",
    ]
    if page.is_package:
        own = sorted(
            name
            for name, member in module.members.items()
            if not member.is_alias
            and _public(name)
            and member.kind is not griffe.Kind.MODULE
            and member.kind is not griffe.Kind.ATTRIBUTE
        )
        lines.append("      members: " + (json.dumps(own) if own else "false"))
        exports = [name for name in (module.exports or []) if name not in own]
        if exports:
            lines += [
                "",
                "## Exports",
                "",
                f"What `import {page.path}` gives, and where it is defined:",
                "",
            ]
            lines += ["| name | defined in | summary |", "| --- | --- | --- |"]
            for name in exports:
                member = module.get_member(name)
                target = member.final_target if member.is_alias else member
                lines.append(f"| `{name}` | {_link(target)} | {_summary(member)} |")
    return "\n".join(lines) + "\n"


def reference_index(package: griffe.Module, pages: Iterable[ModulePage]) -> str:
    """The overview of the API reference: every module with the first line of its docstring."""
    lines = [
        "# API reference",
        "",
        "Generated from the docstrings: one page per public module. Shapes and units are in the "
        "docstrings (`shape (nv,)`, `[N m]`); every error is a subclass of "
        "[`PinarmError`][pinarm.errors.PinarmError].",
        "",
        "| module | what it holds |",
        "| --- | --- |",
    ]
    for page in pages:
        module = (
            package
            if page.path == PACKAGE
            else package.get_member(page.path.removeprefix(PACKAGE + "."))
        )
        lines.append(f"| [`{page.path}`][{page.path}] | {_summary(module)} |")
    return "\n".join(lines) + "\n"


def _reference_nav(pages: list[ModulePage]) -> list[Any]:
    """Nested nav: a section per package, its index page first."""
    root: list[Any] = ["reference/index.md"]
    sections: dict[str, list[Any]] = {PACKAGE: root}
    for page in pages:
        parent = page.path.rsplit(".", 1)[0] if "." in page.path else PACKAGE
        if page.is_package and page.path != PACKAGE:
            sections[page.path] = [page.uri]
            sections[parent].append({page.path: sections[page.path]})
        elif page.path == PACKAGE:
            root.append({PACKAGE: page.uri})
        else:
            sections[parent].append({page.path: page.uri})
    return root


# ------------------------------------------------------------------------------- examples


def tour_folder(config: MkDocsConfig) -> Path:
    """The tour's output folder: ``$PINARM_DOCS_TOUR`` or ``tour/`` beside mkdocs.yml."""
    base = Path(config.config_file_path).parent
    return (base / os.environ.get(TOUR_ENV, "tour")).resolve()


def read_results(folder: Path) -> dict[str, Any]:
    """The tour's ``results.json`` (written by ``pinarm tour --out DIR``)."""
    path = folder / "results.json"
    try:
        results = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise PluginError(
            f"the tour's results are missing ({path}: {exc.strerror}): run `make tour` (or "
            f"`pinarm tour --out DIR` and set {TOUR_ENV}=DIR) before building the site"
        ) from None
    except json.JSONDecodeError as exc:
        raise PluginError(f"{path} is not the tour's JSON: {exc}") from None
    if not isinstance(results, dict) or not results:
        raise PluginError(
            f"{path}: expected an object keyed by example, found {type(results).__name__}"
        )
    return results


def _value(value: Any) -> str:
    from pinarm.examples.tour import _format

    return "" if value is None else f"`{_format(value)}`"


def _label(path: str) -> str:
    return Path(path).stem.replace("_", " ")


def example_markdown(key: str, entry: dict[str, Any], folder: Path) -> str:
    """One worked example's page: results table, checks, playbacks and figures.

    Figures and playbacks are linked by file name: the hook copies them beside the page.
    """
    titles = {m["name"]: m.get("title") or m["name"] for m in entry.get("motions", [])}
    errata = sum(1 for r in entry["rows"] if r["verdict"] == "erratum")
    lines = [
        f"# {_cell(entry['title'])}",
        "",
        f"**Tour key** `{key}` · **source** {_cell(entry['source'])} · **errata** {errata} · "
        f"**checks** {sum(entry['checks'].values())}/{len(entry['checks'])} passed",
        "",
        f"Recompute it with `pinarm tour {key}` (add `--out DIR` for the figures and playbacks), "
        f"or from Python with `pinarm.examples.tour.run_example({key!r})`.",
        "",
        "## Results",
        "",
        "pinarm's value beside the number the source prints; *erratum* marks a printed number "
        "that the physics does not give (pinarm's value comes from two independent routes).",
        "",
        "| quantity | pinarm | printed in the source | verdict | note |",
        "| --- | --- | --- | --- | --- |",
    ]
    for row in entry["rows"]:
        verdict = "**erratum**" if row["verdict"] == "erratum" else row["verdict"]
        lines.append(
            f"| {_cell(row['quantity'])} | {_value(row['value'])} | {_value(row['printed'])} | "
            f"{verdict} | {_cell(row.get('note') or '')} |"
        )
    if entry["checks"]:
        lines += ["", "## Checks", "", "What the example asserts about itself:", ""]
        lines += [
            f"- {'✓' if ok else '✗ **failed**'} {_cell(name)}"
            for name, ok in entry["checks"].items()
        ]
    playbacks = entry.get("playbacks", [])
    if playbacks:
        lines += [
            "",
            "## Playbacks",
            "",
            "3-D playbacks of the simulated motions: one self-contained HTML file each (meshcat's "
            "viewer inlined, nothing fetched from the network).",
            "",
        ]
        for path in playbacks:
            name = Path(path).name
            size = (folder / path).stat().st_size / 1e6
            title = titles.get(Path(path).stem, _label(path))
            lines.append(f"- [{_cell(title)}]({name}) ({size:.1f} MB)")
    figures = entry.get("shown_figures", [])
    if figures:
        lines += ["", "## Figures", ""]
        for path in figures:
            lines += [f"![{_label(path)}]({Path(path).name})", ""]
    notes = entry.get("notes", [])
    if notes:
        lines += ["", "## Notes", ""] + [f"- {_cell(n)}" for n in notes]
    return "\n".join(lines) + "\n"


def examples_index(results: dict[str, Any]) -> str:
    """The overview of the worked examples, from the tour's results."""
    lines = [
        "# Worked examples",
        "",
        "The tour (`pinarm tour`) recomputes every worked example of the three source documents "
        "and sets each value beside the number the source prints. These pages are generated "
        "from its results when the site is built (`make docs` runs the tour first).",
        "",
        "| example | what | source | errata | checks |",
        "| --- | --- | --- | ---: | ---: |",
    ]
    for key, entry in results.items():
        errata = sum(1 for r in entry["rows"] if r["verdict"] == "erratum")
        checks = f"{sum(entry['checks'].values())}/{len(entry['checks'])}"
        lines.append(
            f"| [`{key}`]({key}/index.md) | {_cell(entry['title'])} | {_cell(entry['source'])} | "
            f"{errata} | {checks} |"
        )
    return "\n".join(lines) + "\n"


def examples_nav(results: dict[str, Any]) -> list[Any]:
    """The nav of the worked examples: the overview, then one page per example, in tour order."""
    return ["examples/index.md"] + [{key: f"examples/{key}/index.md"} for key in results]


def _media(entry: dict[str, Any]) -> list[str]:
    return [*entry.get("playbacks", []), *entry.get("shown_figures", [])]


# -------------------------------------------------------------------------------- offline

_LOADED = {"src", "srcset", "poster", "data", "action", "formaction", "background", "xlink:href"}
_NETWORK = re.compile(r"^\s*(?:[a-z][a-z0-9+.-]*:)?//", re.IGNORECASE)
_CSS_URL = re.compile(r"""(?:url\(\s*['"]?|@import\s+['"])([^'")\s]+)""", re.IGNORECASE)


def _remote(value: str) -> bool:
    """An address the browser would fetch from the network (``http://``, ``//host``, ...)."""
    return bool(_NETWORK.match(value)) and not value.strip().lower().startswith("file:")


def css_references(css: str) -> list[str]:
    """Network addresses in ``url()`` and ``@import`` of a style sheet."""
    return [url for url in _CSS_URL.findall(css) if _remote(url)]


class _Scanner(html.parser.HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.found: list[str] = []
        self._in_style = False

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for name, value in attrs:
            if value is None:
                continue
            if name == "style":
                self.found += [f"<{tag} style>: {u}" for u in css_references(value)]
            elif name == "href" and tag != "a" and _remote(value):
                self.found.append(f"<{tag} href>: {value}")
            elif name == "srcset":
                urls = [part.split()[0] for part in value.split(",") if part.split()]
                self.found += [f"<{tag} srcset>: {u}" for u in urls if _remote(u)]
            elif name in _LOADED and _remote(value):
                self.found.append(f"<{tag} {name}>: {value}")
        if tag == "meta" and dict(attrs).get("http-equiv", "").lower() == "refresh":
            target = (dict(attrs).get("content") or "").partition("url=")[2]
            if _remote(target):
                self.found.append(f"<meta refresh>: {target}")
        self._in_style = tag == "style"

    def handle_endtag(self, tag: str) -> None:
        self._in_style = False

    def handle_data(self, data: str) -> None:
        if self._in_style:
            self.found += [f"<style>: {u}" for u in css_references(data)]


def page_references(page: str) -> list[str]:
    """What an HTML page would load from the network by itself (see the module docstring)."""
    scanner = _Scanner()
    scanner.feed(page)
    scanner.close()
    return scanner.found


def site_references(site: str | Path, playbacks: Iterable[str] = ()) -> dict[str, list[str]]:
    """Network references of a built site, by file (relative path); empty when offline.

    ``playbacks``: the site's meshcat pages (relative paths), checked by
    :func:`pinarm.viz.network_references` as well.
    """
    from pinarm.viz import network_references

    site = Path(site)
    playbacks = set(playbacks)
    found: dict[str, list[str]] = {}
    for path in sorted(site.rglob("*")):
        if path.suffix not in (".html", ".css") or not path.is_file():
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        if path.suffix == ".css":
            refs = css_references(text)
        else:
            refs = page_references(text)
            if path.relative_to(site).as_posix() in playbacks:
                refs += network_references(text)
        if refs:
            found[path.relative_to(site).as_posix()] = refs
    return found


# ---------------------------------------------------------------------------------- hooks

_state: dict[str, Any] = {}


@event_priority(100)
def on_config(config: MkDocsConfig) -> MkDocsConfig:
    """Read the package and the tour's results; add the generated pages to the nav."""
    root = Path(config.config_file_path).parent
    package = load_package(root)
    pages = module_pages(package)
    folder = tour_folder(config)
    results = read_results(folder)
    _state.update(package=package, pages=pages, folder=folder, results=results)
    examples = examples_nav(results)
    config.nav = [
        *(config.nav or []),
        {"Worked examples": examples},
        {"API reference": _reference_nav(pages)},
    ]
    return config


def _included(config: MkDocsConfig) -> Iterator[File]:
    root = Path(config.config_file_path).parent
    for uri, source in INCLUDED.items():
        path = root / source
        if not path.is_file():
            raise PluginError(f"{source} is missing: the site shows it as {uri}")
        yield File.generated(config, uri, abs_src_path=str(path))
        for image in _IMAGE.findall(path.read_text(encoding="utf-8")):
            if _remote(image) or image.startswith(("/", "data:")):
                continue
            picture = (path.parent / image).resolve()
            if not picture.is_file():
                raise PluginError(f"{source} shows {image}, which is not in {path.parent}")
            where = (Path(uri).parent / image).as_posix()
            yield File.generated(config, where, abs_src_path=str(picture))


def on_files(files: Files, config: MkDocsConfig) -> Files:
    """Add the reference pages, the example pages and the tour's figures and playbacks."""
    for file in _included(config):
        files.append(file)
    package, pages = _state["package"], _state["pages"]
    folder, results = _state["folder"], _state["results"]
    files.append(
        File.generated(config, "reference/index.md", content=reference_index(package, pages))
    )
    for page in pages:
        files.append(File.generated(config, page.uri, content=reference_markdown(package, page)))
    files.append(File.generated(config, "examples/index.md", content=examples_index(results)))
    for key, entry in results.items():
        for path in _media(entry):
            source = folder / path
            if not source.is_file():
                raise PluginError(f"the tour's results name {path}, which is not in {folder}")
            files.append(
                File.generated(
                    config, f"examples/{key}/{Path(path).name}", abs_src_path=str(source)
                )
            )
        files.append(
            File.generated(
                config, f"examples/{key}/index.md", content=example_markdown(key, entry, folder)
            )
        )
    return files


def on_post_build(config: MkDocsConfig) -> None:
    """Fail the build on any network reference in the site (see the module docstring)."""
    playbacks = [
        f"examples/{key}/{Path(path).name}"
        for key, entry in _state["results"].items()
        for path in entry.get("playbacks", [])
    ]
    found = site_references(config.site_dir, playbacks)
    if found:
        listing = "; ".join(f"{path}: {', '.join(refs[:3])}" for path, refs in found.items())
        raise PluginError(f"the site references the network ({len(found)} files): {listing}")
    log.info("offline check: no network reference in %s", config.site_dir)


# ----------------------------------------------------------------------- docstring roles

_ROLE = re.compile(r":(?:py:)?(class|func|meth|mod|attr|data|exc|obj):`(~?)([\w.]+)`")


class RSTRoles(griffe.Extension):
    """pinarm's docstrings cite objects as Sphinx roles (``:class:`~pinarm.sim.Trajectory```);
    this griffe extension turns each into a cross-reference to the object's definition (its
    page in the API reference), resolved like Python names: relative to the class, the module,
    then absolute. A role that resolves to nothing is a warning (so a strict build fails); one
    that resolves to a private object becomes plain code.
    """

    def on_package(self, *, pkg: griffe.Module, **kwargs: Any) -> None:
        """Rewrite the roles of every docstring of the package."""
        for obj in _objects(pkg):
            if obj.docstring is not None and ":" in obj.docstring.value:
                link = functools.partial(self._link, pkg, obj)
                obj.docstring.value = _ROLE.sub(link, obj.docstring.value)

    @staticmethod
    def _link(pkg: griffe.Module, obj: griffe.Object, match: re.Match[str]) -> str:
        _, short, target = match.groups()
        label = target.rsplit(".", 1)[-1] if short else target.lstrip(".")
        found = _resolve(pkg, obj, target)
        if found is None and _external(target, pkg.name):
            return f"`{label}`"
        if found is None:
            line = obj.docstring.lineno if obj.docstring else obj.lineno
            location = f"{obj.relative_filepath}:{line}"
            griffe.logger.warning(f"{location}: {match.group(0)} refers to no object")
            return f"`{label}`"
        if not _public(found.path) or (found.kind is griffe.Kind.ATTRIBUTE and not found.docstring):
            return f"`{label}`"
        return f"[`{label}`][{found.path}]"


def _external(target: str, package: str) -> bool:
    """A builtin (``OSError``) or a name of another package (``concurrent.futures.Executor``):
    shown, not linked."""
    first = target.split(".", 1)[0]
    if not first or first == package:
        return False
    return hasattr(builtins, first) or importlib.util.find_spec(first) is not None


def _objects(obj: griffe.Object) -> Iterator[griffe.Object]:
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)


def _lookup(root: griffe.Object, dotted: str) -> griffe.Object | None:
    """The definition that ``root.dotted`` names (through re-exports), or None."""
    current: Any = root
    for part in dotted.split(".") if dotted else []:
        try:
            current = current.final_target if current.is_alias else current
            current = current.members[part]
        except (KeyError, AttributeError, griffe.AliasResolutionError, griffe.CyclicAliasError):
            return None
    try:
        return current.final_target if current.is_alias else current
    except (griffe.AliasResolutionError, griffe.CyclicAliasError):
        return None


def _resolve(pkg: griffe.Module, obj: griffe.Object, target: str) -> griffe.Object | None:
    module = obj.module
    if target.startswith("."):  # relative to the module's package
        base = module if module.is_init_module else module.parent
        return _lookup(base, target.lstrip("."))
    if target == pkg.name or target.startswith(pkg.name + "."):
        return _lookup(pkg, target.removeprefix(pkg.name).lstrip("."))
    scopes = [obj if obj.kind is griffe.Kind.CLASS else None, obj.parent, module]
    for scope in (s for s in scopes if s is not None and s.kind is not griffe.Kind.FUNCTION):
        found = _lookup(scope, target)
        if found is not None:
            return found
    return None
