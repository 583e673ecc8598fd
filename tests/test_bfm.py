"""Forward-Backward BFM: loss correctness on a tabular MDP, inference, persistence, training resume."""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from torch import nn

from rlzero.bfm import CheckpointError, FBConfig, FBModel, preset
from rlzero.bfm.agent import FBAgent, fb_loss, frozen, offdiag_mask, ortho_loss, pessimistic, soft_update
from rlzero.bfm.discriminator import discriminator_imitation_inference
from rlzero.bfm.model import z_from_weighted_b
from rlzero.bfm.networks import project_z
from rlzero.bfm.trainer import Transitions, UniformSampler, check_warm_start, export_checkpoint, train

# Tiny networks: a second thread only adds synchronisation, and on a shared 2-core machine it makes
# OpenMP spin against the other jobs (10x slower); one thread keeps the suite fast and steady.
torch.set_num_threads(1)

OBS, ACT = 5, 2


def tiny_config(**overrides) -> FBConfig:
    kw = dict(z_dim=8, f_hidden=32, b_hidden=32, actor_hidden=32, batch_size=32, num_steps=40)
    kw.update(overrides)
    return preset("cpu", OBS, ACT, **kw)


def random_transitions(n: int = 500, seed: int = 0) -> Transitions:
    g = np.random.default_rng(seed)
    state = g.normal(size=(n, OBS)).astype(np.float32) * 3 + 1
    action = g.uniform(-1, 1, size=(n, ACT)).astype(np.float32)
    next_state = state + 0.1 * np.pad(action, ((0, 0), (0, OBS - ACT)))
    return Transitions(state, action, next_state)


# ---- (1) a tabular MDP with a known successor measure ---------------------------------------------------


class TabularMDP:
    """Deterministic MDP, S states x A actions, each action of a state leading to a distinct state."""

    def __init__(self, n_states: int = 6, n_actions: int = 3, gamma: float = 0.9, seed: int = 3) -> None:
        g = np.random.default_rng(seed)
        self.S, self.A, self.gamma = n_states, n_actions, gamma
        self.next = np.stack([g.permutation(n_states)[:n_actions] for _ in range(n_states)])
        self.reward = g.uniform(0, 1, size=n_states)
        self.random_policy = g.integers(0, n_actions, size=n_states)
        self.P = np.zeros((n_states, n_actions, n_states))
        self.P[np.arange(n_states)[:, None], np.arange(n_actions)[None], self.next] = 1.0

    def successor_measure(self, policy: np.ndarray) -> np.ndarray:
        """M(s, a, s+) = sum_t gamma^t P(s_{t+1} = s+ | s, a, pi) = P(s, a, .) (I - gamma P_pi)^-1."""
        p_pi = self.P[np.arange(self.S), policy]
        return np.einsum("sak,kt->sat", self.P, np.linalg.inv(np.eye(self.S) - self.gamma * p_pi))

    def optimal_q(self) -> np.ndarray:
        """Q*(s, a) for reward r(s') collected on arrival, as FB's successor measure counts it."""
        q = np.zeros((self.S, self.A))
        for _ in range(1000):
            q = self.reward[self.next] + self.gamma * q[self.next].max(-1)
        return q


class TabularFB(nn.Module):
    """F(s, a) and B(s) as free tables (one-hot features), B projected like the network's output."""

    def __init__(self, n_states: int, n_actions: int, d: int) -> None:
        super().__init__()
        self.F = nn.Parameter(0.1 * torch.randn(n_states * n_actions, d))
        self.B_raw = nn.Parameter(torch.randn(n_states, d))

    def b(self) -> torch.Tensor:
        return project_z(self.B_raw)


