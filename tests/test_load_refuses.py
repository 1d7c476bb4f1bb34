"""pinarm.load refuses every URDF that pinarm check reports an error for, naming the element;
check names a zero axis as such (issue 12 item 3, issue 11 item 5)."""

from __future__ import annotations

from pathlib import Path

import pytest
from helpers import ARM, LIMIT, inertial

import pinarm
from pinarm.check import check_urdf
from pinarm.errors import URDFError

GOOD = ARM.format(limit=LIMIT, inertial=inertial())
# case -> ((old text, new text), element named, words of check's message)
BAD = {
    "lower_above_upper": (
        ('lower="-1"', 'lower="2"'),
        "joint 'j1'",
        "lower limit 2 > upper limit 1",
    ),
    "zero_axis": (('axis xyz="0 0 1"', 'axis xyz="0 0 0"'), "joint 'j1'", "zero joint axis"),
    "nan_axis": (('axis xyz="0 0 1"', 'axis xyz="0 nan 1"'), "joint 'j1'", "<axis xyz="),
    # urdfdom would drop this <inertial> and leave the link massless: not a C decimal number.
    "nan_in_inertial_origin": (
        ('origin xyz="0.5 0 0"', 'origin xyz="nan 0 0"'),
        "link 'arm'",
        "expected a decimal number",
    ),
    "huge_mass": (('mass value="1.0"', 'mass value="1e308"'), "link 'arm'", "beyond 1e+06 kg"),
    "huge_inertia": (('ixx="0.1"', 'ixx="1e300"'), "link 'arm'", "kg m^2"),
    "far_centre_of_mass": (
        ('origin xyz="0.5 0 0"', 'origin xyz="1e300 0 0"'),
        "link 'arm'",
        "beyond 1000 m",
    ),
    "far_joint": (('origin xyz="0 0 0.1"', 'origin xyz="0 0 5e3"'), "joint 'j1'", "beyond 1000 m"),
}


def write(tmp_path: Path, name: str, edit: tuple[str, str] = ("", "")) -> Path:
    path = tmp_path / f"{name}.urdf"
    assert edit[0] in GOOD
    path.write_text(GOOD.replace(*edit, 1) if edit[0] else GOOD)
    return path


def test_the_good_arm_loads_and_passes(tmp_path: Path) -> None:
    path = write(tmp_path, "good")
    assert check_urdf(path).ok
    assert pinarm.load(path).nv == 1


@pytest.mark.parametrize("case", sorted(BAD))
def test_check_reports_and_load_refuses(tmp_path: Path, case: str) -> None:
    edit, element, words = BAD[case]
    path = write(tmp_path, case, edit)
    report = check_urdf(path)
    errors = [f for f in report.errors if f.element.startswith(element)]
    assert errors, report.findings
    assert any(words in f.message for f in errors), errors
    with pytest.raises(URDFError) as caught:
        pinarm.load(path)
    assert caught.value.element is not None and caught.value.element.startswith(element)
    assert words in str(caught.value)


def test_zero_axis_is_named_not_a_placement_difference(tmp_path: Path) -> None:
    report = check_urdf(write(tmp_path, "zero_axis", BAD["zero_axis"][0]))
    assert [f.element for f in report.errors] == ["joint 'j1'"]
    assert "differ by" not in report.errors[0].message
