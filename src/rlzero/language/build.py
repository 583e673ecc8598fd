"""Make a domain's caption libraries (and its text -> z mapper) from the committed FB model and grounding set.

Two libraries: the grounding set's windows (``grounding``), and z rollouts from fresh resets
(``behaviours``, :mod:`rlzero.language.behaviours`, the rollouts cached under ``run``): the grounding set's
z's, and optionally the z's the domain's repertoire proposed from random rewards and grounding windows, whose
rollouts stand, walk and run where the grounding z's mostly fall and lie. The mapper
learns caption embedding -> closed-form z on the behaviours, the paper's recipe for imagination-free
RLZero (a rollout of a random z, embedded, and the z imitating it), validated on held-out rollouts. A
domain with a video model also gets the text bridge (:mod:`rlzero.language.bridge`), so a prompt can be
imagined.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..bfm import FBModel
from ..artifacts import imagine_dir
from ..encoders.text import TextEncoder
from ..files import file_sha256
from ..imagine.inference import Imaginer
from ..imagine.mapper import LatentMapper, MapperConfig, bfm_fingerprint, train_mapper
from ..imitate.repertoire import FAMILIES, TABLE_FILE, Repertoire
from ..project.grounding import META_FILE, GroundingSet, qpos_dim
from .behaviours import BehaviourConfig, Behaviours, roll_out_behaviours
from .bridge import BRIDGE_DIR, build_bridge
from .library import CaptionLibrary

MAPPER_DIR = "mapper"
BEHAVIOURS = 800  # z's rolled out from resets: the grounding set's table (half random, half goal)
MAPPER_HIDDEN = 256  # the paper's mapper has 512; a quarter of the weights (1 MB) fits the few hundred captions


def behaviour_z(grounding: GroundingSet, repertoire: Repertoire | None) -> np.ndarray:
    """The z's to roll out: the grounding set's first, so their cached rollouts serve either list, then the
    repertoire's proposals (every row but its copies of the grounding z's)."""
    z = grounding.z[:BEHAVIOURS]
    if repertoire is None:
        return z
    proposed = repertoire.z[repertoire.family != FAMILIES.index("grounding rollout z")]
    return np.concatenate([z, proposed]).astype(np.float32)


def build(domain: str, folder: str | Path, *, model_dir: Path, grounding_folder: Path, run: Path,
          mapper_steps: int = 3000, seed: int = 0, resets: int = 1, repertoire_folder: Path | None = None,
          keep: Path | None = None, checks: int = 0) -> tuple[dict[str, CaptionLibrary], dict[str, float]]:
    """``resets`` > 1 rolls every behaviour z out from that many resets (seeds ``seed``, ``seed`` + 1, ...) and
    keeps the captions all of them earn (:meth:`CaptionLibrary.from_behaviours`). ``repertoire_folder`` adds
    that repertoire's proposed z's to the behaviours; it must have been made with this FB model. ``keep``: a
    behaviours library of the first z's of that list, whose clips are kept and recaptioned instead of rolled
    out again; only the z's after them are rolled out, and the kept clips that hold fewer than ``resets`` resets
    from the resets they lack, keeping the captions those agree on too. ``checks``: every behaviour z rolled out
    again from that many further resets (after the most any clip agreed on), counting per caption the rollouts
    that earn it too (:meth:`CaptionLibrary.with_checks`)."""
    if resets < 1:
        raise ValueError(f"resets must be at least 1, got {resets}")
    if checks < 0:
        raise ValueError(f"checks must be 0 or more, got {checks}")
    grounding = GroundingSet.load(grounding_folder, expected_domain=domain)
    meta = json.loads((Path(grounding_folder) / META_FILE).read_text())
    model = FBModel.load(model_dir, expected_domain=domain)
    repertoire = None if repertoire_folder is None else Repertoire.load(
        repertoire_folder, expected_domain=domain, model_sha256=model.sha256)
    z = behaviour_z(grounding, repertoire)
    kept = None if keep is None else CaptionLibrary.load(keep, expected_domain=domain)
    done = 0 if kept is None else _kept_prefix(kept, z, keep)
    encoder = TextEncoder()
    folder = Path(folder)
    libraries = {"grounding": CaptionLibrary.build(grounding, model, encoder, meta["config"]["z_every"],
                                                   grounding_sha256=meta["sha256"])}
    cfg = BehaviourConfig(seed=seed)
    cache = [Path(run) / (f"reset-{seed + r}" + (f"-from-{done}" if done else "")) for r in range(resets)]
    runs = [roll_out_behaviours(model, z[done:], path, BehaviourConfig(seed=seed + r)) if done < len(z)
            else _no_behaviours(model, cfg) for r, path in enumerate(cache)]
    kept_also = []  # the kept clips that hold fewer resets, rolled out from each reset they lack
    if kept is not None:
        counts = kept.resets()
        for r in range(1, resets):
            lack = np.flatnonzero(counts <= r)
            if len(lack):
                kept_also.append((lack, roll_out_behaviours(model, z[lack], Path(run) / f"reset-{seed + r}-kept",
                                                            BehaviourConfig(seed=seed + r))))
    behaviours = CaptionLibrary.from_behaviours(domain, runs[0], model, encoder, cfg, also=runs[1:], kept=kept,
                                                kept_also=kept_also)
    if checks:
        seeds = [seed + int(behaviours.resets().max()) + j for j in range(checks)]
        behaviours = behaviours.with_checks([roll_out_behaviours(model, z, Path(run) / f"reset-{s}",
                                                                 BehaviourConfig(seed=s)) for s in seeds], seeds)
    libraries["behaviours"] = behaviours
    if repertoire is not None:
        libraries["behaviours"].meta["repertoire"] = {"sha256": file_sha256(Path(repertoire_folder) / TABLE_FILE),
                                                      "z": len(z) - BEHAVIOURS}
    for kind, library in libraries.items():
        library.save(folder / kind)
    stats: dict[str, float] = {}
    if mapper_steps:
        embeddings, z, clip = libraries["behaviours"].pairs()
        cfg_m = MapperConfig(embed_dim=embeddings.shape[1], z_dim=model.cfg.z_dim, hidden=MAPPER_HIDDEN,
                             num_steps=mapper_steps)
        mapper, stats = train_mapper(cfg_m, embeddings, z, groups=np.asarray(clip), domain=domain,
                                     encoder_spec=encoder.spec, bfm=bfm_fingerprint(model), seed=seed)
        mapper.save(folder / MAPPER_DIR)
    if mapper_steps and (imagine_dir(domain) / "config.json").exists():
        bridge, bridge_stats = build_bridge(libraries["grounding"], grounding, Imaginer.load(domain),
                                            steps=mapper_steps, seed=seed)
        bridge.save(folder / BRIDGE_DIR)
        stats.update({f"bridge_{k}": v for k, v in bridge_stats.items()})
    return libraries, stats


def _kept_prefix(kept: CaptionLibrary, z: np.ndarray, folder: Path) -> int:
    """How many of ``z`` the kept library holds: its clips must be of the list's first z's, in order (it
    stores them in fp16)."""
    n = len(kept.source_z)
    if n > len(z) or not np.array_equal(kept.source_z, z[:n].astype(np.float16).astype(np.float32)):
        raise ValueError(f"{folder} holds behaviours of other z's than the first {n} of this domain's list; "
                         "keep only a library made from the same grounding set (and repertoire)")
    return n


def _no_behaviours(model: FBModel, cfg: BehaviourConfig) -> Behaviours:
    kept_steps = len(range(cfg.keep_from, cfg.steps + 1, cfg.stride))
    return Behaviours(np.zeros((0, model.cfg.z_dim), np.float32), np.zeros((0, kept_steps, qpos_dim(model.domain))),
                      np.zeros((0, kept_steps, model.cfg.obs_dim)))


def load_mapper(folder: str | Path, model: FBModel) -> LatentMapper:
    return LatentMapper.load(Path(folder) / MAPPER_DIR, expected_domain=model.domain, bfm=model)