def fit_tabular_fb(mdp: TabularMDP, greedy: bool, copies: int = 16, steps: int = 1500):
    """Full-batch FB with the agent's fb_loss / ortho_loss / mask / soft_update / reward-inference code.

    The batch holds every (s, a, s') ``copies`` times and uses its own next states as goals, exactly as
    FBAgent.update does. ``greedy`` makes the target policy argmax_a F(s', a) . z_r with z_r inferred from
    the batch (the FB actor for that one z); otherwise the fixed random policy is evaluated.
    """
    torch.manual_seed(0)
    S, A, d = mdp.S, mdp.A, 8
    net, target = TabularFB(S, A, d), TabularFB(S, A, d)
    target.load_state_dict(net.state_dict())
    target.requires_grad_(False)
    s_idx = torch.arange(S).repeat_interleave(A).repeat(copies)
    a_idx = torch.arange(A).repeat(S).repeat(copies)
    nxt = torch.as_tensor(mdp.next)[s_idx, a_idx]
    rewards = torch.as_tensor(mdp.reward, dtype=torch.float32)[nxt]
    mask = offdiag_mask(len(s_idx))
    fixed_policy = torch.as_tensor(mdp.random_policy)
    opt = torch.optim.Adam(net.parameters(), lr=0.05)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, steps)
    for _ in range(steps):
        b = net.b()[nxt]
        with torch.no_grad():
            f_target = target.F.view(S, A, d)
            if greedy:
                z = z_from_weighted_b(b, rewards)
                next_action = (f_target[nxt] @ z).argmax(-1)
            else:
                next_action = fixed_policy[nxt]
            target_m = f_target[nxt, next_action] @ target.b()[nxt].T
        m = net.F[s_idx * A + a_idx] @ b.T
        loss = fb_loss(m, target_m, mdp.gamma, mask)[0] + ortho_loss(b, mask)[0]
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        soft_update(target, net, 0.5)
    with torch.no_grad():
        b = net.b()
        z = z_from_weighted_b(b[nxt], rewards)
        policy = (net.F.view(S, A, d) @ z).argmax(-1).numpy()
        ratio = (net.F @ b.T).numpy().reshape(S, A, S)
    # The minimiser of the masked full-batch loss is F.B(g) = M(s, a, g) (N - 1) / (c_g - 1), where c_g
    # counts goal g among the N batch goals (its own pair is masked out); as N grows this is M / rho.
    counts = np.bincount(nxt.numpy(), minlength=S)
    m_hat = ratio * (counts - 1) / (len(s_idx) - 1)
    return m_hat, policy


def test_tabular_fb_recovers_successor_measure():
    mdp = TabularMDP()
    m_hat, _ = fit_tabular_fb(mdp, greedy=False)
    m_true = mdp.successor_measure(mdp.random_policy)
    rel = np.linalg.norm(m_hat - m_true) / np.linalg.norm(m_true)
    assert rel < 0.02, rel


def test_tabular_fb_reward_inference_gives_optimal_policy():
    mdp = TabularMDP()
    q_star = mdp.optimal_q()
    gaps = np.sort(q_star, 1)[:, -1] - np.sort(q_star, 1)[:, -2]
    assert gaps.min() > 0.05  # the optimal policy is unambiguous
    m_hat, policy = fit_tabular_fb(mdp, greedy=True)
    np.testing.assert_array_equal(policy, q_star.argmax(1))
    q_hat = m_hat @ mdp.reward
    assert np.abs(q_hat - q_star).max() / np.abs(q_star).max() < 0.02
    rel = np.linalg.norm(m_hat - mdp.successor_measure(policy)) / np.linalg.norm(m_hat)
    assert rel < 0.02, rel


# ---- loss pieces -----------------------------------------------------------------------------------------


def test_fb_loss_matches_boolean_indexing_definition():
    g = torch.Generator().manual_seed(0)
    m, t = torch.randn(2, 16, 16, generator=g), torch.randn(16, 16, generator=g)
    off = ~torch.eye(16, dtype=torch.bool)
    loss, offd, diag = fb_loss(m, t, 0.9, offdiag_mask(16))
    expected_off = torch.stack([0.5 * (m[h] - 0.9 * t)[off].pow(2).mean() for h in range(2)]).mean()
    expected_diag = -torch.stack([m[h].diag().mean() for h in range(2)]).mean()
    torch.testing.assert_close(offd, expected_off)
    torch.testing.assert_close(diag, expected_diag)
    torch.testing.assert_close(loss, expected_off + expected_diag)
    b = torch.randn(16, 4, generator=g)
    cov = b @ b.T
    o_loss = ortho_loss(b, offdiag_mask(16))[0]
    torch.testing.assert_close(o_loss, 0.5 * cov[off].pow(2).mean() - cov.diag().mean())


