"""The canonical URDF: every robot's model built from it is the model built from its file, bit
for bit; the strict grammar of numbers, names and elements; what real URDFs carry is accepted."""

from __future__ import annotations

from pathlib import Path

import pinocchio as pin
import pytest
from helpers import ARM, LIMIT, inertial, model_difference

import pinarm
from pinarm import catalog, urdf_canonical
from pinarm.errors import URDFError

GOOD = ARM.format(limit=LIMIT, inertial=inertial())
# Each robot's URDF once (panda_arm is the Panda's file).
FILES = sorted({str(catalog.info(name).urdf) for name in pinarm.robots()})


def canonical_text(text: str) -> urdf_canonical.CanonicalURDF:
    return urdf_canonical.canonical("robot.urdf", text.encode())


@pytest.mark.parametrize("path", FILES, ids=[Path(p).stem for p in FILES])
def test_every_robot_builds_the_same_model_from_its_canonical_text(path: str) -> None:
    document = urdf_canonical.canonical(path)
    from_file = pin.buildModelFromUrdf(path)
    assert model_difference(pin.buildModelFromXML(document.text), from_file) is None
    assert (document.n_joints, document.n_dofs) == (
        from_file.njoints
        - 1
        + sum(f.type == pin.FrameType.FIXED_JOINT for f in from_file.frames[1:]),
        from_file.nv,
    )
    # The canonical document is a fixed point of its own reading.
    assert canonical_text(document.text).text == document.text


@pytest.mark.slow
def test_every_example_robot_data_urdf_builds_the_same_model_or_neither_does() -> None:
    share = catalog.example_robot_data_share()
    if share is None:
        pytest.skip("example-robot-data is not installed")
    files = sorted((share / "example-robot-data" / "robots").rglob("*.urdf"))
    assert len(files) > 50
    identical = 0
    for path in files:
        try:
            document = urdf_canonical.canonical(path)
        except URDFError:
            with pytest.raises(ValueError, match="does not contain a valid URDF model"):
                pin.buildModelFromUrdf(str(path))  # urdfdom refuses it too (ur3: no name)
            continue
        built = pin.buildModelFromXML(document.text)
        assert model_difference(built, pin.buildModelFromUrdf(str(path))) is None, path
        identical += 1
    assert identical >= len(files) - 1


@pytest.mark.slow
def test_the_visual_geometry_from_the_canonical_text_is_the_files() -> None:
    info = catalog.info("panda")
    document = urdf_canonical.canonical(info.urdf)
    model = pin.buildModelFromXML(document.text)
    dirs = [str(p) for p in info.package_dirs]
    kind = pin.GeometryType.VISUAL
    ours = pin.buildGeomFromUrdfString(model, document.text, kind, package_dirs=dirs)
    theirs = pin.buildGeomFromUrdf(model, str(info.urdf), kind, package_dirs=dirs)
    assert ours.ngeoms == theirs.ngeoms > 0
    for a, b in zip(ours.geometryObjects, theirs.geometryObjects, strict=True):
        assert (a.name, a.meshPath, a.parentJoint, a.parentFrame) == (
            b.name,
            b.meshPath,
            b.parentJoint,
            b.parentFrame,
        )
        assert (a.placement.homogeneous == b.placement.homogeneous).all()
        assert (a.meshScale == b.meshScale).all()


def test_load_keeps_the_canonical_text_for_the_geometry_builders() -> None:
    robot = pinarm.load("panda_arm")
    assert robot.info.urdf_text == urdf_canonical.canonical(robot.info.urdf).text
    assert "gazebo" not in robot.info.urdf_text and "mu_viscous" not in robot.info.urdf_text
    assert "urdf_text" not in repr(robot.info)
    assert robot.visual_model.ngeoms > 0


@pytest.mark.parametrize(
    "number", ["1", "-1.", ".5", "+2E+5", "1e-3", "0.000", " 7 ", "1234567890.0987654321"]
)
def test_c_decimal_numbers_are_accepted_and_reprinted_exactly(number: str) -> None:
    document = canonical_text(GOOD.replace('mass value="1.0"', f'mass value="{number}"'))
    assert f'<mass value="{float(number)!r}"/>' in document.text


