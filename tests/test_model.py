"""rrrr_pin.model: Pinocchio's endpoint against eq. 1 / eq. 2, the paper's Table 2, the loader's checks."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from lxml import etree

from rrrr_pin.errors import InvalidInput, InvalidURDF, OutsideArmClass, RrrrPinError, UnknownFrame
from rrrr_pin.kinematics.dh import PAPER_LINKS, LinkLengths, fk_points, fk_position, jacobian
from rrrr_pin.methods import solve
from rrrr_pin.robot import model as rmodel
from rrrr_pin.robot.model import endpoint_jacobian, endpoint_position, frame_id, links_from_model, load
from rrrr_pin.robot.urdf import DEFAULT_URDF, LINK_COLOURS, urdf_string

LINK_SETS = [PAPER_LINKS, LinkLengths(0.3, 0.7, 0.45, 0.2), LinkLengths(1.2, 0.4, 0.9, 0.3)]
IDS = ["paper", "small", "long-forearm"]


@pytest.fixture(scope="module", params=range(len(LINK_SETS)), ids=IDS)
def case(request):
    """(the intended link lengths, the arm loaded for them: the committed file for the paper's)."""
    links = LINK_SETS[request.param]
    return links, (load() if links == PAPER_LINKS else load(links=links))


def random_q(n: int, seed: int) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-math.pi, math.pi, size=(n, 4))


# --- Pinocchio == eq. 1 / eq. 2 -----------------------------------------------------------


def test_endpoint_position_and_jacobian_equal_eq1_eq2(case):
    links, robot = case
    model, data, fid = robot.model, robot.data, robot.frame_id
    q = random_q(1000, 11)
    positions = np.array([endpoint_position(model, data, qi, fid) for qi in q])
    jacobians = np.array([endpoint_jacobian(model, data, qi, fid) for qi in q])
    np.testing.assert_allclose(positions, fk_position(q, links), rtol=0, atol=1e-12)
    np.testing.assert_allclose(jacobians, jacobian(q, links), rtol=0, atol=1e-12)
    assert jacobians.shape == (1000, 3, 4)


def test_jacobian_matches_finite_differences_of_pinocchio_fk(case):
    _, robot = case
    model, data, fid = robot.model, robot.data, robot.frame_id
    h = 1e-6
    for q in random_q(100, 12):
        fd = np.zeros((3, 4))
        for k in range(4):
            dq = np.zeros(4)
            dq[k] = h
            fd[:, k] = (
                endpoint_position(model, data, q + dq, fid) - endpoint_position(model, data, q - dq, fid)
            ) / (2 * h)
        np.testing.assert_allclose(endpoint_jacobian(model, data, q, fid), fd, atol=1e-8)


def test_links_read_back(case):
    links, robot = case
    assert robot.links.as_tuple() == pytest.approx(links.as_tuple(), abs=1e-12)
    assert links_from_model(robot.model, robot.frame_id) == robot.links


def test_generated_model_has_the_given_links_not_the_papers():
    links = LinkLengths(1.2, 0.4, 0.9, 0.3)
    r = load(links=links)
    assert r.source == "<generated>"
    assert r.links.as_tuple() == pytest.approx(links.as_tuple(), abs=1e-12)
    # the straight arm reaches a2 + a3 + a4 along x at height a1
    np.testing.assert_allclose(
        endpoint_position(r.model, r.data, np.zeros(4), r.frame_id), [links.reach, 0, links.a1], atol=1e-12
    )
    r2 = load(links=[1.2, 0.4, 0.9, 0.3])
    assert r2.links == r.links


# --- the paper's Table 2 ------------------------------------------------------------------

TABLE_2 = [
    ((1.5, -1.0, 2.5), (-33.6901, 64.9475, -69.7874, -35.1833)),
    ((1.5, -1.0, 2.5), (-33.6900, -31.7057, 64.2213, 44.9195)),
    ((1.5, -1.0, 2.5), (-33.6901, 16.7392, -32.6567, 119.3921)),
    ((-1.8, 0.5, 1.5), (164.4759, 32.8290, -69.3625, -26.8058)),
    ((-1.8, 0.5, 1.5), (164.4759, 31.1339, -64.4487, -36.0110)),
    ((-1.8, 0.5, 1.5), (164.4759, -10.5806, -38.7526, 111.4938)),
]