def test_pessimism_half_gap_is_min_and_zero_is_mean():
    x = torch.randn(2, 10)
    torch.testing.assert_close(pessimistic(x, 0.5), x.min(0).values)
    torch.testing.assert_close(pessimistic(x, 0.0), x.mean(0))
    x3 = torch.randn(3, 10)
    torch.testing.assert_close(pessimistic(x3, 0.0), x3.mean(0))


# ---- (2) shapes and normalisation ------------------------------------------------------------------------


def test_shapes_and_normalisation():
    cfg = tiny_config()
    model = FBModel(cfg)
    d = cfg.z_dim
    states = np.random.default_rng(0).normal(size=(20, OBS)).astype(np.float32)
    b = model.backward(states)
    assert b.shape == (20, d)
    np.testing.assert_allclose(np.linalg.norm(b, axis=1), math.sqrt(d), rtol=1e-5)
    assert model.backward(states[0]).shape == (d,)
    z = model.sample_z(7)
    assert z.shape == (7, d)
    np.testing.assert_allclose(np.linalg.norm(z, axis=1), math.sqrt(d), rtol=1e-5)
    np.testing.assert_allclose(np.linalg.norm(model.project_z(np.ones(d) * 5)), math.sqrt(d), rtol=1e-5)
    zr = model.reward_inference(states, np.arange(20.0))
    np.testing.assert_allclose(np.linalg.norm(zr), math.sqrt(d), rtol=1e-5)
    # centring removes a constant offset: r and r + 7 give one centred z, but two uncentred ones
    zc = model.reward_inference(states, np.arange(20.0), center=True)
    np.testing.assert_allclose(model.reward_inference(states, np.arange(20.0) + 7, center=True), zc, atol=1e-5)
    np.testing.assert_allclose(zc, model.reward_inference(states, np.arange(20.0) - 9.5), atol=1e-5)
    assert not np.allclose(model.reward_inference(states, np.arange(20.0) + 7), zr, atol=1e-3)
    np.testing.assert_allclose(model.goal_inference(states[3]), b[3], rtol=1e-5, atol=1e-6)
    assert model.act(states[0], z[0]).shape == (ACT,)
    actions = model.act(states, z[0])
    assert actions.shape == (20, ACT) and np.all(np.abs(actions) <= 1)
    noisy = model.act(torch.as_tensor(states), torch.as_tensor(z[0]), mean=False)
    assert np.all(np.abs(noisy) <= 1) and not np.allclose(noisy, actions)
    assert model.q_values(states, actions, z[0]).shape == (cfg.num_f_heads, 20)
    with pytest.raises(ValueError, match="dimension"):
        model.backward(np.zeros((3, OBS + 1)))


def test_presets():
    paper = preset("paper", 24, 6)
    assert (paper.z_dim, paper.batch_size, paper.discount, paper.lr_f_b, paper.target_momentum) == (
        128,
        1024,
        0.98,
        3e-4,
        0.99,
    )
    assert (paper.f_hidden, paper.f_layers, paper.b_hidden, paper.b_layers, paper.num_steps) == (
        1024,
        3,
        256,
        2,
        2_000_000,
    )
    assert (paper.actor_noise_std, paper.actor_noise_clip, paper.ortho_coef, paper.z_from_b_ratio) == (
        0.2,
        0.3,
        1.0,
        0.5,
    )
    assert preset("cpu", 24, 6, z_dim=16).z_dim == 16
    with pytest.raises(ValueError, match="unknown FB preset"):
        preset("gpu", 24, 6)
    with pytest.raises(ValueError, match="unknown FBConfig fields"):
        FBConfig.from_dict({**paper.to_dict(), "typo": 1})