@pytest.mark.parametrize(
    "number",
    ["1_0", "0x1p3", "inf", "-infinity", "nan", "1,5", "\u0661", "1e", "--1", "1.0f", "", "1 2"],
)
def test_numbers_outside_c_decimal_grammar_are_refused(number: str) -> None:
    with pytest.raises(URDFError, match="<mass value=") as caught:
        canonical_text(GOOD.replace('mass value="1.0"', f'mass value="{number}"'))
    assert caught.value.element == "link 'arm' <inertial> <mass>"


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ("<inertial>", "<inertail/><inertial>", "did you mean 'inertial'?"),
        ('<axis xyz="0 0 1"/>', '<axes xyz="0 0 1"/>', "did you mean 'axis'?"),
        ('type="revolute"', 'type="revolut"', "did you mean 'revolute'?"),
        ('<child link="arm"/>', '<child link="amr"/>', "names no link; did you mean 'arm'?"),
        ('effort="10"', 'efort="10"', "did you mean 'effort'?"),
        ('<link name="base"/>', '<link nam="base"/>', "did you mean 'name'?"),
    ],
)
def test_unknown_names_get_the_close_match(old: str, new: str, words: str) -> None:
    assert old in GOOD
    with pytest.raises(URDFError, match=words):
        canonical_text(GOOD.replace(old, new, 1))


@pytest.mark.parametrize(
    ("old", "new", "words"),
    [
        ('<mass value="1.0"/>', "", "<mass> is missing"),
        ('ixy="0.0" ', "", "the attribute ixy is missing"),
        ('<child link="arm"/>', "", "<child> is missing"),
        ('<robot name="arm">', "<robot>", "the attribute name is missing"),
        ('<link name="arm">', '<link name="base">', "duplicate link name"),
        ('<child link="arm"/>', '<child link="base"/>', "the joints form a cycle"),
        ("</robot>", "", "malformed XML: no element found (line 14"),
    ],
)
def test_structural_refusals(old: str, new: str, words: str) -> None:
    assert old in GOOD
    with pytest.raises(URDFError, match=words.replace("(", r"\(")):
        canonical_text(GOOD.replace(old, new, 1))


def test_the_root_is_a_robot() -> None:
    with pytest.raises(URDFError, match="the root element is <sdf>, expected <robot>"):
        canonical_text("<sdf/>")


def test_a_geometry_holds_exactly_one_shape() -> None:
    visual = '<visual><geometry><box size="1 1 1"/><sphere radius="1"/></geometry></visual>'
    with pytest.raises(
        URDFError, match="exactly one of <box>, <cylinder>, <sphere>, <mesh>, got 2"
    ):
        canonical_text(GOOD.replace("</link>\n</robot>", visual + "</link>\n</robot>"))


def test_what_real_urdfs_carry_for_other_tools_is_accepted_and_left_out() -> None:
    extras = GOOD.replace(
        '<robot name="arm">',
        '<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<gazebo reference="arm"><sensor:x xmlns:sensor="urn:s"><mu1>0.2</mu1></sensor:x></gazebo>'
        "<transmission><joint name='j1'/></transmission>",
    ).replace(
        '<link name="arm">',
        '<link name="arm" type="x"><contact><lateral_friction value="1"/></contact>',
    )
    extras = extras.replace(LIMIT, LIMIT.replace("/>", ' gear_velocity="3"/>'))
    document = canonical_text(extras)
    assert document.text == canonical_text(GOOD).text
    for word in ("gazebo", "transmission", "xmlns", "contact", "gear_velocity", 'type="x"'):
        assert word not in document.text


def test_names_are_data_in_the_canonical_text() -> None:
    name = 'arm"/><link name="evil'
    text = GOOD.replace('"arm"', '"arm&quot;/&gt;&lt;link name=&quot;evil"')
    document = canonical_text(text)
    model = pin.buildModelFromXML(document.text)
    assert name in [f.name for f in model.frames]
    assert "evil" not in [f.name for f in model.frames]


def test_a_file_that_is_no_regular_file_is_refused(tmp_path: Path) -> None:
    with pytest.raises(URDFError, match="no such file"):
        urdf_canonical.canonical(tmp_path / "none.urdf")
    with pytest.raises(URDFError, match="not a regular file"):
        urdf_canonical.read_bytes(tmp_path)
