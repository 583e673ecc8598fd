"""One interface over every domain: proprioceptive states in, 64x64 frames out, rewards from physics.

Each domain is a dm_control ``control.Environment`` (the suite's walker, cheetah and quadruped, or our own
stickman) plus a table of task objects whose ``get_reward(physics)`` reads only the physics. That last
property is what makes relabelling possible: set a stored physics state, ask any task for its reward.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

FRAME_SIZE = 64


@dataclass(frozen=True)
class DomainSpec:
    """Static facts about a domain, known without building its physics."""

    name: str
    state_dim: int
    action_dim: int
    tasks: tuple[str, ...]
    camera_id: int = 0
    episode_length: int = 1000


@dataclass(frozen=True)
class Step:
    state: np.ndarray
    reward: float
    done: bool


def flatten_observation(obs: Mapping[str, np.ndarray]) -> np.ndarray:
    """Concatenate a dm_control observation dict in its own (ordered) key order."""
    return np.concatenate([np.asarray(v, dtype=np.float32).ravel() for v in obs.values()])


def configure_fast_rendering(physics) -> None:
    """Shadows and multisampling off: 4x faster offscreen rendering at 64x64 (~125 vs ~30 frames/s, walker).

    Every frame rlzero stores or compares is rendered with these settings, so datasets, held-out rollouts
    and demo clips stay comparable.
    """
    physics.model.vis.quality.shadowsize = 0
    physics.model.vis.quality.offsamples = 0
    physics.model.light_castshadow[:] = 0


class Env:
    """A domain with an online task, reset/step on states, rendering and physics get/set.

    ``task`` picks the reward returned by :meth:`step`; :meth:`reward` evaluates any task of the domain on
    stored physics states.
    """

    def __init__(
        self,
        spec: DomainSpec,
        environment,
        reward_tasks: Mapping[str, object],
        task: str,
        fast_rendering: bool = True,
    ) -> None:
        self.spec = spec
        self.task = task
        self._env = environment
        self._reward_tasks = dict(reward_tasks)
        self._steps = 0
        self._cameras: dict[int, object] = {}
        bounds = environment.action_spec()  # fixed for a model; dm_control rebuilds the spec at every call
        self._action_low = bounds.minimum.astype(np.float32)
        self._action_high = bounds.maximum.astype(np.float32)
        if fast_rendering:
            configure_fast_rendering(self.physics)

    @property
    def physics(self):
        return self._env.physics

    @property
    def action_low(self) -> np.ndarray:
        return self._action_low.copy()

    @property
    def action_high(self) -> np.ndarray:
        return self._action_high.copy()

    def reset(self) -> np.ndarray:
        """Start an episode. Seeding happens once, at construction (``make(..., seed=)``)."""
        self._steps = 0
        return flatten_observation(self._env.reset().observation)

    def step(self, action: np.ndarray) -> Step:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != (self.spec.action_dim,):
            raise ValueError(
                f"{self.spec.name}: action must have shape ({self.spec.action_dim},), got {action.shape}"
            )
        ts = self._env.step(np.clip(action, self._action_low, self._action_high))
        self._steps += 1
        done = ts.last() or self._steps >= self.spec.episode_length
        return Step(flatten_observation(ts.observation), float(ts.reward or 0.0), bool(done))

    def observe(self) -> np.ndarray:
        """The proprioceptive state of the current physics (after :meth:`set_physics_state`, too)."""
        return flatten_observation(self._env.task.get_observation(self.physics))

    def observation_entries(self) -> dict[str, slice]:
        """Where each named entry of the observation (``velocity``, ``height``, ...) sits in the flat state."""
        entries, start = {}, 0
        for name, value in self._env.task.get_observation(self.physics).items():
            entries[name] = slice(start, start + int(np.size(value)))
            start += int(np.size(value))
        return entries

    def render(self, size: int = FRAME_SIZE) -> np.ndarray:
        """A (size, size, 3) frame from the domain's camera. One camera per size is kept, because
        ``physics.render`` allocates a new MuJoCo scene at every call; kept cameras render fast 64 px frames
        1.3-1.8x as fast, bit for bit the same (``benchmarks/results/render_speed.md``)."""
        camera = self._cameras.get(size)
        if camera is None:
            from dm_control.mujoco import Camera

            camera = self._cameras[size] = Camera(self.physics, size, size, self.spec.camera_id)
        return camera.render().copy()  # the camera returns a view of its own buffer, overwritten by the next frame

    def physics_state(self) -> np.ndarray:
        return np.asarray(self.physics.get_state(), dtype=np.float64).copy()

    def set_physics_state(self, state: np.ndarray) -> None:
        state = np.asarray(state, dtype=np.float64)
        expected = self.physics.get_state().shape
        if state.shape != expected:
            raise ValueError(f"{self.spec.name}: physics state must have shape {expected}, got {state.shape}")
        with self.physics.reset_context():
            self.physics.set_state(state)

    def map_physics(self, physics_states: np.ndarray, fn: Callable[[], object]) -> list:
        """``fn()`` evaluated at each stored physics state in turn; the current state is restored after."""
        saved = self.physics_state()
        try:
            out = []
            for ps in np.asarray(physics_states, dtype=np.float64):
                self.set_physics_state(ps)
                out.append(fn())
            return out
        finally:
            self.set_physics_state(saved)

    def reward(self, task: str, physics_states: np.ndarray) -> np.ndarray:
        """Rewards of ``task`` on stored physics states (relabelling)."""
        if task not in self._reward_tasks:
            raise ValueError(f"unknown task {task!r} for {self.spec.name}; known: {', '.join(self.spec.tasks)}")
        scorer = self._reward_tasks[task]
        return np.asarray(self.map_physics(physics_states, lambda: scorer.get_reward(self.physics)), np.float32)

    def observe_physics(self, physics_states: np.ndarray) -> np.ndarray:
        """Proprioceptive states for stored physics states."""
        states = self.map_physics(physics_states, self.observe)
        return np.asarray(states, np.float32).reshape(len(states), self.spec.state_dim)


@dataclass(frozen=True)
class Domain:
    """How to build a domain: its physics, its tasks, and the control loop's timing."""

    spec: DomainSpec
    make_physics: Callable[[], object]
    make_tasks: Callable[..., Mapping[str, object]]
    time_limit: float
    control_timestep: float | None
    _compiled: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def physics(self):
        """A fresh physics of this domain. MuJoCo compiles the XML once per process (80-110 ms) and each env
        gets its own copy of the compiled model (9-11 ms; ``benchmarks/results/env_build.md``): a rollout of 64
        episodes had spent 5-7 s compiling. The copy is what the XML gives, so episodes are the same bit for bit."""
        if "physics" not in self._compiled:
            self._compiled["physics"] = self.make_physics()
        prototype = self._compiled["physics"]
        return type(prototype).from_model(prototype.model.copy())

    def make(self, task: str | None = None, seed: int | None = None, fast_rendering: bool = True) -> Env:
        """``fast_rendering=False`` keeps dm_control's default quality (shadows, multisampling): what a
        user rendering a clip with dm_control gets, and what the learned state encoder trains against."""
        from dm_control.rl import control

        task = task or self.spec.tasks[0]
        if task not in self.spec.tasks:
            raise ValueError(f"unknown task {task!r} for {self.spec.name}; known: {', '.join(self.spec.tasks)}")
        rng = np.random.RandomState(seed)
        online = self.make_tasks(random=rng)[task]
        kwargs = {} if self.control_timestep is None else {"control_timestep": self.control_timestep}
        environment = control.Environment(self.physics(), online, time_limit=self.time_limit, **kwargs)
        return Env(self.spec, environment, self.make_tasks(random=None), task, fast_rendering)
