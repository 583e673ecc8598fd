"""What a body is doing, read off its joint positions: the facts captions and prompt checks are made of.

Every quantity comes from MuJoCo forward kinematics and collision detection on stored ``qpos`` (no
velocities needed, so the grounding set's fp16 joint positions suffice): torso height and orientation,
which parts touch the floor, where the feet and hands are. A clip's features summarise a window of such
frames: medians of the pose, forward speed from the torso's displacement, turns from the pitch joint.

Per domain, :data:`BODIES` names the body parts and the scales (standing height, walking and running
speed) that turn metres into words.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache

import mujoco
import numpy as np

from ..envs import get_domain, make


@dataclass(frozen=True)
class Body:
    """A domain's parts (MuJoCo body names) and the scales its words are measured against."""

    feet: tuple[str, ...]
    legs: tuple[str, ...]  # shins and thighs: on the floor means kneeling or lying
    trunk: tuple[str, ...]  # torso (and pelvis, head): on the floor means lying or sitting
    stand_height: float  # torso height of the body standing as it was built to
    walk_speed: float  # m/s, the suite's walk task (cheetah: its slow run)
    run_speed: float  # m/s from which a gait counts as running
    planar: bool = True  # moves in the x-z plane with a pitch joint ``rooty``
    hands: tuple[str, ...] = ()
    head: str | None = None
    front_feet: tuple[str, ...] = ()  # cheetah: its front paw; rearing means standing on the others


BODIES: dict[str, Body] = {
    "walker": Body(feet=("right_foot", "left_foot"), legs=("right_leg", "left_leg", "right_thigh", "left_thigh"),
                   trunk=("torso",), stand_height=1.3, walk_speed=1.0, run_speed=3.0),
    "stickman": Body(feet=("right_foot", "left_foot"),
                     legs=("right_shin", "left_shin", "right_thigh", "left_thigh"),
                     trunk=("torso", "pelvis", "head"), stand_height=1.25, walk_speed=1.0, run_speed=3.0,
                     hands=("right_hand", "left_hand"), head="head"),
    "cheetah": Body(feet=("bfoot", "ffoot"), legs=("bshin", "fshin", "bthigh", "fthigh"), trunk=("torso",),
                    stand_height=0.7, walk_speed=2.0, run_speed=5.0, front_feet=("ffoot",)),
    "quadruped": Body(feet=("toe_front_left", "toe_front_right", "toe_back_right", "toe_back_left"),
                      legs=("knee_front_left", "knee_front_right", "knee_back_right", "knee_back_left"),
                      trunk=("torso",), stand_height=0.6, walk_speed=0.5, run_speed=2.0, planar=False),
}

CONTACT_DISTANCE = 0.01  # m: a geom this close to the floor touches it


@dataclass
class Frames:
    """Per-frame facts of a sequence of poses (arrays of length T)."""

    x: np.ndarray  # torso position along the floor (quadruped: along its own heading)
    height: np.ndarray  # torso height / standing height
    up: np.ndarray  # torso's up axis . world up: 1 upright, -1 upside down
    front: np.ndarray  # torso's forward axis . world up: 1 nose (or head, lying) up, -1 down
    pitch: np.ndarray  # rooty (planar domains), radians, unwrapped
    feet_down: np.ndarray  # number of feet on the floor
    legs_down: np.ndarray  # shins or thighs on the floor (bool)
    trunk_down: np.ndarray  # torso, pelvis or head on the floor (bool)
    hands_down: np.ndarray  # number of hands on the floor
    front_feet_down: np.ndarray  # number of front feet on the floor
    airborne: np.ndarray  # nothing on the floor (bool)
    foot_high: np.ndarray  # highest foot above the lowest, / standing height
    feet_apart: np.ndarray  # horizontal spread of the feet / standing height
    hands_up: np.ndarray  # number of hands above the head
    joints: np.ndarray  # [T, joints] actuated joint angles


@lru_cache(maxsize=None)
def _physics(domain: str):
    """A private physics whose collision margin reports near-contacts: the stored fp16 joint positions
    leave a body resting on the floor a few millimetres above or below it."""
    physics = make(domain).physics
    physics.model.geom_margin[:] = 2 * CONTACT_DISTANCE
    return physics


def _ids(model, names: tuple[str, ...]) -> np.ndarray:
    return np.array([model.name2id(n, "body") for n in names], dtype=int)