# ---- agent -----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("bf16", [False, True])
def test_agent_update_moves_online_and_target(bf16):
    cfg = tiny_config(bf16=bf16)
    agent = FBAgent(cfg, seed=0)
    data = random_transitions()
    batch = {k: torch.as_tensor(getattr(data, k)[: cfg.batch_size]) for k in ("state", "action", "next_state")}
    before = {k: v.clone() for k, v in agent.model.state_dict().items()}
    target_before = [p.clone() for p in agent.target_forward.parameters()]
    metrics = agent.update(batch)
    assert set(metrics) == set(FBAgent.METRICS) and all(math.isfinite(v) for v in metrics.values())
    after = agent.model.state_dict()
    for name in ("forward_map.out.weight", "backward_map.net.0.weight", "actor.trunk.2.weight"):
        assert not torch.equal(before[name], after[name]), name
    online = list(agent.model.forward_map.parameters())
    for t0, t1, p in zip(target_before, agent.target_forward.parameters(), online):
        torch.testing.assert_close(t1, 0.99 * t0 + 0.01 * p)


def test_window_samples_are_consecutive_next_states_inside_one_episode():
    data = dataclasses.replace(random_transitions(n=500), episode_length=50)
    sampler = UniformSampler(data, batch_size=16, seed=0, windows=64, window=10)
    windows = sampler.sample()["window_next_state"]
    assert windows.shape == (64, 10, OBS)
    rows = {tuple(r): i for i, r in enumerate(data.next_state.round(5).tolist())}
    starts = set()
    for w in windows.numpy().round(5).tolist():
        idx = [rows[tuple(r)] for r in w]
        assert idx == list(range(idx[0], idx[0] + 10)) and idx[0] // 50 == idx[-1] // 50, idx
        starts.add(idx[0])
    assert len(starts) > 32  # drawn, not one fixed window
    with pytest.raises(ValueError, match="whole episodes"):
        UniformSampler(random_transitions(), batch_size=16, windows=4, window=10)
    with pytest.raises(ValueError, match="does not fit"):
        UniformSampler(data, batch_size=16, windows=4, window=51)
    with pytest.raises(ValueError, match="not whole episodes"):
        Transitions(data.state[:499], data.action[:499], data.next_state[:499], episode_length=50)


def test_window_z_is_the_projected_mean_of_b_and_takes_the_first_rows():
    cfg = tiny_config(z_window_ratio=0.25, z_window=5)
    agent = FBAgent(cfg, seed=0)
    data = dataclasses.replace(random_transitions(n=500), episode_length=50)
    windows = UniformSampler(data, cfg.batch_size, windows=8, window=5).sample()["window_next_state"]
    b = agent.model.backward_map(agent.model.obs_normalizer(windows.reshape(-1, OBS))).reshape(8, 5, -1)
    expected = agent.window_z(windows)
    torch.testing.assert_close(expected, project_z(b.mean(1)))
    np.testing.assert_allclose(expected.norm(dim=-1).numpy(), math.sqrt(cfg.z_dim), rtol=1e-5)
    seen: list[torch.Tensor] = []
    embed = agent.model.forward_map.embed_sz
    agent.model.forward_map.embed_sz = lambda obs, z: (seen.append(z), embed(obs, z))[1]
    agent.update({**UniformSampler(data, cfg.batch_size).sample(), "window_next_state": windows})
    torch.testing.assert_close(seen[0][:8], expected)  # the window z's train F and the actor ...
    assert seen[0].shape[0] == cfg.batch_size and not torch.allclose(seen[0][8:16], expected)  # ... beside the rest


