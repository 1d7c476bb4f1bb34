"""The tour's ``index.html``: results tables, errata, figures and links to the playbacks.

One static page with its style inlined and relative links only, so that the output folder
works offline (``file://``) and can be copied anywhere. The page knows nothing about the
examples: the tour hands it :class:`Section` objects of plain text.
"""

from __future__ import annotations

import html
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pinarm.errors import InputError
from pinarm.files import write_text

__all__ = ["Link", "Section", "TableRow", "write_index"]


@dataclass(frozen=True)
class TableRow:
    """One quantity: pinarm's value, the source's printed value and the verdict (as text)."""

    quantity: str
    value: str
    printed: str
    verdict: str
    note: str = ""


@dataclass(frozen=True)
class Link:
    """A file in the output folder: ``path`` relative to it, ``label`` shown, ``detail`` after."""

    path: str
    label: str
    detail: str = ""


@dataclass(frozen=True)
class Section:
    """One worked example on the page.

    Attributes:
        key: its tour key (the anchor).
        title: one line.
        source: document and section.
        rows: the results table.
        checks: self-checks by name, passed or not.
        figures: PNG files (relative paths) shown as images.
        playbacks: HTML playbacks (relative paths) linked.
        notes: remarks (a trajectory that could not be played...).
        seconds: the example's run time [s].
    """

    key: str
    title: str
    source: str
    rows: Sequence[TableRow] = ()
    checks: Mapping[str, bool] = field(default_factory=dict)
    figures: Sequence[Link] = ()
    playbacks: Sequence[Link] = ()
    notes: Sequence[str] = ()
    seconds: float | None = None

    @property
    def errata(self) -> int:
        """Number of rows whose printed value is wrong."""
        return sum(1 for r in self.rows if r.verdict == "erratum")

    @property
    def ok(self) -> bool:
        """All self-checks passed."""
        return all(self.checks.values())


_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
  max-width: 1180px; padding: 1.2em 1.6em 3em; color: #1d232a; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.1em; }