def frames(domain: str, qpos: np.ndarray) -> Frames:
    """Forward kinematics and floor contacts of every row of ``qpos`` ([T, nq])."""
    body = BODIES[domain]
    physics = _physics(domain)
    model, data = physics.model, physics.data
    qpos = np.asarray(qpos, np.float64)
    if qpos.ndim != 2 or qpos.shape[1] != model.nq:
        raise ValueError(f"{domain}: qpos must have shape [T, {model.nq}], got {qpos.shape}")
    floor = np.flatnonzero(model.geom_bodyid == 0)  # the world's geoms: floor (and quadruped's walls)
    torso = model.name2id("torso", "body")
    feet, legs, trunk = _ids(model, body.feet), _ids(model, body.legs), _ids(model, body.trunk)
    hands, front_feet = _ids(model, body.hands), _ids(model, body.front_feet)
    head = model.name2id(body.head, "body") if body.head else -1
    n_free = 7 if not body.planar else 3
    out = {f.name: np.zeros(len(qpos)) for f in fields(Frames) if f.name != "joints"}
    mj_model, mj_data = model.ptr, data.ptr
    for t, q in enumerate(qpos):
        data.qpos[:] = q
        data.qvel[:] = 0
        mujoco.mj_kinematics(mj_model, mj_data)
        mujoco.mj_collision(mj_model, mj_data)
        con = data.contact
        n = data.ncon
        touching = np.zeros(model.nbody, bool)
        if n:
            g1, g2, dist = con.geom1[:n], con.geom2[:n], con.dist[:n]
            other = np.where(np.isin(g1, floor), g2, np.where(np.isin(g2, floor), g1, -1))
            hit = (other >= 0) & (dist <= CONTACT_DISTANCE)
            touching[model.geom_bodyid[other[hit]]] = True
        xmat = data.xmat[torso].reshape(3, 3)
        pos = data.xpos
        heading = xmat[:2, 0] / max(np.linalg.norm(xmat[:2, 0]), 1e-6)
        out["x"][t] = pos[torso, 0] if body.planar else pos[torso, :2] @ heading
        out["height"][t] = pos[torso, 2] / body.stand_height
        out["up"][t] = xmat[2, 2]
        out["front"][t] = xmat[2, 0]
        out["feet_down"][t] = touching[feet].sum()
        out["legs_down"][t] = touching[legs].any()
        out["trunk_down"][t] = touching[trunk].any()
        out["hands_down"][t] = touching[hands].sum() if len(hands) else 0
        out["front_feet_down"][t] = touching[front_feet].sum() if len(front_feet) else 0
        out["airborne"][t] = not touching.any()
        fz = pos[feet, 2]
        out["foot_high"][t] = (fz.max() - fz.min()) / body.stand_height
        out["feet_apart"][t] = np.ptp(pos[feet, 0]) / body.stand_height
        out["hands_up"][t] = (pos[hands, 2] > pos[head, 2]).sum() if len(hands) and head >= 0 else 0
    if body.planar:
        out["pitch"] = np.unwrap(qpos[:, model.name2id("rooty", "joint")])
    return Frames(**out, joints=qpos[:, n_free:].astype(np.float32))


@dataclass(frozen=True)
class Clip:
    """A window of frames summarised: the numbers a caption or a prompt check is decided on."""

    height: float  # median torso height / standing height
    up: float  # median up-axis alignment
    up_low: float  # its 10th percentile: near -1 when the body was upside down for a while
    up_high: float  # its 90th percentile
    front: float  # median forward-axis alignment
    speed: float  # m/s forward (negative: backwards)
    turns: float  # pitch turns over the window (planar; + is a forward roll for walker-like bodies)
    feet_down: float  # mean feet on the floor
    legs_down: float  # fraction of frames with a shin or thigh on the floor
    trunk_down: float  # fraction with the trunk on the floor
    hands_down: float  # mean hands on the floor
    front_feet_down: float  # mean front feet on the floor
    airborne: float  # fraction with nothing on the floor
    one_foot: float  # fraction standing on one foot with the other raised
    feet_apart: float  # median spread of the feet / standing height
    hands_up: float  # mean hands above the head
    activity: float  # mean joint angular speed, rad/s
    seconds: float

    @classmethod
    def of(cls, f: Frames, dt: float) -> Clip:
        """``dt``: seconds between consecutive frames."""
        seconds = dt * max(len(f.x) - 1, 1)
        activity = float(np.abs(np.diff(f.joints, axis=0)).mean() / dt) if len(f.x) > 1 else 0.0
        one_foot = (f.feet_down == 1) & (f.foot_high > 0.2) & (f.up > 0.6)
        return cls(
            height=float(np.median(f.height)), up=float(np.median(f.up)), up_low=float(np.percentile(f.up, 10)),
            up_high=float(np.percentile(f.up, 90)), front=float(np.median(f.front)),
            speed=float((f.x[-1] - f.x[0]) / seconds), turns=float((f.pitch[-1] - f.pitch[0]) / (2 * np.pi)),
            feet_down=float(f.feet_down.mean()), legs_down=float(f.legs_down.mean()),
            trunk_down=float(f.trunk_down.mean()), hands_down=float(f.hands_down.mean()),
            front_feet_down=float(f.front_feet_down.mean()), airborne=float(f.airborne.mean()),
            one_foot=float(one_foot.mean()), feet_apart=float(np.median(f.feet_apart)),
            hands_up=float(f.hands_up.mean()), activity=activity, seconds=seconds)


def control_dt(domain: str) -> float:
    """Seconds per environment step."""
    d = get_domain(domain)
    return float(d.control_timestep or _physics(domain).timestep())


def clip_of_physics(domain: str, physics: np.ndarray, every: int = 1) -> Clip:
    """The clip features of a rollout's physics states ([T, physics_dim]), every ``every``-th step."""
    nq = _physics(domain).model.nq
    rows = np.asarray(physics)[::every, :nq]
    return Clip.of(frames(domain, rows), control_dt(domain) * every)
