"""rrrr_pin.urdf: the generated URDF loads with the same endpoint in yourdfpy, MuJoCo, ikpy,
PyBullet and urdfdom, matches the committed file, and carries the promised geometry."""

from __future__ import annotations

import io
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

import rrrr_pin.robot
from rrrr_pin.errors import InvalidLinkLengths
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_position
from rrrr_pin.robot.urdf import DEFAULT_URDF, ENDPOINT_FRAME, JOINT_NAMES, LINK_COLOURS, build_robot, urdf_string

LINK_SETS = [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2), LinkLengths(1.2, 0.4, 0.9, 0.3)]
IDS = ["paper", "small", "long-forearm"]
CHECK_URDF = Path(sys.executable).parent / "check_urdf"


def random_q(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-math.pi, math.pi, size=(n, 4))


@pytest.fixture(params=range(len(LINK_SETS)), ids=IDS)
def links(request):
    return LINK_SETS[request.param]


@pytest.fixture
def urdf_file(tmp_path, links):
    path = tmp_path / "rrrr.urdf"
    path.write_text(urdf_string(links), encoding="utf-8")
    return path


REPO_URDF = Path(__file__).resolve().parent.parent / "robots" / "rrrr_description" / "urdf" / "rrrr.urdf"


@pytest.mark.parametrize("path", [DEFAULT_URDF, REPO_URDF], ids=["package-data", "robots"])
def test_committed_urdf_is_the_generated_one(path):
    assert path.is_file(), path
    committed = path.read_text(encoding="utf-8")
    assert committed == urdf_string(PAPER_LINKS), (
        f"{path} is stale: regenerate both copies with `rrrr-pin urdf -o robots/rrrr_description/urdf/rrrr.urdf` "
        "and `rrrr-pin urdf -o rrrr_pin/robot/data/rrrr.urdf`"
    )


def test_default_urdf_is_package_data():
    assert DEFAULT_URDF.parent.parent == Path(rrrr_pin.robot.__file__).parent


def test_xml_text_is_clean_and_deterministic(links):
    text = urdf_string(links)
    assert text == urdf_string(links)
    assert text.startswith('<?xml version="1.0" encoding="utf-8"?>\n')
    assert text.endswith("</robot>\n")
    assert not re.search(r"(?<![\w.])-0\.0(?=[\s\"])", text)  # no negative zeros
    assert "package://" not in text and "<mesh" not in text
    root = etree.fromstring(text.encode())
    assert root.tag == "robot" and root.get("name") == "rrrr"
    assert " ".join(repr(v) for v in links.as_tuple()) in text  # the header comment names the links
    assert etree.fromstring(urdf_string(links, name="arm").encode()).get("name") == "arm"


def test_generator_refuses_bad_links():
    with pytest.raises(InvalidLinkLengths):
        urdf_string(LinkLengths(2, 1, 1, -0.5))


# --- other URDF readers ----------------------------------------------------------------


def test_yourdfpy_validates_and_agrees(links):
    import yourdfpy

    model = yourdfpy.URDF.load(
        io.BytesIO(urdf_string(links).encode()), build_scene_graph=True, load_meshes=False
    )
    assert model.validate() is True
    assert model.actuated_joint_names == list(JOINT_NAMES)
    q = random_q(200, 21)
    got = []
    for qi in q:
        model.update_cfg(qi)
        got.append(model.get_transform(ENDPOINT_FRAME)[:3, 3])
    np.testing.assert_allclose(got, fk_position(q, links), rtol=0, atol=1e-9)


def _mujoco_model(xml: str, *, keep_frames: bool):
    import mujoco

    if keep_frames:  # MuJoCo's URDF extension: do not fuse the fixed endpoint body into link4
        xml = xml.replace(
            '<robot name="rrrr">',
            '<robot name="rrrr"><mujoco><compiler fusestatic="false" discardvisual="false"/></mujoco>',
            1,
        )
    return mujoco.MjModel.from_xml_string(xml)