h2 { font-size: 1.25em; margin: 2.2em 0 0.2em; padding-top: 0.6em; border-top: 1px solid #d5dbe1; }
.source { color: #5a6570; margin: 0 0 0.8em; }
table { border-collapse: collapse; width: 100%; font-size: 0.88em; margin: 0.4em 0 0.8em; }
th, td { text-align: left; vertical-align: top; padding: 0.28em 0.5em;
  border-bottom: 1px solid #e3e7eb; }
th { background: #f1f4f7; }
td.num { font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: 0.95em;
  word-break: break-word; }
tr.erratum td { background: #fff6dc; }
tr.agrees td.verdict { color: #1a7f37; }
tr.erratum td.verdict { color: #9a6700; font-weight: 600; }
.ok { color: #1a7f37; font-weight: 600; } .failed { color: #cf222e; font-weight: 600; }
.figures { display: flex; flex-wrap: wrap; gap: 0.8em; }
.figures figure { margin: 0; max-width: 372px; }
.figures img { max-width: 100%; border: 1px solid #e3e7eb; }
figcaption { font-size: 0.8em; color: #5a6570; }
.playbacks a { font-weight: 600; }
.note { color: #9a6700; }
.summary td:first-child a { font-family: ui-monospace, monospace; }
"""


def _e(text: object) -> str:
    return html.escape(str(text))


def _section(section: Section) -> str:
    parts = [f'<h2 id="{_e(section.key)}">{_e(section.key)}: {_e(section.title)}</h2>']
    parts.append(f'<p class="source">{_e(section.source)}</p>')
    if section.rows:
        parts.append(
            "<table><thead><tr><th>quantity</th><th>pinarm</th><th>printed in the source</th>"
            "<th>verdict</th><th>note</th></tr></thead><tbody>"
        )
        for row in section.rows:
            parts.append(
                f'<tr class="{_e(row.verdict)}"><td>{_e(row.quantity)}</td>'
                f'<td class="num">{_e(row.value)}</td><td class="num">{_e(row.printed)}</td>'
                f'<td class="verdict">{_e(row.verdict)}</td><td>{_e(row.note)}</td></tr>'
            )
        parts.append("</tbody></table>")
    if section.checks:
        failed = [name for name, ok in section.checks.items() if not ok]
        passed = len(section.checks) - len(failed)
        status = "ok" if not failed else "failed"
        text = f"checks: {passed}/{len(section.checks)} passed"
        if failed:
            text += " — failed: " + "; ".join(failed)
        parts.append(f'<p class="{status}">{_e(text)}</p>')
        items = "".join(
            f'<li class="{"ok" if ok else "failed"}">{"✓" if ok else "✗"} {_e(name)}</li>'
            for name, ok in section.checks.items()
        )
        parts.append(f"<details><summary>the checks</summary><ul>{items}</ul></details>")
    if section.playbacks:
        links = "".join(
            f'<li><a href="{_e(link.path)}">{_e(link.label)}</a>'
            + (f" — {_e(link.detail)}" if link.detail else "")
            + "</li>"
            for link in section.playbacks
        )
        parts.append(
            f'<div class="playbacks"><p>3-D playbacks (meshcat, offline):</p><ul>{links}</ul></div>'
        )
    if section.figures:
        figures = "".join(
            f'<figure><a href="{_e(link.path)}"><img src="{_e(link.path)}" '
            f'alt="{_e(link.label)}"></a>'
            f"<figcaption>{_e(link.label)}</figcaption></figure>"
            for link in section.figures
        )
        parts.append(f'<div class="figures">{figures}</div>')
    for note in section.notes:
        parts.append(f'<p class="note">{_e(note)}</p>')
    return "\n".join(parts)


def _summary(sections: Sequence[Section]) -> str:
    rows = []
    for s in sections:
        checks = f"{sum(s.checks.values())}/{len(s.checks)}" if s.checks else "—"
        status = "ok" if s.ok else "failed"
        seconds = "" if s.seconds is None else f"{s.seconds:.1f} s"
        rows.append(
            f'<tr><td><a href="#{_e(s.key)}">{_e(s.key)}</a></td><td>{_e(s.title)}</td>'
            f"<td>{_e(s.source)}</td><td>{s.errata}</td>"
            f'<td class="{status}">{_e(checks)}</td><td>{len(s.playbacks)}</td>'
            f"<td>{len(s.figures)}</td><td>{_e(seconds)}</td></tr>"
        )
    return (
        '<table class="summary"><thead><tr><th>example</th><th>what</th><th>source</th>'
        "<th>errata</th><th>checks</th><th>playbacks</th><th>figures</th><th>time</th></tr>"
        "</thead><tbody>" + "".join(rows) + "</tbody></table>"
    )


def write_index(
    path: str | Path,
    sections: Sequence[Section],
    *,
    title: str = "pinarm tour",
    intro: str = "",
) -> Path:
    """Write the page; every link in ``sections`` must be relative to ``path``'s folder.

    Raises:
        InputError: an absolute link, or a path that cannot be written.
    """
    path = Path(path)
    for section in sections:
        for link in (*section.figures, *section.playbacks):
            if os.path.isabs(link.path) or "://" in link.path:
                raise InputError("sections", "links relative to the page's folder", link.path)
    errata = sum(s.errata for s in sections)
    failed = [s.key for s in sections if not s.ok]
    status = (
        f'<p class="ok">all self-checks passed; {errata} errata in the sources</p>'
        if not failed
        else f'<p class="failed">failed checks in: {_e(", ".join(failed))}; '
        f"{errata} errata in the sources</p>"
    )
    body = "\n".join(_section(s) for s in sections)
    page = (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{_e(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
        f"<h1>{_e(title)}</h1>\n"
        + (f"<p>{_e(intro)}</p>\n" if intro else "")
        + status
        + "\n"
        + _summary(sections)
        + "\n"
        + body
        + "\n</body>\n</html>\n"
    )
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text(path, page)
    except OSError as exc:
        raise InputError("path", "a writable file path", str(path), str(exc)) from None
    return path
