"""The README's statements about loading hold for every robot it names (issue 12 item 4)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
from helpers import close, robot

import pinarm

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")
PACKAGES = ROOT / "tests" / "data" / "packages"


def test_it_points_to_no_file_users_do_not_have() -> None:
    assert "DESIGN" not in README
    for target in re.findall(r"\]\(([^)#]+)\)", README):
        if not target.startswith("http"):
            assert (ROOT / target).exists(), target


def test_every_robot_of_the_tables_loads() -> None:
    names = re.findall(r"^\| `([a-z0-9_]+)` \|", README, flags=re.MULTILINE)
    robots = [n for n in names if n in pinarm.robots()]
    assert "panda_arm" in robots and len(robots) >= 10
    for name in robots:
        assert robot(name).nv >= 1


def test_the_example_and_where_force_elements_enter() -> None:
    arm = robot("planar_2r_point_mass")
    q, v, a = np.array([0.5, 0.2]), np.array([0.8, -0.3]), np.zeros(2)
    close(arm.rnea(q, v, a), arm.M(q) @ a + arm.C(q, v) @ v + arm.g(q))
    # The robots the README names as damped are; without force elements rnea is Pinocchio's.
    for name in ("panda", "panda_arm", "double_pendulum", "talos_arm", "z1", "xarm7"):
        assert not robot(name).force_elements.empty, name
    assert robot("ur5").force_elements.empty
    panda = robot("panda")
    q9, v9 = panda.neutral(), np.full(9, 0.5)
    f = panda.force_element_force(q9, v9)
    close(f, np.r_[np.full(7, 0.003), 0.3, 0.3] * 0.5)
    rigid = pinarm.load("panda", force_elements=False)
    close(rigid.rnea(q9, v9, v9) + f, panda.rnea(q9, v9, v9))


def test_your_own_robot_section() -> None:
    path = PACKAGES / "mesh_arm" / "urdf" / "mesh_arm.urdf"
    own = pinarm.load(path, package_dirs=PACKAGES, tip="tool", locked_joints={"elbow": 0.3})
    assert own.name == "mesh_arm" and own.nv == 1 and "tool" in own.frame_names
    assert own.visual_model.ngeoms == 3  # playback works on the reduced robot
    assert pinarm.certify(own, n_states=3).ok
    assert pinarm.check_urdf(path, package_dirs=PACKAGES).ok


def _make_test_line(text: str) -> str:
    return next(line for line in text.splitlines() if line.startswith("make test "))


def test_readme_and_getting_started_say_what_make_test_runs() -> None:
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    recipe = makefile.split("\ntest:", 1)[1].split("\n\n", 1)[0]
    tools = [
        tool
        for tool, marker in (("ruff", "ruff check"), ("mypy", "mypy"), ("test suite", "pytest"))
        if marker in recipe
    ]
    assert tools == ["ruff", "mypy", "test suite"]
    guide = (ROOT / "docs" / "getting-started.md").read_text(encoding="utf-8")
    lines = {_make_test_line(README), _make_test_line(guide)}
    assert len(lines) == 1, lines  # the two pages say the same
    (line,) = lines
    assert "ruff, mypy and the whole test suite" in line


def test_the_robots_guide_says_where_example_robot_data_keeps_its_urdfs(capsys) -> None:
    from pinarm import catalog
    from pinarm.cli import main

    guide = (ROOT / "docs" / "guide" / "robots.md").read_text(encoding="utf-8")
    assert "no Python module" in guide and "`pinarm info panda`" in guide
    assert "catalog.example_robot_data_share()" in guide and "package_dirs=share" in guide
    share = catalog.example_robot_data_share()
    assert share is not None
    assert main(["info", "panda", "--json"]) == 0
    urdf = Path(json.loads(capsys.readouterr().out)["urdf"])
    assert urdf.is_relative_to(share / "example-robot-data" / "robots")
