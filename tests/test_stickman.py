"""Stickman: interface sizes, reward relabelling, and that the body can hold and reach human poses.

Poses are held by a joint PD controller that writes actuator commands at every physics step (400 Hz):
at the 40 Hz control rate the light feet make a stiff joint PD unstable, which says nothing about the
body itself (agents learn to balance at 40 Hz, as in walker).
"""

from __future__ import annotations

import numpy as np
import pytest

from rlzero.envs import make
from rlzero.envs.stickman import SPEC, stickman_tasks

# Joint targets in degrees, actuator order: shoulder, elbow (right, left), hip, knee, ankle (right, left).
STAND = np.array([0, 10, 0, 10, 0, 0, 0, 0, 0, 0.0])
KNEEL = np.array([0, 20, 0, 20, 15, -120, -10, 15, -120, -10.0])  # both knees and toes on the floor
LUNGE = np.array([30, 20, -30, 20, 75, -85, 10, -35, -15, 25.0])  # right knee forward, left leg back
SQUAT = np.array([40, 20, 40, 20, 90, -90, 30, 90, -90, 30.0])
# Root pitch (degrees, positive leans forwards) that keeps each pose's feet or shins on the floor.
PITCH = {"stand": 0.0, "kneel": 0.0, "lunge": 5.0, "squat": 30.0, "supine": -90.0}

KP = 3 * np.array([2, 1, 2, 1, 3, 3, 12, 3, 3, 12.0])
KD = 1.5 * np.array([0.1, 0.02, 0.1, 0.02, 0.2, 0.1, 0.3, 0.2, 0.1, 0.3])


@pytest.fixture()
def env():
    env = make("stickman", seed=0)
    env.reset()
    return env


def _lowest_point(physics) -> float:
    """Lowest z of any body geom (capsules and spheres)."""
    model, data = physics.model, physics.data
    lows = []
    for g in range(1, model.ngeom):
        half = model.geom_size[g, 1] if model.geom_type[g] == 3 else 0.0  # 3: capsule
        tilt = abs(data.geom_xmat[g].reshape(3, 3)[2, 2])
        lows.append(data.geom_xpos[g, 2] - tilt * half - model.geom_size[g, 0])
    return min(lows)


def _place(physics, joints_deg: np.ndarray, pitch_deg: float) -> None:
    """Pose the body at rest, lowered until its lowest point just touches the floor."""
    with physics.reset_context():
        physics.data.qpos[2] = np.deg2rad(pitch_deg)
        physics.data.qpos[3:] = np.deg2rad(joints_deg)
        physics.forward()
        physics.data.qpos[0] -= _lowest_point(physics) - 0.002


def _pd_hold(physics, target_deg: np.ndarray, control_steps: int, start_deg: np.ndarray | None = None):
    """PD towards ``target_deg`` (ramped linearly from ``start_deg`` if given); yields after each 25 ms."""
    start = target_deg if start_deg is None else start_deg
    for step in range(control_steps):
        goal = np.deg2rad(start + (target_deg - start) * min(1.0, (step + 1) / control_steps))
        for _ in range(10):
            q, qd = physics.data.qpos[3:], physics.data.qvel[3:]
            physics.set_control(np.clip(KP * (goal - q) - KD * qd, -1, 1))
            physics.step()
        yield step


def test_sizes_rewards_and_relabelling(env):
    assert env.reset().shape == (SPEC.state_dim,) == (44,)
    assert env.action_low.shape == env.action_high.shape == (SPEC.action_dim,) == (10,)
    assert env.physics.model.nv == 13 and env.physics.model.nbody == 16
    rng = np.random.default_rng(0)
    states, online = [], []
    for _ in range(100):
        step = env.step(rng.uniform(-1, 1, 10))
        assert step.state.shape == (44,) and np.isfinite(step.state).all()
        states.append(env.physics_state())
        online.append(step.reward)
    states = np.array(states)
    np.testing.assert_allclose(env.reward("stand", states), online, rtol=1e-5, atol=1e-6)
    for task in SPEC.tasks:
        r = env.reward(task, states)
        assert ((r >= 0) & (r <= 1)).all()


def test_reset_starts_clear_of_the_floor(env):
    for _ in range(5):
        env.reset()
        assert env.physics.data.ncon == 0


def test_standing_is_held_and_rewarded(env):
    physics, task = env.physics, stickman_tasks()["stand"]
    _place(physics, STAND, PITCH["stand"])
    for _ in _pd_hold(physics, STAND, 200):
        assert task.get_reward(physics) > 0.8
    assert physics.torso_upright() > 0.99


def test_zero_action_falls(env):
    _place(env.physics, STAND, PITCH["stand"])
    start = env.physics.torso_height()
    for _ in range(120):
        env.step(np.zeros(10))
    assert env.physics.torso_height() < start - 0.6


@pytest.mark.parametrize("name, pose", [("kneel", KNEEL), ("lunge", LUNGE)])
def test_kneel_and_lunge_are_reachable_and_held(env, name, pose):
    physics = env.physics
    lo, hi = np.rad2deg(physics.model.jnt_range[3:]).T
    assert ((pose >= lo) & (pose <= hi)).all()
    _place(physics, pose, PITCH[name])
    start = physics.torso_height()
    for _ in _pd_hold(physics, pose, 200):
        assert physics.torso_upright() > 0.95
    assert physics.torso_height() > start - 0.1
    assert np.abs(np.rad2deg(physics.data.qpos[3:]) - pose).max() < 10


def test_lying_flat_is_stable(env):
    _place(env.physics, np.zeros(10), PITCH["supine"])
    for _ in range(100):
        step = env.step(np.zeros(10))
    assert env.physics.torso_height() < 0.15
    assert np.abs(env.physics.data.qvel[:3]).max() < 0.05
    assert step.reward < 0.2


def test_rises_from_squat_to_standing(env):
    physics, task = env.physics, stickman_tasks()["stand"]
    _place(physics, SQUAT, PITCH["squat"])
    for _ in _pd_hold(physics, SQUAT, 20):
        pass
    assert physics.torso_height() < 0.95
    for _ in _pd_hold(physics, STAND, 160, start_deg=SQUAT):
        pass
    for _ in _pd_hold(physics, STAND, 80):
        pass
    assert task.get_reward(physics) > 0.95


def test_render_shows_the_body(env):
    _place(env.physics, STAND, PITCH["stand"])
    frame = env.render()
    assert frame.shape == (64, 64, 3) and frame.dtype == np.uint8
    assert frame.std() > 5
    model = env.physics.model
    body_materials = [model.name2id(m, "material") for m in ("self", "effector")]
    model.mat_rgba[body_materials, 3] = 0
    background = env.render()
    model.mat_rgba[body_materials, 3] = 1
    body_pixels = (np.abs(frame.astype(int) - background.astype(int)).sum(-1) > 60).sum()
    assert body_pixels > 60
