"""The compact playback encoding: Collada numbers rounded within DECIMALS and nothing else
changed, gzip-compressed commands read back bit for bit, a Panda's meshes a third of their size."""

from __future__ import annotations

import gzip
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import umsgpack

import pinarm
from pinarm.sim import Trajectory
from pinarm.viz import _encoding, export_html
from pinarm.viz.meshcat import _payloads

PACKAGES = Path(__file__).resolve().parents[1] / "data" / "packages"
MESH_ARM = PACKAGES / "mesh_arm" / "urdf" / "mesh_arm.urdf"
TOLERANCE = 0.5 * 10.0**-_encoding.DECIMALS + 1e-12


def _arrays(text: str) -> dict[str, np.ndarray]:
    root = ET.fromstring(text.encode("utf-8"))
    return {
        e.get("id"): np.array((e.text or "").split(), dtype=float)
        for e in root.iter()
        if e.tag.rsplit("}", 1)[-1] == "float_array"
    }


def _without_numbers(text: str) -> str:
    return re.sub(r"(<float_array\b[^>]*>)[^<]*(</float_array>)", r"\1\2", text)


def test_panda_meshes_keep_every_vertex_within_the_rounding() -> None:
    robot = pinarm.load("panda_arm")
    link0 = next(p for p in robot.visual_files if p.name == "link0.dae")
    original = link0.read_text(encoding="utf-8")
    rounded = _encoding.round_collada(original)
    before, after = _arrays(original), _arrays(rounded)
    assert before.keys() == after.keys() and len(before) > 10
    for name, values in before.items():
        assert after[name].shape == values.shape, name
        assert np.abs(after[name] - values).max() <= TOLERANCE, name
    assert _without_numbers(rounded) == _without_numbers(original)  # materials, nodes: as is
    compressed = len(gzip.compress(rounded.encode("utf-8"), 6))
    assert compressed < 0.3 * len(original.encode("utf-8"))


def test_commands_read_back_bit_for_bit() -> None:
    rng = np.random.default_rng(0)
    commands = [b"small", rng.bytes(5000), b"x" * 100_000]
    block = _encoding.encode(commands)
    assert _encoding.decode(block) == commands
    assert len(block) < 20_000  # the repeated command shrinks, the random one cannot
    assert _encoding.decode('["c21hbGw="]') == [b"small"]  # meshcat's plain base64 list


def test_a_number_that_is_not_one_is_left_alone() -> None:
    text = '<float_array id="a" count="2">0.123456789 x</float_array>'
    assert _encoding.round_collada(text) == text
    assert _encoding.round_collada(text.replace(" x", " -0.0000001")) == (
        '<float_array id="a" count="2">0.12346 0.0</float_array>'
    )


def test_the_exported_page_embeds_the_rounded_collada(tmp_path: Path) -> None:
    robot = pinarm.load(MESH_ARM, package_dirs=PACKAGES)
    t = np.linspace(0.0, 1.0, 5)
    trajectory = Trajectory.from_samples(t, np.column_stack([t, t]), robot=robot)
    page = export_html(robot, trajectory, tmp_path / "x.html").path.read_text(encoding="utf-8")
    assert '{"z": "' in page and "DecompressionStream" in page
    commands = [umsgpack.unpackb(blob) for blob in _payloads(page)]
    daes = [
        c["object"]["object"]
        for c in commands
        if c["type"] == "set_object" and c["object"].get("object", {}).get("format") == "dae"
    ]
    (dae,) = daes
    original = _arrays((PACKAGES / "mesh_arm" / "meshes" / "link1.dae").read_text())
    embedded = _arrays(dae["data"])
    for name, values in original.items():
        np.testing.assert_allclose(embedded[name], values, rtol=0, atol=TOLERANCE)
    assert dae["resources"]  # its texture is still embedded


@pytest.mark.parametrize("level", [_encoding.MIN_COMPRESSED - 1, _encoding.MIN_COMPRESSED])
def test_only_large_commands_are_compressed(level: int) -> None:
    block = _encoding.encode([b"a" * level])
    assert ('"z"' in block) == (level >= _encoding.MIN_COMPRESSED)