@pytest.mark.parametrize(("target", "q_deg"), TABLE_2)
def test_table_2_configurations_reach_the_papers_targets(target, q_deg):
    r = load()
    q = np.radians(q_deg)
    p = endpoint_position(r.model, r.data, q, r.frame_id)
    # q_f is printed to 4 decimals: each angle may be off by 0.5e-4 deg. The position error
    # that allows is |J| times that, row by row; the paper's own residual is < 1e-6.
    rounding = np.radians(0.5e-4)
    tolerance = np.abs(endpoint_jacobian(r.model, r.data, q, r.frame_id)).sum(axis=1) * rounding + 1e-6
    assert np.all(tolerance < 8e-6)
    assert np.all(np.abs(p - target) <= tolerance), (p - target, tolerance)


# --- loading ----------------------------------------------------------------------------


def test_default_load_is_the_committed_file():
    r = load()
    assert r.source == str(DEFAULT_URDF)
    assert r.xml == DEFAULT_URDF.read_text(encoding="utf-8")
    assert r.model.nq == 4 and r.model.nv == 4
    assert [r.model.names[i] for i in range(1, 5)] == ["j1", "j2", "j3", "j4"]
    assert r.model.frames[r.frame_id].name == "endpoint"
    assert r.links == PAPER_LINKS


def test_load_without_the_committed_file_generates_the_papers_arm(monkeypatch, tmp_path):
    # As in a wheel install, where robots/ is not installed beside the package.
    monkeypatch.setattr(rmodel, "DEFAULT_URDF", tmp_path / "absent" / "rrrr.urdf")
    r = load()
    assert r.source == "<generated>"
    assert r.links == PAPER_LINKS
    q = random_q(20, 13)
    np.testing.assert_allclose(
        [endpoint_position(r.model, r.data, qi, r.frame_id) for qi in q], fk_position(q, PAPER_LINKS), atol=1e-12
    )


