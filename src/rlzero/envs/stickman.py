"""Stickman: a planar humanoid (walker's legs plus a torso, head and two arms), with stand/walk/run.

dm_control has no planar humanoid; GenRL introduced one. This is an independent MJCF
(``assets/stickman.xml``) with walker's conventions, observation layout and reward shapes, so the
walker machinery (relabelling from physics states, 64x64 side-camera frames) carries over unchanged.
"""

from __future__ import annotations

import collections
import pathlib

import numpy as np
from dm_control import mujoco
from dm_control.suite import base, common
from dm_control.suite.utils import randomizers
from dm_control.utils import rewards

from .base import Domain, DomainSpec

SPEC = DomainSpec("stickman", 44, 10, ("stand", "walk", "run"))

_XML_PATH = pathlib.Path(__file__).parent / "assets" / "stickman.xml"

# The torso centre stands at 1.25 m with straight legs; like walker (1.2 of 1.3 m), full stand reward
# starts a little below that, and kneeling upright (~0.8 m) already earns a partial one.
_STAND_HEIGHT = 1.15
_WALK_SPEED = 1.0
_RUN_SPEED = 8.0


class Physics(mujoco.Physics):
    """Stickman physics with walker's accessors."""

    def torso_upright(self) -> float:
        """Projection of the torso's z axis on the world's z axis (1 upright, -1 upside down)."""
        return float(self.named.data.xmat["torso", "zz"])

    def torso_height(self) -> float:
        return float(self.named.data.xpos["torso", "z"])

    def horizontal_velocity(self) -> float:
        """Forward velocity of the centre of mass (not of the torso, so flailing arms do not pay)."""
        return float(self.named.data.sensordata["torso_subtreelinvel"][0])

    def orientations(self) -> np.ndarray:
        """Planar orientations (xx, xz of the rotation matrix) of all bodies but the world."""
        return self.named.data.xmat[1:, ["xx", "xz"]].ravel()


class PlanarStickman(base.Task):
    """Stand (``move_speed == 0``) or move forwards at ``move_speed``; walker's reward, stickman's height.

    The reward reads only positions and velocities (no control cost), so it can be recomputed from
    stored physics states, which hold no actuator commands.
    """

    def __init__(self, move_speed: float, random=None) -> None:
        self._move_speed = move_speed
        super().__init__(random=random)

    def initialize_episode(self, physics: Physics) -> None:
        """Random joint angles and root pitch, redrawn until nothing touches the floor, then a fall.

        Walker starts this way too; the redraw (as in dm_control's humanoid) avoids starting inside the
        floor, since the stickman upside down reaches further than its start height.
        """
        penetrating = True
        while penetrating:
            randomizers.randomize_limited_and_rotational_joints(physics, self.random)
            physics.after_reset()
            penetrating = physics.data.ncon > 0
        super().initialize_episode(physics)

    def get_observation(self, physics: Physics) -> collections.OrderedDict:
        """Body orientations (30), torso height (1) and generalised velocities (13): 44 numbers."""
        obs = collections.OrderedDict()
        obs["orientations"] = physics.orientations()
        obs["height"] = physics.torso_height()
        obs["velocity"] = physics.velocity()
        return obs

    def get_reward(self, physics: Physics) -> float:
        standing = rewards.tolerance(
            physics.torso_height(), bounds=(_STAND_HEIGHT, float("inf")), margin=_STAND_HEIGHT / 2
        )
        upright = (1 + physics.torso_upright()) / 2
        stand_reward = (3 * standing + upright) / 4
        if self._move_speed == 0:
            return float(stand_reward)
        move_reward = rewards.tolerance(
            physics.horizontal_velocity(),
            bounds=(self._move_speed, float("inf")),
            margin=self._move_speed / 2,
            value_at_margin=0.5,
            sigmoid="linear",
        )
        return float(stand_reward * (5 * move_reward + 1) / 6)


def stickman_physics() -> Physics:
    return Physics.from_xml_string(_XML_PATH.read_text(), common.ASSETS)


def stickman_tasks(random=None) -> dict[str, PlanarStickman]:
    return {
        "stand": PlanarStickman(move_speed=0.0, random=random),
        "walk": PlanarStickman(move_speed=_WALK_SPEED, random=random),
        "run": PlanarStickman(move_speed=_RUN_SPEED, random=random),
    }


STICKMAN_DOMAIN = Domain(SPEC, stickman_physics, stickman_tasks, time_limit=25, control_timestep=0.025)
