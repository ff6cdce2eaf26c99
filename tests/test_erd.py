"""erd: example-robot-data's URDFs are found and load with their tool frames."""

import numpy as np
import pinocchio as pin
import pytest

from rrrr_pin.errors import InvalidInput
from rrrr_pin.robot.erd import ARMS, load_arm, robots_dir


def test_robots_dir_holds_the_description_folders():
    folder = robots_dir()
    assert (folder / "ur_description").is_dir() and (folder / "panda_description").is_dir()


@pytest.mark.parametrize("name, nq", [("ur5", 6), ("panda", 9)])
def test_arms_load_with_their_tool_frame(name, nq):
    arm = load_arm(name)
    assert arm.model.nq == nq and arm.path.is_file()
    assert arm.model.frames[arm.frame_id].name == ARMS[name][1]
    pin.framesForwardKinematics(arm.model, arm.data, pin.neutral(arm.model))
    # Independent truth: yourdfpy's own parser and scene graph, at the zero configuration.
    import yourdfpy

    urdf = yourdfpy.URDF.load(str(arm.path), build_scene_graph=True, load_meshes=False)
    expected = urdf.get_transform(frame_to=ARMS[name][1])[:3, 3]
    np.testing.assert_allclose(arm.data.oMf[arm.frame_id].translation, expected, atol=1e-9)


def test_unknown_arm_is_named():
    with pytest.raises(InvalidInput, match="'kuka'"):
        load_arm("kuka")
