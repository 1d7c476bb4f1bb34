"""How an exported playback carries its drawing commands: compact, and still self-contained.

A Panda playback embeds the Collada text of ten meshes (10.5 MB), which meshcat's own page
carries as base64 of the raw commands (14 MB). Here:

- the numbers of a Collada file's ``<float_array>`` elements (positions, normals, texture
  coordinates) are rounded to :data:`DECIMALS` decimals of the file's unit (at most 5 µm for
  a file in metres) and written shortest first; everything else of the file — its materials,
  its node transforms, its structure — is kept as it is;
- every command of :data:`MIN_COMPRESSED` bytes or more is gzip-compressed; the page inflates
  it with the browser's ``DecompressionStream`` (no library, nothing fetched).

The page holds a JSON list whose items are base64 strings (a raw msgpack command) or
``{"z": base64}`` (a gzip-compressed one); :func:`decode` reads both.
"""

from __future__ import annotations

import base64
import functools
import gzip
import json
import re
from typing import Any

import numpy as np

DECIMALS = 5
"""Decimals kept of the numbers of an embedded Collada file's ``<float_array>``."""
MIN_COMPRESSED = 1024
"""Commands of this many bytes or more are compressed [bytes]."""

_FLOAT_ARRAY = re.compile(r"(<float_array\b[^>]*>)([^<]*)(</float_array>)")


def _rounded(match: re.Match[str]) -> str:
    try:
        numbers = np.array(match.group(2).split(), dtype=float)
    except ValueError:  # not numbers: leave the element to the viewer's loader as it is
        return match.group(0)
    rounded = np.round(numbers, DECIMALS) + 0.0  # + 0.0: no "-0.0"
    return match.group(1) + " ".join(map(repr, rounded.tolist())) + match.group(3)


@functools.lru_cache(maxsize=32)
def round_collada(text: str) -> str:
    """``text`` (a Collada document) with its ``<float_array>`` numbers rounded to
    :data:`DECIMALS` decimals (cached: a tour embeds the same meshes many times)."""
    return _FLOAT_ARRAY.sub(_rounded, text)


def compact_command(data: dict[str, Any]) -> dict[str, Any]:
    """A lowered meshcat command with the Collada text of a mesh it sets rounded (in place)."""
    if data.get("type") != "set_object":
        return data
    obj = data.get("object", {}).get("object", {})
    dae = obj.get("type") == "_meshfile_object" and obj.get("format") == "dae"
    if dae and isinstance(obj.get("data"), str):
        obj["data"] = round_collada(obj["data"])
    return data


def encode(commands: list[bytes]) -> str:
    """The JSON list of the commands a page embeds (see the module docstring)."""
    items: list[Any] = []
    for command in commands:
        if len(command) >= MIN_COMPRESSED:
            packed = gzip.compress(command, compresslevel=6, mtime=0)
            items.append({"z": base64.b64encode(packed).decode("ascii")})
        else:
            items.append(base64.b64encode(command).decode("ascii"))
    return json.dumps(items)


def decode(block: str) -> list[bytes]:
    """The commands of a JSON list written by :func:`encode` (or a list of base64 strings)."""
    out = []
    for item in json.loads(block):
        if isinstance(item, dict):
            out.append(gzip.decompress(base64.b64decode(item["z"])))
        else:
            out.append(base64.b64decode(item))
    return out


JAVASCRIPT = """
async function pinarmCommand(item) {
  var text = atob(typeof item === "string" ? item : item.z);
  var bytes = new Uint8Array(text.length);
  for (var j = 0; j < text.length; j++) bytes[j] = text.charCodeAt(j);
  if (typeof item === "string") return bytes;
  var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}
"""
"""The page's decoder of one item of the list (a ``Uint8Array`` promise)."""
