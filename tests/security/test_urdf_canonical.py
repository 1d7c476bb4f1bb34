"""Check what is used (issue 23 items 1, 3, 4: the URDF reproductions).

urdfdom ignores XML namespaces, keeps the first of duplicated elements, reads numbers with C's
grammar and ignores unknown names; ElementTree and yourdfpy did otherwise, so pinarm's checks and
Pinocchio's model saw different robots. Each case below loaded (or crashed the process) before
the canonical document: now ``pinarm.load`` refuses it naming the element and its line, and
``pinarm check`` reports it; Pinocchio is never called for the sizes it cannot take.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pinocchio as pin
import pytest
from helpers import ARM, LIMIT, inertial

import pinarm
from pinarm import urdf, urdf_canonical
from pinarm.check import check_urdf
from pinarm.cli import main
from pinarm.errors import ResourceLimitError, URDFError

GOOD = ARM.format(limit=LIMIT, inertial=inertial())
INERTIAL = inertial()
HIDDEN = '<inertial xmlns="urn:x">'

# case -> ((old, new), the element named, words of the message, the line of the element)
CASES = {
    # item 3: the xmlns trick hides non-physical values from pinarm's checks
    "xmlns_inertial_negative_mass": (
        (INERTIAL, INERTIAL.replace("<inertial>", HIDDEN).replace('value="1.0"', 'value="-5"')),
        "link 'arm' <inertial>",
        "namespace declaration xmlns='urn:x'",
        11,
    ),
    "xmlns_inertial_1e300": (
        (INERTIAL, INERTIAL.replace("<inertial>", HIDDEN).replace('ixx="0.1"', 'ixx="1e300"')),
        "link 'arm' <inertial>",
        "URDF has no namespaces",
        11,
    ),
    "xmlns_limit_lower_above_upper": (
        (LIMIT, '<limit xmlns="urn:x" lower="2" upper="1" effort="10" velocity="2"/>' + LIMIT),
        "joint 'j1' <limit>",
        "namespace declaration",
        8,
    ),
    "xmlns_zero_axis": (
        ('<axis xyz="0 0 1"/>', '<axis xmlns="urn:x" xyz="0 0 0"/>'),
        "joint 'j1' <axis>",
        "namespace declaration",
        7,
    ),
    "xmlns_far_origin": (
        ('<origin xyz="0 0 0.1"', '<origin xmlns="urn:x" xyz="0 0 1e9"'),
        "joint 'j1' <origin>",
        "namespace declaration",
        6,
    ),
    "prefixed_element": (
        (LIMIT, LIMIT + '<x:limit xmlns:x="urn:x" lower="2" upper="1" effort="1" velocity="1"/>'),
        "joint 'j1'",
        "namespaced element <x:limit>: URDF has no namespaces",
        8,
    ),
    # item 3: a hidden first <inertial>, and plain duplicates (urdfdom keeps the first)
    "hidden_first_inertial": (
        (
            INERTIAL,
            INERTIAL.replace("<inertial>", HIDDEN).replace('value="1.0"', 'value="100"') + INERTIAL,
        ),
        "link 'arm' <inertial>",
        "namespace declaration",
        11,
    ),
    "two_inertials": (
        (INERTIAL, INERTIAL.replace('value="1.0"', 'value="100"') + "\n" + INERTIAL),
        "link 'arm' <inertial>",
        "<inertial> appears 2 times (lines 11, 12); urdfdom keeps only the first",
        12,
    ),
    "two_origins": (
        ('<axis xyz="0 0 1"/>', '<origin xyz="0 0 1.2"/><axis xyz="0 0 1"/>'),
        "joint 'j1' <origin>",
        "<origin> appears 2 times (lines 6, 7)",
        7,
    ),
    "two_limits": (
        (LIMIT, LIMIT + LIMIT.replace('lower="-1"', 'lower="3"')),
        "joint 'j1' <limit>",
        "<limit> appears 2 times",
        8,
    ),
    # item 3: numbers Python reads and C does not
    "digit_separator": (
        ('mass value="1.0"', 'mass value="1_0"'),
        "link 'arm' <inertial> <mass>",
        "<mass value='1_0'>: expected a decimal number",
        11,
    ),
    "arabic_indic_digits": (
        ('mass value="1.0"', 'mass value="\u0661\u0660"'),
        "link 'arm' <inertial> <mass>",
        "expected a decimal number (C's grammar: digits 0-9",
        11,
    ),
    "overflowing_number": (
        ('ixx="0.1"', 'ixx="1e999"'),
        "link 'arm' <inertial> <inertia>",
        "expected a finite number, got '1e999'",
        11,
    ),
    "two_numbers_for_three": (
        ('<axis xyz="0 0 1"/>', '<axis xyz="0 1"/>'),
        "joint 'j1' <axis>",
        "expected 3 numbers, got 2",
        7,
    ),
    # item 3: typos moved an arm 1.1 m with "0 errors, 0 warnings"
    "rpz_typo": (
        ('<origin xyz="0 0 0.1" rpy="0 0 0"/>', '<origin xyz="0 0 0.1" rpz="0 1.1 0"/>'),
        "joint 'j1' <origin>",
        "unknown attribute rpz='0 1.1 0'; <origin> takes rpy, xyz; did you mean 'rpy'?",
        6,
    ),
    "orign_typo": (
        ('<origin xyz="0 0 0.1" rpy="0 0 0"/>', '<orign xyz="0 0 1.1"/>'),
        "joint 'j1'",
        "unknown element <orign>",
        6,
    ),
    # DTDs and entities: ElementTree expands them, urdfdom's TinyXML does not
    "entity": (
        ('<?xml version="1.0"?>', '<?xml version="1.0"?><!DOCTYPE robot [<!ENTITY m "5">]>'),
        "<!DOCTYPE robot>",
        "DTDs and entities are refused",
        1,
    ),
    # item 1: a mesh only Pinocchio saw was never checked
    "xmlns_visual": (
        (
            INERTIAL,
            INERTIAL + '<visual xmlns="urn:x"><geometry><mesh filename="/etc/passwd"/>'
            "</geometry></visual>",
        ),
        "link 'arm' <visual>",
        "namespace declaration xmlns='urn:x'",
        11,
    ),
}


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / f"{name}.urdf"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def no_pinocchio(monkeypatch: pytest.MonkeyPatch) -> None:
    """Pinocchio's URDF parser must not be reached (it would build what pinarm did not check,
    allocate gigabytes or crash)."""

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("Pinocchio's URDF parser must not be reached")

    monkeypatch.setattr(pin, "buildModelFromUrdf", never)
    monkeypatch.setattr(pin, "buildModelFromXML", never)


def test_the_arm_itself_loads(tmp_path: Path) -> None:
    assert pinarm.load(write(tmp_path, "good", GOOD)).nv == 1
    assert check_urdf(write(tmp_path, "good", GOOD)).findings == ()


@pytest.mark.parametrize("case", sorted(CASES))
def test_load_refuses_and_check_reports(tmp_path: Path, case: str, no_pinocchio: None) -> None:
    (old, new), element, words, line = CASES[case]
    assert old in GOOD
    path = write(tmp_path, case, GOOD.replace(old, new, 1))
    with pytest.raises(URDFError) as caught:
        pinarm.load(path)
    assert caught.value.element == element
    assert words in caught.value.problem
    assert f"line {line}: " in caught.value.problem
    report = check_urdf(path)
    assert not report.ok
    found = [f for f in report.errors if f.element == element and words in f.message]
    assert found, report.errors
    assert found[0].line == line


def test_check_reports_every_refusal_with_its_line(tmp_path: Path) -> None:
    text = GOOD.replace('rpy="0 0 0"', 'rpz="0 0 0"').replace('value="1.0"', 'value="1_0"')
    report = check_urdf(write(tmp_path, "two", text))
    assert [(f.element, f.line) for f in report.errors] == [
        ("joint 'j1' <origin>", 6),
        ("link 'arm' <inertial> <mass>", 11),
    ]
    assert "did you mean 'rpy'?" in report.errors[0].message
    assert "line 6: joint 'j1' <origin>" in str(report.errors[0])


def test_pinarm_check_prints_the_refusal_and_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path, "typo", GOOD.replace("<origin xyz", "<orign xyz", 1))
    assert main(["check", str(path)]) == 1
    out = capsys.readouterr().out
    assert "unknown element <orign>" in out
    assert "did you mean 'origin'" in out
    assert re.search(r"│ error    │ +6 │ joint 'j1' ", out)  # the line column
    assert main(["check", "--json", str(path)]) == 1
    (finding,) = json.loads(capsys.readouterr().out)["urdf"]["findings"]
    assert (finding["element"], finding["line"]) == ("joint 'j1'", 6)


def joints_with_namespace(n: int) -> str:
    """n revolute joints that ElementTree did not see (400 of them: 4.2 GB in createData)."""
    parts = ['<robot name="many">', '<link name="l0"/>']
    for i in range(1, n + 1):
        parts.append(
            f'<joint xmlns="urn:x" name="j{i}" type="revolute"><parent link="l{i - 1}"/>'
            f'<child link="l{i}"/><axis xyz="0 0 1"/>{LIMIT}</joint><link name="l{i}"/>'
        )
    return "\n".join([*parts, "</robot>"])


def test_joints_in_a_namespace_do_not_escape_the_joint_count(
    tmp_path: Path, no_pinocchio: None
) -> None:
    path = write(tmp_path, "many", joints_with_namespace(400))
    with pytest.raises(URDFError, match="namespace declaration") as caught:
        pinarm.load(path)
    assert caught.value.element == "joint 'j1'"
    assert not check_urdf(path).ok


def fixed_joints(n: int, chain: bool) -> str:
    parts = ['<robot name="fixed">', '<link name="l0"/>']
    for i in range(1, n + 1):
        parent = f"l{i - 1}" if chain else "l0"
        parts.append(
            f'<joint name="j{i}" type="fixed"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 0.01"/></joint><link name="l{i}"/>'
        )
    return "\n".join([*parts, "</robot>"])


def test_4000_fixed_joints_are_refused_before_urdfdom(tmp_path: Path, no_pinocchio: None) -> None:
    # A chain of 3770 fixed joints kills the process with SIGSEGV in Pinocchio's URDF parser
    # (pin 4.1, 8 MiB stack).
    path = write(tmp_path, "chain", fixed_joints(4000, chain=True))
    with pytest.raises(ResourceLimitError, match="4000 joints, fixed ones included") as caught:
        pinarm.load(path)
    assert caught.value.estimate == 4000
    assert f"MAX_URDF_JOINTS = {urdf_canonical.MAX_URDF_JOINTS}" in str(caught.value)
    report = check_urdf(path)
    assert not report.ok and report.fk_max_error is None
    assert "fixed ones included" in report.errors[0].message


def test_a_deep_chain_is_refused_below_the_joint_total(tmp_path: Path, no_pinocchio: None) -> None:
    depth = urdf_canonical.MAX_TREE_DEPTH + 1
    path = write(tmp_path, "deep", fixed_joints(depth, chain=True))
    with pytest.raises(ResourceLimitError, match=f"a chain of {depth} joints") as caught:
        pinarm.load(path)
    assert caught.value.quantity == "joints in a chain"


def test_a_wide_tree_at_the_bounds_loads(tmp_path: Path) -> None:
    wide = pinarm.load(write(tmp_path, "wide", fixed_joints(urdf_canonical.MAX_URDF_JOINTS, False)))
    assert wide.model.nframes == 2 * urdf_canonical.MAX_URDF_JOINTS + 2
    deep = fixed_joints(urdf_canonical.MAX_TREE_DEPTH, chain=True)
    assert pinarm.load(write(tmp_path, "deep", deep)).model.nv == 0


def test_a_large_file_is_refused_before_it_is_parsed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(urdf_canonical, "MAX_URDF_BYTES", 1000)
    path = write(tmp_path, "big", GOOD + "<!--" + "x" * 1000 + "-->")
    with pytest.raises(ResourceLimitError, match="larger than 1000 bytes"):
        urdf_canonical.canonical(path)


def test_the_built_model_is_checked_as_well(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # Should pinarm's reading and urdfdom's ever disagree again, the model Pinocchio built is
    # checked too: with pinarm's findings switched off, the model checks still refuse.
    monkeypatch.setattr(urdf, "findings", lambda parsed, document: [])
    bad = {
        "mass": ('value="1.0"', 'value="-5"', "body mass -5.0 kg"),
        "limits": ('lower="-1"', 'lower="2"', "expected lower <= upper"),
        "axis": ('<axis xyz="0 0 1"/>', '<axis xyz="0 0 0"/>', "expected 1"),
        "placement": ('xyz="0 0 0.1"', 'xyz="0 0 1e9"', "expected finite, within"),
        "inertia": ('izz="0.1"', 'izz="0.3"', "triangle inequality"),
    }
    for name, (old, new, words) in bad.items():
        path = write(tmp_path, name, GOOD.replace(old, new, 1))
        with pytest.raises(URDFError, match="Pinocchio's model") as caught:
            pinarm.load(path)
        assert words in str(caught.value), name


@pytest.mark.slow
def test_the_deepest_chain_accepted_builds_in_a_thread_with_a_1_mib_stack(tmp_path: Path) -> None:
    # Pinocchio's parser recurses once per joint: measured with pin 4.1, a fixed chain of 3770
    # kills the main thread (8 MiB stack) and one of 500 a thread with a 1 MiB stack. The bound
    # must build there, in a process of its own should it crash.
    path = write(tmp_path, "deepest", fixed_joints(urdf_canonical.MAX_TREE_DEPTH, chain=True))
    code = (
        "import sys, threading\n"
        "import pinarm\n"
        "threading.stack_size(2**20)\n"
        "out = []\n"
        "t = threading.Thread(target=lambda: out.append(pinarm.load(sys.argv[1]).model.nframes))\n"
        "t.start(); t.join()\n"
        "print(out[0])\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code, str(path)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert int(done.stdout) == 2 * urdf_canonical.MAX_TREE_DEPTH + 2
