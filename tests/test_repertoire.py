"""The repertoire (imitation by retrieval of observed behaviour) on a tiny FB model built here."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from rlzero.evaluate.rollout import rollout
from rlzero.imitate import repertoire
from rlzero.imitate.repertoire import (FAMILIES, META_FILE, TABLE_FILE, Repertoire, RepertoireConfig, RepertoireError,
                                       build_repertoire, coverage_episodes, coverage_rows, describe, motion_dims,
                                       pair_weights)

from test_grounding import rollouts, tiny_model  # noqa: F401 (rollouts: a fixture)

CFG = RepertoireConfig(rewards=4, windows=2, window=4, episodes=1, horizon=12, skip=4, batch=3, seed=5)


@pytest.fixture(scope="module")
def built():
    model = tiny_model()
    rng = np.random.default_rng(0)
    states = rng.normal(size=(40, 24)).astype(np.float32)
    episode = np.repeat([0, 1], 20)
    grounding_z = model.sample_z(3)
    table = build_repertoire(model, states, episode, grounding_z, states[:30], model.imitation_inference, CFG,
                             model_sha256="abc")
    return model, states, table


def test_describe_is_the_normalised_mean_and_spread():
    x = np.array([[1.0, 2.0], [3.0, 6.0]])
    np.testing.assert_allclose(describe(x, np.array([1.0, 2.0]), np.array([2.0, 4.0])), [0.5, 0.5, 0.5, 0.5])
    with pytest.raises(ValueError, match="at least 2 states"):
        describe(x[:1], np.zeros(2), np.ones(2))


def test_every_proposal_is_kept_with_its_family_and_unit_scale(built):
    model, _, table = built
    assert len(table) == CFG.rewards + CFG.windows + 3
    assert table.family.tolist() == [0, 1, 0, 1, 2, 2, 3, 3, 3]
    assert all(0 <= f < len(FAMILIES) for f in table.family)
    np.testing.assert_allclose(np.linalg.norm(table.z[:6], axis=1), np.sqrt(model.cfg.z_dim), rtol=1e-4)
    assert table.stats.shape == (len(table), 48) and np.isfinite(table.stats).all()
    assert len(np.unique(table.z.round(4), axis=0)) == len(table), "proposals must differ"


def test_pair_rewards_weigh_every_pair_of_dimensions_each_way():
    w = pair_weights(3)
    assert w.shape == (12, 3)
    assert len(np.unique(w, axis=0)) == 12 and (np.abs(w).sum(1) == 2).all()
    assert {tuple(np.flatnonzero(r)) for r in w} == {(0, 1), (0, 2), (1, 2)}
    assert pair_weights(1).shape == (0, 1)


def test_pairs_follow_the_other_rows_and_leave_them_unchanged(built, monkeypatch):
    model, states, table = built
    # the walker's 1104 pairs cost a rollout each; the first 8 show the wiring
    monkeypatch.setattr(repertoire, "pair_weights", lambda dim: pair_weights(dim)[:8])
    with_pairs = build_repertoire(model, states, np.repeat([0, 1], 20), table.z[-3:], states[:30],
                                  model.imitation_inference, dataclasses.replace(CFG, pairs=True), model_sha256="abc")
    n = len(table)
    assert len(with_pairs) == n + 8
    assert (with_pairs.family[n:] == FAMILIES.index("pair reward")).all()
    np.testing.assert_array_equal(with_pairs.z[:n], table.z)
    np.testing.assert_array_equal(with_pairs.stats[:n], table.stats)
    assert len(np.unique(with_pairs.z.round(4), axis=0)) == n + 8 and np.isfinite(with_pairs.stats).all()


def test_a_rollout_of_a_rows_z_is_retrieved_as_that_row(built):
    model, _, table = built
    for row in (1, 4, 7):  # a sparse reward's z, a window's, a grounding z
        # row i's rollout in the table is the (row)-th episode of its seeds: replay it and look it up
        again = rollout("walker", lambda s, z=table.z[row]: model.act(s, z[None].repeat(len(s), 0)), episodes=1,
                        seed=CFG.seed + row, steps=CFG.horizon)
        rows, d = table.nearest(again.states[0, CFG.skip + 1 :], k=2)
        assert rows[0] == row and d[0] < 1e-4 < d[1]
    with pytest.raises(ValueError, match="24 dimensions"):
        table.nearest(np.zeros((5, 17), np.float32))


def test_saved_tables_load_verified(built, tmp_path):
    _, _, table = built
    folder = table.save(tmp_path / "rep")
    loaded = Repertoire.load(folder, "walker", model_sha256="abc")
    np.testing.assert_array_equal(loaded.z, table.z)
    np.testing.assert_allclose(loaded.stats, table.stats, atol=1e-2)  # stored in fp16
    assert loaded.meta["config"]["rewards"] == CFG.rewards
    with pytest.raises(RepertoireError, match="another FB model"):
        Repertoire.load(folder, "walker", model_sha256="other")
    with pytest.raises(RepertoireError, match="not cheetah"):
        Repertoire.load(folder, "cheetah")
    data = bytearray((folder / TABLE_FILE).read_bytes())
    data[-3] ^= 0xFF
    (folder / TABLE_FILE).write_bytes(bytes(data))
    with pytest.raises(RepertoireError, match="damaged"):
        Repertoire.load(folder)
    (folder / META_FILE).write_text(json.dumps({"format": "something else"}))
    with pytest.raises(RepertoireError, match="not a version 1 repertoire"):
        Repertoire.load(folder)
    with pytest.raises(RepertoireError, match="rlzero repertoire"):
        Repertoire.load(tmp_path / "none")


def test_bad_configs_are_refused():
    with pytest.raises(ValueError, match="must exceed skip"):
        RepertoireConfig(horizon=50, skip=50)
    with pytest.raises(ValueError, match=">= 1"):
        RepertoireConfig(episodes=0)


def _table_with_speeds(speeds: list[float], posture: list[float], retrieval: str = "sum") -> Repertoire:
    """Walker rows described by a forward speed (state dim 16) and a posture number (dim 0), nothing else."""
    stats = np.zeros((len(speeds), 48), np.float32)
    stats[:, 16], stats[:, 0] = speeds, posture
    return Repertoire("walker", np.eye(len(speeds), 8, dtype=np.float32), stats, np.zeros(len(speeds), np.int64),
                      np.zeros(24, np.float32), np.ones(24, np.float32), {"config": {"retrieval": retrieval}})


def test_balanced_retrieval_lets_the_motion_outweigh_a_posture_difference():
    clip = np.zeros((10, 24), np.float32)
    clip[:, 16] = 2.0  # walks at the speed of row 0, in the posture of row 1
    rows = {r: _table_with_speeds([2.0, 0.0], [3.0, 0.0], r).nearest(clip)[0][0] for r in ("sum", "balanced")}
    assert rows == {"sum": 1, "balanced": 0}
    with pytest.raises(ValueError, match="retrieval must be one of sum, balanced"):
        RepertoireConfig(retrieval="max")


def test_motion_dims_are_the_walkers_joint_velocities():
    assert motion_dims("walker").tolist() == list(range(15, 24))


def test_coverage_picks_the_least_covered_motion_first_then_spreads_and_ignores_posture():
    # row 0 holds still in a pose far from everything; rows 1 and 2 run alike; row 3 runs backwards
    table = _table_with_speeds([0.1, 5.0, 4.9, -3.0], [100.0, 0.0, 0.0, 0.0])
    covered = np.zeros((1, 48), np.float32)  # the data holds standing still
    assert coverage_rows(table, covered, motion_dims("walker"), 2) == [1, 3]  # not the near-copy 2, not the pose
    assert coverage_rows(table, covered, np.arange(24), 1) == [0]  # over every dimension the pose would win
    with pytest.raises(ValueError, match="has 4 rows; 5 asked"):
        coverage_rows(table, covered, motion_dims("walker"), 5)


def test_coverage_episodes_are_seeded_whole_episodes_of_the_picked_zs(built, rollouts):  # noqa: F811
    model, _, table = built
    extra = coverage_episodes(model, table, rollouts, 2, seed=11)
    assert extra.states.shape == (2000, 24) and extra.physics.shape == (2000, 18)
    assert extra.episode.tolist() == [0] * 1000 + [1] * 1000 and extra.segment.tolist() == extra.episode.tolist()
    assert extra.step[:1000].tolist() == list(range(1000))
    again = rollout("walker", lambda s, z=extra.z[1]: model.act(s, z[None].repeat(len(s), 0)), episodes=1, seed=12,
                    steps=5)
    np.testing.assert_allclose(extra.states[1000:1005], again.states[0, :5], atol=1e-6)
    assert any(np.allclose(extra.z[1], z) for z in table.z)