def test_mujoco_keeps_the_endpoint_and_agrees(links):
    import mujoco

    model = _mujoco_model(urdf_string(links), keep_frames=True)
    data = mujoco.MjData(model)
    assert model.nq == 4 and model.njnt == 4
    endpoint = model.body(ENDPOINT_FRAME).id
    q = random_q(200, 22)
    got = []
    for qi in q:
        data.qpos[:] = qi
        mujoco.mj_kinematics(model, data)
        got.append(data.xpos[endpoint].copy())
    np.testing.assert_allclose(got, fk_position(q, links), rtol=0, atol=1e-9)
    np.testing.assert_allclose(model.jnt_range, [[-math.pi, math.pi]] * 4)


def test_mujoco_default_load_fuses_the_endpoint_but_agrees(links):
    import mujoco

    model = _mujoco_model(urdf_string(links), keep_frames=False)
    data = mujoco.MjData(model)
    link4 = model.body("link4").id
    q = random_q(200, 23)
    got = []
    for qi in q:
        data.qpos[:] = qi
        mujoco.mj_kinematics(model, data)
        got.append(data.xpos[link4] + data.xmat[link4].reshape(3, 3) @ [links.a4, 0.0, 0.0])
    np.testing.assert_allclose(got, fk_position(q, links), rtol=0, atol=1e-9)


def test_mujoco_accepts_the_masses_and_inertias(links):
    xml = urdf_string(links)
    model = _mujoco_model(xml, keep_frames=True)
    root = etree.fromstring(xml.encode())
    for i, length in enumerate(links.as_tuple(), start=1):
        radius = float(root.find(f"link[@name='link{i}']/visual/geometry/cylinder").get("radius"))
        body = model.body(f"link{i}")
        mass = 1000.0 * math.pi * radius**2 * length
        assert body.mass[0] == pytest.approx(mass, rel=1e-9)
        principal = sorted(body.inertia)
        assert principal == pytest.approx(
            sorted([mass * radius**2 / 2] + [mass * (3 * radius**2 + length**2) / 12] * 2), rel=1e-9
        )
        np.testing.assert_allclose(np.linalg.norm(body.ipos), length / 2, rtol=1e-12)
    assert model.body(ENDPOINT_FRAME).mass[0] == 0.0


def test_ikpy_agrees(urdf_file, links):
    import warnings

    import ikpy.chain

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        chain = ikpy.chain.Chain.from_urdf_file(
            str(urdf_file),
            base_elements=["base_link"],
            active_links_mask=[False, True, True, True, True, False],
        )
    assert [link.name for link in chain.links[1:]] == [*JOINT_NAMES, "endpoint_joint"]
    q = random_q(100, 24)
    got = [chain.forward_kinematics([0.0, *qi, 0.0])[:3, 3] for qi in q]
    np.testing.assert_allclose(got, fk_position(q, links), rtol=0, atol=1e-9)


def test_pybullet_agrees(urdf_file, links):
    import pybullet

    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(urdf_file), useFixedBase=True, physicsClientId=client)
        names = [pybullet.getJointInfo(body, j, physicsClientId=client)[1].decode() for j in range(5)]
        assert names == [*JOINT_NAMES, "endpoint_joint"]
        # explicit zero inertials: PyBullet would otherwise give base and endpoint 1 kg each
        assert pybullet.getDynamicsInfo(body, -1, physicsClientId=client)[0] == 0.0
        assert pybullet.getDynamicsInfo(body, 4, physicsClientId=client)[0] == 0.0
        q = random_q(100, 25)
        got = []
        for qi in q:
            for j, angle in enumerate(qi):
                pybullet.resetJointState(body, j, angle, physicsClientId=client)
            state = pybullet.getLinkState(body, 4, computeForwardKinematics=True, physicsClientId=client)
            got.append(state[4])
    finally:
        pybullet.disconnect(client)
    # Bullet stores poses in single precision
    np.testing.assert_allclose(got, fk_position(q, links), rtol=0, atol=2e-6)


