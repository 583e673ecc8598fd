"""Walker, cheetah and quadruped from dm_control, with the extra tasks ExoRL/URLB evaluate on.

dm_control lacks walker flip, cheetah's backward and walking variants, and quadruped stand and jump; they
are defined here as URLB defines them (same constants), on top of the suite's own physics classes.
"""

from __future__ import annotations

import logging

from dm_control.rl import control
from dm_control.suite import cheetah, common, quadruped, walker
from dm_control.utils import rewards

from .base import Domain, DomainSpec

WALKER = DomainSpec("walker", 24, 6, ("stand", "walk", "run", "flip"))
CHEETAH = DomainSpec("cheetah", 17, 6, ("run", "run_backward", "walk", "walk_backward"))
QUADRUPED = DomainSpec("quadruped", 78, 12, ("stand", "walk", "run", "jump"), camera_id=2)



def _not_settotalmass(record: logging.LogRecord) -> bool:
    """MuJoCo 4 warns, every time cheetah.xml is compiled, that its ``settotalmass`` attribute is
    deprecated: dm_control's file, not ours, and nothing a user can act on. Other warnings pass."""
    return "settotalmass" not in record.getMessage()


logging.getLogger("absl").addFilter(_not_settotalmass)

_WALKER_SPIN_SPEED = 5.0
_CHEETAH_WALK_SPEED = 2.0
_QUADRUPED_JUMP_HEIGHT = 1.0


class WalkerFlip(walker.PlanarWalker):
    """Reward for spinning forwards: the torso's angular momentum about the y axis."""

    def __init__(self, random=None) -> None:
        super().__init__(move_speed=0.0, random=random)

    def get_reward(self, physics) -> float:
        spin = physics.named.data.subtree_angmom["torso"][1]
        return float(
            rewards.tolerance(
                spin,
                bounds=(_WALKER_SPIN_SPEED, float("inf")),
                margin=_WALKER_SPIN_SPEED,
                value_at_margin=0,
                sigmoid="linear",
            )
        )


class CheetahMove(cheetah.Cheetah):
    """Cheetah rewarded for speed ``speed`` in direction ``direction`` (+1 forwards, -1 backwards)."""

    def __init__(self, speed: float, direction: int, random=None) -> None:
        super().__init__(random=random)
        self._speed = speed
        self._direction = direction

    def get_reward(self, physics) -> float:
        return float(
            rewards.tolerance(
                self._direction * physics.speed(),
                bounds=(self._speed, float("inf")),
                margin=self._speed,
                value_at_margin=0,
                sigmoid="linear",
            )
        )


class QuadrupedStand(quadruped.Move):
    """Stay upright (URLB's stand: the upright term alone)."""

    def __init__(self, random=None) -> None:
        super().__init__(desired_speed=0.0, random=random)

    def get_reward(self, physics) -> float:
        return float(quadruped._upright_reward(physics))


class QuadrupedJump(quadruped.Move):
    """Raise the centre of mass to one metre while upright."""

    def __init__(self, random=None) -> None:
        super().__init__(desired_speed=0.0, random=random)

    def get_reward(self, physics) -> float:
        height = physics.named.data.subtree_com["torso"][2]
        up = rewards.tolerance(
            height,
            bounds=(_QUADRUPED_JUMP_HEIGHT, float("inf")),
            margin=_QUADRUPED_JUMP_HEIGHT,
            value_at_margin=0.5,
            sigmoid="linear",
        )
        return float(quadruped._upright_reward(physics) * up)


def walker_tasks(random=None) -> dict[str, control.Task]:
    return {
        "stand": walker.PlanarWalker(move_speed=0.0, random=random),
        "walk": walker.PlanarWalker(move_speed=walker._WALK_SPEED, random=random),
        "run": walker.PlanarWalker(move_speed=walker._RUN_SPEED, random=random),
        "flip": WalkerFlip(random=random),
    }


def cheetah_tasks(random=None) -> dict[str, control.Task]:
    return {
        "run": CheetahMove(cheetah._RUN_SPEED, +1, random=random),
        "run_backward": CheetahMove(cheetah._RUN_SPEED, -1, random=random),
        "walk": CheetahMove(_CHEETAH_WALK_SPEED, +1, random=random),
        "walk_backward": CheetahMove(_CHEETAH_WALK_SPEED, -1, random=random),
    }


def quadruped_tasks(random=None) -> dict[str, control.Task]:
    return {
        "stand": QuadrupedStand(random=random),
        "walk": quadruped.Move(desired_speed=quadruped._WALK_SPEED, random=random),
        "run": quadruped.Move(desired_speed=quadruped._RUN_SPEED, random=random),
        "jump": QuadrupedJump(random=random),
    }


def walker_physics():
    return walker.Physics.from_xml_string(*walker.get_model_and_assets())


def cheetah_physics():
    return cheetah.Physics.from_xml_string(*cheetah.get_model_and_assets())


def quadruped_physics():
    xml = quadruped.make_model(floor_size=quadruped._DEFAULT_TIME_LIMIT * quadruped._WALK_SPEED)
    return quadruped.Physics.from_xml_string(xml, common.ASSETS)


WALKER_DOMAIN = Domain(WALKER, walker_physics, walker_tasks, walker._DEFAULT_TIME_LIMIT, walker._CONTROL_TIMESTEP)
CHEETAH_DOMAIN = Domain(CHEETAH, cheetah_physics, cheetah_tasks, cheetah._DEFAULT_TIME_LIMIT, None)
QUADRUPED_DOMAIN = Domain(
    QUADRUPED, quadruped_physics, quadruped_tasks, quadruped._DEFAULT_TIME_LIMIT, quadruped._CONTROL_TIMESTEP
)