def test_trainer_with_window_z_resumes_exactly(tmp_path):
    cfg = tiny_config(num_steps=20, z_window_ratio=0.25, z_window=5)
    data = dataclasses.replace(random_transitions(), episode_length=50)
    kw = dict(domain="toy", seed=3, checkpoint_every=10, progress=False)
    reference = train(cfg, data, tmp_path / "ref", **kw)
    train(cfg, data, tmp_path / "run", steps=10, **kw)
    resumed = train(cfg, data, tmp_path / "run", **kw)
    for (k, a), b in zip(reference.state_dict().items(), resumed.state_dict().values()):
        torch.testing.assert_close(a, b, rtol=0, atol=0, msg=k)
    plain = train(tiny_config(num_steps=20), data, tmp_path / "plain", **kw)
    assert not torch.equal(plain.state_dict()["actor.trunk.2.weight"], reference.state_dict()["actor.trunk.2.weight"])
    plain.provenance = {"steps": 20}  # a warm start from it that turns window z's on records the change
    warm = train(tiny_config(num_steps=30, z_window_ratio=0.25, z_window=5), data, tmp_path / "warm", init=plain, **kw)
    assert warm.provenance["data"][-1]["changed"] == {"z_window_ratio": [0.0, 0.25], "z_window": [32, 5]}
    with pytest.raises(ValueError, match="whole episodes"):
        train(cfg, random_transitions(), tmp_path / "unordered", **kw)


def test_actor_q_through_frozen_f_only_reaches_the_actor():
    """The actor's Q is built through F under ``frozen``: F gets no gradient, the actor does."""
    cfg = tiny_config()
    agent = FBAgent(cfg, seed=0)
    state = torch.randn(cfg.batch_size, OBS)
    z = agent.sample_z(agent.model.backward_map(state).detach())
    action = agent.model.actor(state, z)
    with frozen(agent.model.forward_map):
        q = (agent.model.forward_map(state, action, z) * z).sum(-1).mean()
    q.backward()
    assert all(p.grad is None for p in agent.model.forward_map.parameters())
    assert all(p.requires_grad for p in agent.model.forward_map.parameters())
    assert all(p.grad is not None for p in agent.model.actor.parameters())


# ---- (3) save / load, (4) bad checkpoints ----------------------------------------------------------------


@pytest.fixture
def saved_model(tmp_path) -> tuple[FBModel, Path]:
    model = FBModel(tiny_config(), domain="walker")
    model.obs_normalizer.fit(torch.as_tensor(random_transitions().state))
    return model, model.save(tmp_path / "model")


def test_save_load_round_trip(saved_model):
    model, path = saved_model
    assert sorted(p.name for p in path.iterdir()) == ["config.json", "model.safetensors"]
    loaded = FBModel.load(path, expected_domain="walker", expected_obs_dim=OBS)
    states = random_transitions(50, seed=1).state
    z = model.sample_z(1)[0]
    np.testing.assert_array_equal(loaded.act(states, z), model.act(states, z))
    np.testing.assert_array_equal(loaded.backward(states), model.backward(states))
    assert loaded.domain == "walker" and loaded.cfg == model.cfg


def test_load_does_not_import_training_code(saved_model):
    _, path = saved_model
    code = (
        "import sys; from rlzero.bfm.model import FBModel; FBModel.load(sys.argv[1]); "
        "bad = [m for m in sys.modules if m in ('rlzero.bfm.agent', 'rlzero.bfm.trainer')]; "
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code, str(path)], check=True)


def test_missing_files(saved_model, tmp_path):
    _, path = saved_model
    with pytest.raises(CheckpointError, match="config.json"):
        FBModel.load(tmp_path / "nowhere")
    (path / "model.safetensors").unlink()
    with pytest.raises(CheckpointError, match="model.safetensors"):
        FBModel.load(path)


def test_truncated_and_corrupted_weights(saved_model):
    _, path = saved_model
    weights = path / "model.safetensors"
    data = weights.read_bytes()
    weights.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="model.safetensors"):
        FBModel.load(path)
    weights.write_bytes(b"\x00" * 64)
    with pytest.raises(CheckpointError, match="model.safetensors"):
        FBModel.load(path)


def test_corrupted_config(saved_model):
    _, path = saved_model
    (path / "config.json").write_text("{not json")
    with pytest.raises(CheckpointError, match="config.json"):
        FBModel.load(path)


