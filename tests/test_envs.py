import numpy as np
import pytest

from rlzero.envs import DOMAINS, get_domain, make

DIMS = {"walker": (24, 6), "cheetah": (17, 6), "quadruped": (78, 12), "stickman": (44, 10)}
KINEMATIC_PREFIX = {"quadruped": 48}


@pytest.mark.parametrize("domain", DOMAINS)
def test_dimensions_and_frame(domain):
    env = make(domain, seed=0)
    state = env.reset()
    assert (state.shape[0], env.spec.action_dim) == DIMS[domain]
    assert (env.spec.state_dim, env.spec.action_dim) == DIMS[domain]
    step = env.step(np.zeros(env.spec.action_dim))
    assert step.state.shape == state.shape and step.state.dtype == np.float32
    frame = env.render()
    assert frame.shape == (64, 64, 3) and frame.dtype == np.uint8
    assert frame.std() > 5, "frame is blank"


@pytest.mark.parametrize("domain", DOMAINS)
def test_observation_entries_tile_the_state_and_name_its_velocities(domain):
    env = make(domain, seed=0)
    entries = env.observation_entries()
    spans = sorted((s.start, s.stop) for s in entries.values())
    assert spans[0][0] == 0 and spans[-1][1] == env.spec.state_dim
    assert all(a[1] == b[0] for a, b in zip(spans, spans[1:])), "entries must tile the flat state"
    velocity = [name for name in entries if "velocity" in name]
    assert velocity == (["torso_velocity"] if domain == "quadruped" else ["velocity"])
    if domain == "quadruped":  # the torso's own velocimeter, after the 44 egocentric joint numbers
        assert entries["torso_velocity"] == slice(44, 47)
    else:  # the joint velocities themselves
        state = env.reset()
        np.testing.assert_array_equal(state[entries["velocity"]], env.physics.data.qvel.astype(np.float32))


@pytest.mark.parametrize("domain", DOMAINS)
def test_frames_from_the_kept_cameras_equal_dm_controls_own_render(domain):
    env = make(domain, seed=0)
    env.reset()
    frames = {64: [], 96: []}
    for _ in range(3):  # consecutive frames: a returned frame must not change when the next is rendered
        env.step(np.full(env.spec.action_dim, 0.8))
        for size in frames:
            frames[size].append(env.render(size))
            own = env.physics.render(size, size, camera_id=env.spec.camera_id)
            np.testing.assert_array_equal(frames[size][-1], own)
    for size, kept in frames.items():
        assert kept[-1].shape == (size, size, 3) and not np.array_equal(kept[0], kept[-1])


@pytest.mark.parametrize("domain", DOMAINS)
def test_seeded_determinism(domain):
    actions = np.random.default_rng(1).uniform(-1, 1, (50, DIMS[domain][1]))
    runs = []
    for _ in range(2):
        env = make(domain, seed=7)
        states = [env.reset()] + [env.step(a).state for a in actions]
        runs.append(np.stack(states))
    np.testing.assert_array_equal(runs[0], runs[1])
    other = make(domain, seed=8).reset()
    assert not np.array_equal(other, runs[0][0]), "different seeds gave the same initial state"


@pytest.mark.parametrize("domain", DOMAINS)
def test_an_env_on_a_copied_compiled_model_runs_as_one_compiled_from_xml(domain):
    """Envs share one compilation of the XML (each gets a copy of the model): nothing may change for that."""
    from dm_control.rl import control

    d = get_domain(domain)
    make(domain, seed=0)  # the compiled prototype exists and has been used once
    kwargs = {} if d.control_timestep is None else {"control_timestep": d.control_timestep}
    fresh = control.Environment(d.make_physics(), d.make_tasks(random=np.random.RandomState(3))[d.spec.tasks[-1]],
                                time_limit=d.time_limit, **kwargs)
    copied = make(domain, task=d.spec.tasks[-1], seed=3, fast_rendering=False)
    actions = np.random.default_rng(2).uniform(-1, 1, (40, DIMS[domain][1]))
    ours = [copied.reset()] + [copied.step(a).state for a in actions]
    ts = fresh.reset()
    theirs = [ts.observation] + [fresh.step(a).observation for a in actions]
    np.testing.assert_array_equal(np.stack(ours), np.stack([np.concatenate([np.ravel(v) for v in o.values()])
                                                            for o in theirs]).astype(np.float32))
    assert d.physics().model.ptr is not d.physics().model.ptr, "envs must not share one model"


@pytest.mark.parametrize("domain", DOMAINS)
def test_physics_set_get_gives_identical_frame_and_state(domain):
    env = make(domain, seed=0)
    env.reset()
    for a in np.random.default_rng(0).uniform(-1, 1, (30, DIMS[domain][1])):
        env.step(a)
    saved, frame, state = env.physics_state(), env.render(), env.observe()
    other = make(domain, seed=123)
    other.reset()
    other.set_physics_state(saved)
    np.testing.assert_array_equal(other.physics_state(), saved)
    np.testing.assert_array_equal(other.render(), frame)
    # The observation is a function of the physics state, except quadruped's imu and force-torque sensors
    # (entries 48 on), which depend on accelerations from the previous step.
    kinematic = KINEMATIC_PREFIX.get(domain, DIMS[domain][0])
    np.testing.assert_allclose(other.observe()[:kinematic], state[:kinematic], atol=1e-5)


@pytest.mark.parametrize("domain", DOMAINS)
def test_relabelled_rewards_equal_online_rewards(domain):
    for task in get_domain(domain).spec.tasks:
        env = make(domain, task=task, seed=3)
        env.reset()
        physics, online = [], []
        for a in np.random.default_rng(2).uniform(-1, 1, (40, DIMS[domain][1])):
            r = env.step(a).reward
            physics.append(env.physics_state())
            online.append(r)
        relabelled = make(domain, seed=99).reward(task, np.stack(physics))
        np.testing.assert_allclose(relabelled, online, atol=1e-6, err_msg=f"{domain}/{task}")
        assert np.all((relabelled >= 0) & (relabelled <= 1))


def test_errors_name_the_problem():
    with pytest.raises(ValueError, match="unknown domain 'humanoidx'"):
        make("humanoidx")
    with pytest.raises(ValueError, match="unknown task 'fly'"):
        make("walker", task="fly")
    env = make("walker")
    with pytest.raises(ValueError, match=r"action must have shape \(6,\)"):
        env.step(np.zeros(5))
    with pytest.raises(ValueError, match="physics state must have shape"):
        env.set_physics_state(np.zeros(3))
    with pytest.raises(ValueError, match="unknown task"):
        env.reward("fly", np.zeros((1, 18)))


def test_episode_is_1000_steps():
    env = make("cheetah", seed=0)
    env.reset()
    dones = [env.step(np.zeros(6)).done for _ in range(1000)]
    assert dones[-1] and not any(dones[:-1])