def test_load_a_path_given_as_str(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(urdf_string(LinkLengths(0.3, 0.7, 0.45, 0.2)), encoding="utf-8")
    r = load(str(path))
    assert r.source == str(path)
    assert r.links.as_tuple() == pytest.approx((0.3, 0.7, 0.45, 0.2), abs=1e-12)


def test_load_refuses_urdf_and_links_together():
    with pytest.raises(InvalidInput, match="links"):
        load(DEFAULT_URDF, links=PAPER_LINKS)


def _edited(edit) -> str:
    root = etree.fromstring(urdf_string(PAPER_LINKS).encode())
    edit(root)
    return etree.tostring(root, encoding="unicode")


def _joint(root, name):
    return root.find(f"joint[@name='{name}']")


def _three_joints(root):
    root.remove(_joint(root, "j4"))
    root.remove(root.find("link[@name='link4']"))
    _joint(root, "endpoint_joint").find("parent").set("link", "link3")


def _no_endpoint(root):
    root.remove(_joint(root, "endpoint_joint"))
    root.remove(root.find("link[@name='endpoint']"))


def _endpoint_on_link2(root):
    _joint(root, "endpoint_joint").find("parent").set("link", "link2")


def _branch(root):
    _joint(root, "j4").find("parent").set("link", "link2")


def _zero_a4(root):
    _joint(root, "endpoint_joint").find("origin").set("xyz", "0 0 0")


def _no_limits(root):
    _joint(root, "j3").remove(_joint(root, "j3").find("limit"))


def _missing_mesh(root):
    sphere = root.find("link[@name='endpoint']/visual/geometry/sphere")
    sphere.getparent().replace(sphere, etree.Element("mesh", filename="package://nothere/tip.stl"))


BAD_URDFS = {
    "not-xml": ("this is <not xml", "not well-formed XML"),
    "empty": ("", "not well-formed XML"),
    "not-robot": ("<sdf version='1.6'><model name='x'/></sdf>", "root element is <sdf>"),
    "no-endpoint": (_edited(_no_endpoint), "no frame named 'endpoint'"),
    "no-links": ("<robot name='x'/>", "is not a valid URDF (No link elements found"),
    "no-limits": (_edited(_no_limits), "Joint [j3] is of type REVOLUTE but it does not specify limits"),
}

OUTSIDE_THE_CLASS = {
    "prismatic": (lambda r: _joint(r, "j2").set("type", "prismatic"), "four revolute joints"),
    "three-joints": (_three_joints, "four revolute joints"),
    "endpoint-early": (_endpoint_on_link2, "four revolute joints"),
    "branched": (_branch, "four revolute joints"),
    "zero-a4": (_zero_a4, "three links"),
    "j3-about-x": (lambda r: _joint(r, "j3").find("axis").set("xyz", "1 0 0"), "parallel pitch axes"),
}


@pytest.mark.parametrize("case", list(BAD_URDFS))
def test_loader_rejects(case, tmp_path, capfd):
    text, why = BAD_URDFS[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InvalidURDF) as info:
        load(path)
    assert capfd.readouterr() == ("", "")  # urdfdom's complaints go into the message, not onto stderr
    message = str(info.value)
    assert why in message, message
    assert str(path) in message and "\n" not in message
    assert info.value.source == str(path)


@pytest.mark.parametrize("case", list(OUTSIDE_THE_CLASS))
def test_arms_outside_the_class_load_for_newton_and_refuse_the_closed_forms(case, tmp_path, capfd):
    """Once refused by load(); now loaded: newton solves them, the closed forms say which test failed."""
    edit, test = OUTSIDE_THE_CLASS[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(_edited(edit), encoding="utf-8")
    robot = load(path)
    assert capfd.readouterr() == ("", "")
    assert robot.arm is None and robot.links is None and robot.arm_error.test == test
    q = np.clip(np.full(robot.model.nq, 0.3), robot.model.lowerPositionLimit, robot.model.upperPositionLimit)
    target = endpoint_position(robot.model, robot.data, q, robot.frame_id)
    for method in ("closest", "min-norm"):
        with pytest.raises(OutsideArmClass, match=test):
            solve(robot, target, method=method)
    result = solve(robot, target, method="newton", guess=np.zeros(robot.model.nq))
    assert result.converged and result.residual < 1e-10 and result.validation is None


def test_a_continuous_joint_is_one_angle_of_one_turn(tmp_path):
    """Once outside the class (Pinocchio's cos, sin); now a revolute joint limited to [-pi, pi] rad: the paper's arm."""
    path = tmp_path / "continuous.urdf"
    path.write_text(_edited(lambda r: _joint(r, "j3").set("type", "continuous")), encoding="utf-8")
    robot = load(path)
    assert robot.model.nq == 4 and robot.links == PAPER_LINKS and robot.arm is not None
    assert (robot.model.lowerPositionLimit[2], robot.model.upperPositionLimit[2]) == (-math.pi, math.pi)


def test_missing_meshes_load_for_kinematics_with_a_note(tmp_path):
    path = tmp_path / "mesh.urdf"
    path.write_text(_edited(_missing_mesh), encoding="utf-8")
    robot = load(path)
    assert robot.links == PAPER_LINKS and "package://nothere/tip.stl" in robot.geometry_note
    assert robot.collision_model.ngeoms == 0
    drawn = [g.name for g in robot.visual_model.geometryObjects]
    assert "drawn_tool" in drawn and sum(name.startswith("drawn_link") for name in drawn) == 4  # j1->j2 ... j4->tip
    data, gdata = robot.model.createData(), pin.GeometryData(robot.visual_model)
    q = np.array([0.3, -0.2, 0.5, 0.1])
    pin.forwardKinematics(robot.model, data, q)
    pin.updateGeometryPlacements(robot.model, data, robot.visual_model, gdata)
    tool = gdata.oMg[robot.visual_model.getGeometryId("drawn_tool")].translation
    np.testing.assert_allclose(tool, endpoint_position(robot.model, robot.data, q, robot.frame_id), atol=1e-12)


def test_loader_rejects_missing_file_and_directory(tmp_path):
    with pytest.raises(InvalidURDF, match="does not exist") as info:
        load(tmp_path / "nope.urdf")
    assert "nope.urdf" in str(info.value)
    with pytest.raises(InvalidURDF, match="is a directory"):
        load(tmp_path)


def test_loader_rejects_undecodable_file(tmp_path):
    path = tmp_path / "latin1.urdf"
    path.write_bytes(b"<robot name='\xe9'/>")
    with pytest.raises(InvalidURDF, match="cannot be read"):
        load(path)


def test_errors_share_the_base_class():
    assert issubclass(InvalidURDF, RrrrPinError) and issubclass(UnknownFrame, RrrrPinError)


# --- frames and arguments -----------------------------------------------------------------


def test_frame_id_and_unknown_frame():
    r = load()
    assert frame_id(r.model, "endpoint") == r.frame_id
    assert r.model.frames[frame_id(r.model, "link3")].name == "link3"
    with pytest.raises(UnknownFrame) as info:
        frame_id(r.model, "tool0")
    assert "'tool0'" in str(info.value) and "endpoint" in str(info.value)
    assert info.value.name == "tool0" and "endpoint" in info.value.available
    assert isinstance(info.value, KeyError)


@pytest.mark.parametrize("frame", [-1, 10_000, 2.0, "endpoint", True])
def test_endpoint_functions_refuse_bad_frames(frame):
    r = load()
    with pytest.raises(UnknownFrame):
        endpoint_position(r.model, r.data, np.zeros(4), frame)
    with pytest.raises(UnknownFrame):
        endpoint_jacobian(r.model, r.data, np.zeros(4), frame)


@pytest.mark.parametrize("q", [[0, 0, 0], [0, 0, 0, float("nan")], [[0, 0, 0, 0]] * 2, "abcd", None])
def test_endpoint_functions_refuse_bad_q(q):
    r = load()
    with pytest.raises(InvalidInput) as info:
        endpoint_position(r.model, r.data, q, r.frame_id)
    assert str(info.value).startswith("q ")
    with pytest.raises(InvalidInput):
        endpoint_jacobian(r.model, r.data, q, r.frame_id)


def test_results_are_copies():
    r = load()
    p = endpoint_position(r.model, r.data, np.zeros(4), r.frame_id)
    endpoint_position(r.model, r.data, np.ones(4), r.frame_id)
    np.testing.assert_allclose(p, [2.5, 0, 2.0], atol=1e-12)


# --- geometry and inertia as Pinocchio sees them ---------------------------------------------


def _geometry_by_frame(robot, geometry_model):
    out = {}
    for geom in geometry_model.geometryObjects:
        out.setdefault(robot.model.frames[geom.parentFrame].name, []).append(geom)
    return out


def test_geometry_models(case):
    _, robot = case
    visual = _geometry_by_frame(robot, robot.visual_model)
    collision = _geometry_by_frame(robot, robot.collision_model)
    shapes = {frame: sorted(type(g.geometry).__name__ for g in geoms) for frame, geoms in visual.items()}
    assert shapes == {
        "base_link": ["Cylinder"],
        "endpoint": ["Sphere"],
        **{f"link{i}": ["Cylinder", "Sphere"] for i in range(1, 5)},
    }
    assert {frame: [type(g.geometry).__name__ for g in geoms] for frame, geoms in collision.items()} == {
        f"link{i}": ["Cylinder"] for i in range(1, 5)
    }
    link_colours = []
    for frame, geoms in visual.items():
        for geom in geoms:
            assert "package://" not in geom.meshPath
            sphere = type(geom.geometry).__name__ == "Sphere"
            key = "base" if frame == "base_link" else ("joint" if sphere and frame != "endpoint" else frame)
            np.testing.assert_allclose(geom.meshColor, LINK_COLOURS[key], atol=1e-6)
            if frame.startswith("link") and not sphere:
                link_colours.append(tuple(LINK_COLOURS[key]))
    assert len(set(link_colours)) == 4  # a different colour per link


def test_cylinders_span_the_links_and_spheres_sit_on_the_joints(case):
    links, robot = case
    model = robot.model
    data = model.createData()
    for geometry_model in (robot.visual_model, robot.collision_model):
        gdata = pin.GeometryData(geometry_model)
        for q in random_q(20, 14):
            pin.forwardKinematics(model, data, q)
            pin.updateGeometryPlacements(model, data, geometry_model, gdata)
            points = fk_points(q, links)  # base, shoulder, elbow, wrist, endpoint
            for k, geom in enumerate(geometry_model.geometryObjects):
                frame = model.frames[geom.parentFrame].name
                if not frame.startswith("link"):
                    continue
                i = int(frame[4:])
                placement = gdata.oMg[k]
                if type(geom.geometry).__name__ == "Cylinder":
                    start, stop = points[i - 1], points[i]
                    np.testing.assert_allclose(placement.translation, (start + stop) / 2, atol=1e-12)
                    axis = placement.rotation[:, 2]
                    np.testing.assert_allclose(
                        abs(axis @ (stop - start)), np.linalg.norm(stop - start), atol=1e-12
                    )
                    assert 2 * geom.geometry.halfLength == pytest.approx(links.as_tuple()[i - 1], abs=1e-12)
                else:
                    np.testing.assert_allclose(placement.translation, points[i - 1], atol=1e-12)


def test_inertias_are_solid_cylinders(case):
    links, robot = case
    visual = {
        f"{robot.model.frames[g.parentFrame].name}_{type(g.geometry).__name__}": g
        for g in robot.visual_model.geometryObjects
    }
    density = 1000.0  # kg/m^3, the generator's documented density
    for i, length in enumerate(links.as_tuple(), start=1):
        radius = visual[f"link{i}_Cylinder"].geometry.radius
        inertia = robot.model.inertias[i]
        mass = density * math.pi * radius**2 * length
        axial, transverse = mass * radius**2 / 2, mass * (3 * radius**2 + length**2) / 12
        assert inertia.mass == pytest.approx(mass, rel=1e-10)
        axis = 2 if i == 1 else 0  # link1 stands along z, the others lie along x
        lever = np.zeros(3)
        lever[axis] = length / 2
        np.testing.assert_allclose(inertia.lever, lever, atol=1e-12)
        expected = np.full(3, transverse)
        expected[axis] = axial
        np.testing.assert_allclose(inertia.inertia, np.diag(expected), rtol=1e-9, atol=1e-15)
    assert robot.model.inertias[0].mass == 0.0


def test_limits_effort_velocity():
    r = load()
    np.testing.assert_allclose(r.model.lowerPositionLimit, -math.pi)
    np.testing.assert_allclose(r.model.upperPositionLimit, math.pi)
    assert np.all(r.model.effortLimit > 0) and np.all(r.model.velocityLimit > 0)


def test_robot_is_frozen_and_data_is_fresh():
    r, other = load(), load()
    with pytest.raises(AttributeError):
        r.links = PAPER_LINKS
    assert isinstance(r.data, pin.Data) and len(r.data.oMi) == r.model.njoints and len(r.data.oMf) == r.model.nframes
    q = np.array([0.3, -0.2, 0.5, 0.1])
    pin.framesForwardKinematics(r.model, r.data, q)
    pin.framesForwardKinematics(other.model, other.data, np.zeros(4))
    np.testing.assert_allclose(r.data.oMf[r.frame_id].translation, fk_position(q, PAPER_LINKS), atol=1e-12)
    # each thread solves on its own Data, never on robot.data
    import threading
    seen = []
    worker = threading.Thread(target=lambda: seen.append(r.thread_data()))
    worker.start()
    worker.join()
    assert seen[0] is not r.thread_data() and seen[0] is not r.data and r.thread_data() is r.thread_data()


def test_repr_is_one_short_line():
    robot = load()
    text = repr(robot)
    assert "\n" not in text and len(text) < 200
    assert text == (f"Robot(source={str(robot.source)!r}, nq=4, frame='endpoint', "
                    "links=LinkLengths(2.0, 1.0, 1.0, 0.5))")
    assert repr(load(links=[1.5, 1.0, 0.75, 0.25])).startswith("Robot(source='<generated>', nq=4,")