def test_dims_mismatch_between_config_and_tensors(saved_model):
    _, path = saved_model
    meta = json.loads((path / "config.json").read_text())
    meta["config"]["z_dim"] = 16
    (path / "config.json").write_text(json.dumps(meta))
    with pytest.raises(CheckpointError, match="does not match"):
        FBModel.load(path)


def test_domain_and_obs_dim_checks(saved_model):
    _, path = saved_model
    with pytest.raises(CheckpointError, match="checkpoint is for domain 'walker', not 'cheetah'"):
        FBModel.load(path, expected_domain="cheetah")
    with pytest.raises(CheckpointError, match="dimension 5, not 17"):
        FBModel.load(path, expected_obs_dim=17)


# ---- (5) trainer and resume ------------------------------------------------------------------------------


class Crash(Exception):
    pass


def read_csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_trainer_resume_after_crash_continues_exactly(tmp_path):
    cfg = tiny_config(num_steps=40)
    data = random_transitions()
    kw = dict(domain="toy", seed=3, checkpoint_every=10, log_every=5, progress=False, eval_every=5)

    def evaluate(model: FBModel, step: int) -> dict[str, float]:
        return {"b_norm": float(np.linalg.norm(model.backward(data.state[:4]), axis=1).mean())}

    reference = train(cfg, data, tmp_path / "ref", eval_fn=evaluate, **kw)

    seen: list[int] = []

    def crashing(model: FBModel, step: int) -> dict[str, float]:
        seen.append(step)
        if step == 25:
            raise Crash
        return evaluate(model, step)

    run = tmp_path / "run"
    with pytest.raises(Crash):
        train(cfg, data, run, eval_fn=crashing, **kw)
    assert torch.load(run / "checkpoint.pt", weights_only=True)["step"] == 20
    assert [int(r["step"]) for r in read_csv(run / "log.csv")] == [5, 10, 15, 20, 25]

    def recording(model: FBModel, step: int) -> dict[str, float]:
        seen.append(step)
        return evaluate(model, step)

    seen.clear()
    resumed = train(cfg, data, run, eval_fn=recording, **kw)
    assert seen == [25, 30, 35, 40]
    assert [int(r["step"]) for r in read_csv(run / "log.csv")] == list(range(5, 41, 5))
    assert [int(r["step"]) for r in read_csv(run / "eval.csv")] == list(range(5, 41, 5))
    assert not list(run.glob("*.tmp"))
    for (k, a), b in zip(reference.state_dict().items(), resumed.state_dict().values()):
        torch.testing.assert_close(a, b, rtol=0, atol=0, msg=k)
    assert read_csv(run / "log.csv")[-1]["fb_loss"] == read_csv(tmp_path / "ref" / "log.csv")[-1]["fb_loss"]
    loaded = FBModel.load(run / "model", expected_domain="toy")
    z = loaded.sample_z(1)[0]
    np.testing.assert_array_equal(loaded.act(data.state[:8], z), reference.act(data.state[:8], z))


def test_trainer_records_which_data_trained_which_steps(tmp_path):
    data = random_transitions()
    kw = dict(domain="toy", checkpoint_every=5, progress=False)
    a, b = {"name": "a", "crc": 1}, {"name": "b", "crc": 2}
    train(tiny_config(), data, tmp_path, steps=10, datasets=[a], **kw)
    train(tiny_config(), data, tmp_path, steps=10, datasets=[a], **kw)  # finished: nothing new to record
    model = train(tiny_config(), data, tmp_path, steps=20, datasets=[a, b], **kw)
    expected = {"steps": 20, "data": [{"from_step": 0, "datasets": [a]}, {"from_step": 10, "datasets": [a, b]}]}
    assert model.provenance == expected
    assert FBModel.load(tmp_path / "model").provenance == expected
    exported, step = export_checkpoint(tmp_path, tmp_path / "exported")
    assert step == 20 and FBModel.load(tmp_path / "exported").provenance == expected


