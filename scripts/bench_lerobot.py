#!/usr/bin/env python3
"""rrrr-pin's RobotKinematics beside lerobot's placo one: time per inverse_kinematics call and the error after it.

On the SO-101-like URDF: random in-limit configurations give the targets (FK, position and rotation);
the current joints are those perturbed (``--spread`` deg); each solver gets one call per target, with
lerobot's default weights (position 1, orientation 0.01). The position error is measured by Pinocchio
on the file itself. placo 0.10.2 needs pin==3.8.0, which conflicts with this project's pin>=4: its
side runs in its own virtual environment (``--placo-venv``, made here with ``python3 -m venv`` and
``pip install placo==0.10.2`` when missing) as a separate process, used as lerobot uses it (on a copy
of the file without its visual and collision elements: placo loads meshes, and none are shipped); where
that cannot be made (no network, an install failure) the script says so and prints rrrr-pin's side.

lerobot's call sets the joints and solves without ``update_kinematics`` in between (placo then
linearises about the previous call's frames); the row "placo + update_kinematics first" adds it.

Usage: ``python scripts/bench_lerobot.py [--targets 500] [--spread 5] [--placo-venv /tmp/placo-venv]``.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

from rrrr_pin.integrations.lerobot import RobotKinematics  # noqa: E402

URDF = Path(__file__).resolve().parents[1] / "robots/so101_like_description/urdf/so101_like.urdf"
FRAME = "gripper_frame_link"
NAMES = ["shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll", "gripper_joint"]

PLACO_SIDE = r'''
import json, sys, time
import numpy as np
import placo
case = json.load(sys.stdin)
robot = placo.RobotWrapper(case["urdf"])
solver = placo.KinematicsSolver(robot)
solver.mask_fbase(True)
frame_task = solver.add_frame_task(case["frame"], np.eye(4))
frame_task.configure(case["frame"], "soft", 1.0, 0.01)
names = case["names"]
out, times = [], []
for current, pose in zip(case["current"], case["poses"]):
    t0 = time.perf_counter()
    rad = np.deg2rad(np.asarray(current[:len(names)], dtype=float))
    for name, value in zip(names, rad):
        robot.set_joint(name, float(value))
    if case["refresh"]:
        robot.update_kinematics()
    frame_task.T_world_frame = np.asarray(pose)
    solver.solve(True)
    robot.update_kinematics()
    deg = np.rad2deg([robot.get_joint(name) for name in names])
    times.append(time.perf_counter() - t0)
    out.append(deg.tolist())
print(json.dumps({"q": out, "times": times}))
'''


def _placo(venv: Path, current, poses, refresh: bool) -> dict | str:
    """placo's answers and times, run in ``venv`` (made when missing), or why it could not run."""
    python = venv / "bin" / "python"
    if not python.exists() or subprocess.run([str(python), "-c", "import placo"], capture_output=True).returncode:
        print(f"placo: making {venv} (python3 -m venv {venv} && {venv}/bin/pip install placo==0.10.2) ...")
        pip = [str(venv / "bin" / "pip"), "install", "-q", "placo==0.10.2"]
        for cmd in (["python3", "-m", "venv", str(venv)], pip):
            try:
                done = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
            except (OSError, subprocess.TimeoutExpired) as exc:
                return f"could not run {' '.join(cmd)}: {exc}"
            if done.returncode:
                return f"{' '.join(cmd)} failed (no network?): {(done.stderr or done.stdout).strip().splitlines()[-1:]}"
    bare = Path(tempfile.mkdtemp(prefix="bench-lerobot-")) / URDF.name  # placo loads meshes; the file ships none
    bare.write_text(re.sub(r"<visual>.*?</visual>|<collision>.*?</collision>", "", URDF.read_text(), flags=re.S))
    case = {"urdf": str(bare), "frame": FRAME, "names": NAMES, "current": current, "poses": poses,
            "refresh": refresh}
    done = subprocess.run([str(python), "-c", PLACO_SIDE], input=json.dumps(case), capture_output=True, text=True,
                          timeout=900)
    shutil.rmtree(bare.parent, ignore_errors=True)
    if done.returncode:
        return f"placo's side failed: {done.stderr.strip().splitlines()[-1:]}"
    return json.loads(done.stdout.splitlines()[-1])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=500)
    parser.add_argument("--spread", type=float, default=5.0, help="perturbation of the current joints [deg]")
    parser.add_argument("--placo-venv", type=Path, default=Path("/tmp/placo-venv"))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    frame = model.getFrameId(FRAME)
    idx = [model.joints[model.getJointId(n)].idx_q for n in NAMES]
    lo, hi = model.lowerPositionLimit[idx], model.upperPositionLimit[idx]

    def fk(deg):
        q = pin.neutral(model)
        q[idx] = np.radians(deg)
        pin.framesForwardKinematics(model, data, q)
        return data.oMf[frame].copy()

    rng = np.random.default_rng(args.seed)
    goals = np.degrees(rng.uniform(lo, hi, (args.targets, len(NAMES))))
    current = goals + np.r_[rng.normal(0.0, args.spread, (args.targets, 5)).T, np.zeros((1, args.targets))].T
    poses = [fk(g).homogeneous for g in goals]
    t0 = time.perf_counter()
    kin = RobotKinematics(str(URDF), FRAME, NAMES)
    print(f"rrrr-pin: constructor {time.perf_counter() - t0:.2f} s (compiled kernel: {kin.compiled})")
    kin.inverse_kinematics(current[0], poses[0])  # the first call outside the timing (lerobot's too: placo's below)
    rows = {}
    times, answers = [], []
    for cur, pose in zip(current, poses, strict=True):
        t = time.perf_counter()
        answers.append(kin.inverse_kinematics(cur, pose))
        times.append(time.perf_counter() - t)
    rows["rrrr-pin (closed form)"] = (times, answers)
    for refresh, name in ((False, "placo 0.10.2 (lerobot's use)"), (True, "placo + update_kinematics first")):
        placo = _placo(args.placo_venv, current.tolist(), [p.tolist() for p in poses], refresh)
        if isinstance(placo, str):
            print(f"placo: not run: {placo}")
            break
        rows[name] = (placo["times"], placo["q"])
    print(f"\n{args.targets} random in-limit targets (position + rotation), current joints perturbed by "
          f"N(0, {args.spread} deg); one inverse_kinematics call each, orientation_weight 0.01")
    print(f"{'solver':32s} {'median [us]':>12s} {'p90 [us]':>10s} {'median err [m]':>15s} {'p90 err [m]':>12s} "
          f"{'<=1e-9 m':>9s} {'<=1 mm':>8s} {'in limits':>10s}")
    for name, (times, answers) in rows.items():
        answers = np.asarray(answers)
        err = np.array([np.linalg.norm(fk(a).translation - p[:3, 3]) for a, p in zip(answers, poses, strict=True)])
        rad = np.radians(answers[:, :5])
        inside = np.all((rad >= lo[:5] - 1e-9) & (rad <= hi[:5] + 1e-9), axis=1)
        us = np.asarray(times) * 1e6
        print(f"{name:32s} {np.median(us):12.1f} {np.percentile(us, 90):10.1f} {np.median(err):15.2e} "
              f"{np.percentile(err, 90):12.2e} {np.mean(err <= 1e-9):9.1%} {np.mean(err <= 1e-3):8.1%} "
              f"{np.mean(inside):10.1%}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