def test_urdfdom_check_urdf_parses_the_tree(urdf_file):
    assert CHECK_URDF.is_file(), CHECK_URDF
    result = subprocess.run([str(CHECK_URDF), str(urdf_file)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert "Successfully Parsed XML" in result.stdout
    assert "robot name is: rrrr" in result.stdout
    assert "root Link: base_link has 1 child(ren)" in result.stdout
    children = re.findall(r"^( *)child\(1\):\s+(\S+)$", result.stdout, flags=re.M)
    assert [name for _, name in children] == ["link1", "link2", "link3", "link4", "endpoint"]
    indents = [len(pad) for pad, _ in children]
    assert indents == sorted(indents) and len(set(indents)) == 5  # one chain, each a level deeper


def test_check_urdf_itself_can_fail(tmp_path):
    # the urdfdom check above is only worth something if a broken file fails it
    path = tmp_path / "broken.urdf"
    path.write_text(
        urdf_string(PAPER_LINKS).replace('<child link="link3"/>', '<child link="nowhere"/>'), encoding="utf-8"
    )
    result = subprocess.run([str(CHECK_URDF), str(path)], capture_output=True, text=True, timeout=60)
    assert result.returncode != 0


# --- structure and geometry, read from the XML --------------------------------------------


def test_joints_are_four_revolute_with_limits(links):
    root = etree.fromstring(urdf_string(links).encode())
    joints = root.findall("joint")
    assert [j.get("name") for j in joints] == [*JOINT_NAMES, "endpoint_joint"]
    for joint in joints[:4]:
        assert joint.get("type") == "revolute"
        assert joint.find("axis").get("xyz").split() == ["0.0", "0.0", "1.0"]
        limit = joint.find("limit")
        assert float(limit.get("lower")) == -math.pi and float(limit.get("upper")) == math.pi
        assert float(limit.get("effort")) > 0 and float(limit.get("velocity")) > 0
    assert joints[4].get("type") == "fixed"
    assert [float(v) for v in joints[4].find("origin").get("xyz").split()] == [links.a4, 0.0, 0.0]
    # the joint origins are the constant parts of the DH rows: (0,0,a1) with Rx(pi/2), then (a_i,0,0)
    origins = [[float(v) for v in j.find("origin").get("xyz").split()] for j in joints[:4]]
    assert origins == [[0, 0, 0], [0, 0, links.a1], [links.a2, 0, 0], [links.a3, 0, 0]]
    assert [float(v) for v in joints[1].find("origin").get("rpy").split()] == [math.pi / 2, 0, 0]


def test_geometry_colours_and_inertials(links):
    root = etree.fromstring(urdf_string(links).encode())
    by_name = {link.get("name"): link for link in root.findall("link")}
    assert set(by_name) == {"base_link", "link1", "link2", "link3", "link4", ENDPOINT_FRAME}
    link_rgba = []
    for i, length in enumerate(links.as_tuple(), start=1):
        link = by_name[f"link{i}"]
        visuals = link.findall("visual")
        cylinders = [v for v in visuals if v.find("geometry/cylinder") is not None]
        spheres = [v for v in visuals if v.find("geometry/sphere") is not None]
        assert len(cylinders) == 1 and len(spheres) == 1
        cylinder = cylinders[0].find("geometry/cylinder")
        radius = float(cylinder.get("radius"))
        assert float(cylinder.get("length")) == pytest.approx(length, abs=1e-12)
        rgba = [float(v) for v in cylinders[0].find("material/color").get("rgba").split()]
        assert rgba == list(LINK_COLOURS[f"link{i}"])
        link_rgba.append(tuple(rgba))
        assert [float(v) for v in spheres[0].find("material/color").get("rgba").split()] == list(
            LINK_COLOURS["joint"]
        )
        assert link.find("collision/geometry/cylinder").attrib == cylinder.attrib
        # solid cylinder, density 1000 kg/m^3:
        # m = rho pi r^2 L, I_axis = m r^2 / 2, I_perp = m (3 r^2 + L^2) / 12
        inertial = link.find("inertial")
        mass = float(inertial.find("mass").get("value"))
        assert mass == pytest.approx(1000.0 * math.pi * radius**2 * length, rel=1e-11)
        tensor = inertial.find("inertia").attrib
        along = "izz" if i == 1 else "ixx"
        perpendicular = [k for k in ("ixx", "iyy", "izz") if k != along]
        assert float(tensor[along]) == pytest.approx(mass * radius**2 / 2, rel=1e-11)
        for key in perpendicular:
            assert float(tensor[key]) == pytest.approx(mass * (3 * radius**2 + length**2) / 12, rel=1e-11)
        assert all(float(tensor[k]) == 0.0 for k in ("ixy", "ixz", "iyz"))
    assert len(set(link_rgba)) == 4
    assert len(set(map(tuple, LINK_COLOURS.values()))) == len(LINK_COLOURS)
    for frame in ("base_link", ENDPOINT_FRAME):
        assert float(by_name[frame].find("inertial/mass").get("value")) == 0.0
    assert by_name[ENDPOINT_FRAME].find("visual/geometry/sphere") is not None


def test_build_robot_returns_yourdfpy_robot():
    from yourdfpy.urdf import Robot

    robot = build_robot(LinkLengths(1.2, 0.4, 0.9, 0.3), name="x")
    assert isinstance(robot, Robot) and robot.name == "x"
    assert [j.name for j in robot.joints] == [*JOINT_NAMES, "endpoint_joint"]


LIMITS = [(-1.5, 1.5), (-0.2, 2.1), (-2.6, 0.0), (-1.7, 1.7)]  # rad


def test_joint_limits_and_velocities_are_written_and_read_back(tmp_path):
    from rrrr_pin.robot.model import load

    path = tmp_path / "limited.urdf"
    path.write_text(urdf_string(PAPER_LINKS, limits=LIMITS, velocity=[0.5, 0.6, 0.7, 0.8]), encoding="utf-8")
    robot = load(path)
    np.testing.assert_array_equal(robot.model.lowerPositionLimit, [lo for lo, _ in LIMITS])
    np.testing.assert_array_equal(robot.model.upperPositionLimit, [hi for _, hi in LIMITS])
    np.testing.assert_array_equal(robot.model.velocityLimit, [0.5, 0.6, 0.7, 0.8])
    assert robot.links.as_tuple() == pytest.approx(PAPER_LINKS.as_tuple(), abs=1e-12)
    one = load_xml(urdf_string(PAPER_LINKS, velocity=1.25), tmp_path)
    np.testing.assert_array_equal(one.model.velocityLimit, [1.25] * 4)
    np.testing.assert_array_equal(one.model.upperPositionLimit, [math.pi] * 4)  # the default limits stay
    assert urdf_string(PAPER_LINKS, limits=None, velocity=None) == urdf_string(PAPER_LINKS)


def load_xml(xml, tmp_path):
    from rrrr_pin.robot.model import load

    path = tmp_path / "other.urdf"
    path.write_text(xml, encoding="utf-8")
    return load(path)


@pytest.mark.parametrize("limits, velocity", [
    ([(1.0, -1.0)] + LIMITS[1:], None),
    ([(0.0, 0.0)] + LIMITS[1:], None),
    ([(math.nan, 1.0)] + LIMITS[1:], None),
    (LIMITS[:3], None),
    (None, [1.0, 2.0]),
    (None, 0.0),
    (None, [1.0, 1.0, math.inf, 1.0]),
    ([(-4.0, 4.0)] + LIMITS[1:], None),  # wider than a full turn
])
def test_bad_joint_limits_are_typed_errors(limits, velocity):
    from rrrr_pin.errors import InvalidInput

    with pytest.raises(InvalidInput):
        urdf_string(PAPER_LINKS, limits=limits, velocity=velocity)


def test_a_joint_range_is_at_most_a_full_turn_in_the_unit_given():
    from rrrr_pin.errors import InvalidInput
    from rrrr_pin.robot.urdf import joint_limits

    pairs, _ = joint_limits([(-math.pi, math.pi), (0.0, 2.0 * math.pi), (-1.0, 1.0), (0.0, 1.0)])
    assert pairs[1] == (0.0, 2.0 * math.pi)
    with pytest.raises(InvalidInput, match="j3"):
        joint_limits([(-1.0, 1.0), (-1.0, 1.0), (-3.2, 3.2), (-1.0, 1.0)])
    joint_limits([-180, 180, 0, 360, -10, 10, 0, 1], turn=360.0, unit="deg")
    with pytest.raises(InvalidInput, match=r"j4 \[-1000.0, 1000.0\] span 2000 deg"):
        joint_limits([-180, 180, 0, 360, -10, 10, -1000, 1000], turn=360.0, unit="deg")