def test_trainer_rejects_changed_config(tmp_path):
    data = random_transitions()
    train(tiny_config(), data, tmp_path, domain="toy", steps=5, checkpoint_every=5, progress=False)
    with pytest.raises(ValueError, match="different config"):
        train(tiny_config(lr_actor=1e-3), data, tmp_path, domain="toy", steps=10, progress=False)


def test_warm_start_may_change_the_optimiser_but_not_the_networks():
    init = FBModel(tiny_config(), domain="toy")
    init.provenance = {"steps": 10}
    # Adam starts fresh on a warm start, so its learning rates are free to change
    assert check_warm_start(tiny_config(lr_f_b=1e-4, lr_actor=1e-4), init, "toy", steps=20) == 10
    # ... and so is how training z's are drawn
    assert check_warm_start(tiny_config(z_window_ratio=0.25, z_window=16), init, "toy", steps=20) == 10
    for changed in [{"z_dim": 4}, {"discount": 0.9}, {"obs_norm": not init.cfg.obs_norm}]:
        with pytest.raises(ValueError, match=f"different config.*{next(iter(changed))}"):
            check_warm_start(tiny_config(**changed), init, "toy", steps=20)


# ---- (6) imitation -----------------------------------------------------------------------------------------


def test_imitation_inference_is_normalised_mean_of_b():
    model = FBModel(tiny_config())
    states = random_transitions(30).state
    b = model.backward(states).mean(0)
    np.testing.assert_allclose(model.imitation_inference(states), math.sqrt(b.size) * b / np.linalg.norm(b), rtol=1e-5)


def test_discriminator_inference_agrees_with_closed_form_on_toy():
    """Expert states are a tight cluster inside broad dataset states.

    An untrained B is not centred (E_rho[B] dominates the closed form), so the discriminator z is
    compared both with the closed form (positively correlated, more than with a mirrored demonstration)
    and with the closed form minus its dataset-mean component (nearly parallel).
    """
    cfg = preset("cpu", 2, 1, z_dim=16, f_hidden=16, b_hidden=64, actor_hidden=16)
    torch.manual_seed(0)
    model = FBModel(cfg)
    g = np.random.default_rng(0)
    dataset = g.uniform(-1, 1, size=(4000, 2)).astype(np.float32)
    expert = (np.array([0.5, 0.5]) + 0.1 * g.normal(size=(300, 2))).astype(np.float32)
    z_disc = discriminator_imitation_inference(model, expert, dataset, steps=300, seed=0)
    np.testing.assert_allclose(np.linalg.norm(z_disc), math.sqrt(cfg.z_dim), rtol=1e-5)

    def cos(a: np.ndarray, b: np.ndarray) -> float:
        return float(a @ b / np.linalg.norm(a) / np.linalg.norm(b))

    closed = model.imitation_inference(expert)
    assert cos(z_disc, closed) > 0.3
    assert cos(z_disc, closed) > cos(z_disc, model.imitation_inference(-expert))
    shift = model.backward(expert).mean(0) - model.backward(dataset).mean(0)
    assert cos(z_disc, shift) > 0.9


def test_flipped_bytes_inside_the_weights_are_refused(tmp_path):
    """A readable file of the right shapes with changed values: only the recorded sha256 can tell."""
    model = FBModel(FBConfig(obs_dim=24, action_dim=6, z_dim=4, f_hidden=8, b_hidden=8, actor_hidden=8), "walker")
    folder = model.save(tmp_path / "m")
    FBModel.load(folder)
    weights = folder / "model.safetensors"
    data = bytearray(weights.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 64] = bytes(b ^ 0x5A for b in data[middle : middle + 64])
    weights.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match=r"model.safetensors is damaged or was replaced"):
        FBModel.load(folder)
    meta = json.loads((folder / "config.json").read_text())
    del meta["sha256"]
    (folder / "config.json").write_text(json.dumps(meta))
    with pytest.raises(CheckpointError, match="records no sha256"):
        FBModel.load(folder)
