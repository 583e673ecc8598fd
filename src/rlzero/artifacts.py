"""Where the committed, trained artefacts of each domain live (BFM, frame index, demo clips).

``artifacts/<domain>/`` at the repository root, or under ``$RLZERO_ARTIFACTS`` when set. Every loader
names the command that makes a missing artefact.
"""

from __future__ import annotations

import os
from pathlib import Path

REPO_ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts"


def artifacts_root() -> Path:
    return Path(os.environ.get("RLZERO_ARTIFACTS", REPO_ARTIFACTS))


def bfm_dir(domain: str) -> Path:
    """The committed FB model of ``domain``: config.json, model.safetensors, inference.safetensors."""
    return artifacts_root() / domain / "bfm"


def missing_bfm_message(domain: str) -> str:
    return (
        f"no trained FB model for {domain} at {bfm_dir(domain)}; train one with "
        f"`rlzero collect --domain {domain} --steps 1000000 --out data/{domain}-rnd` then "
        f"`rlzero train --domain {domain} --dataset data/{domain}-rnd --preset cpu --publish`"
    )


def index_dir(domain: str) -> Path:
    """A small dataset of ``domain`` with rendered frames, embeddings and a frame-stack index."""
    return artifacts_root() / domain / "index"


def missing_index_message(domain: str) -> str:
    return (
        f"no frame index for {domain} at {index_dir(domain)}; make one from a rendered dataset with "
        f"`rlzero publish-index --dataset data/{domain}-rnd --episodes 10`"
    )


def imagine_dir(domain: str) -> Path:
    """The committed video model of ``domain`` (config.json, model.safetensors) and its latent mapper (mapper/)."""
    return artifacts_root() / domain / "imagine"


def missing_imagine_message(domain: str) -> str:
    return (
        f"no video model for {domain} at {imagine_dir(domain)}; train one on a rendered dataset with "
        f"`rlzero train-imagine --dataset data/{domain}-rnd --encoder efficientnet-lite0 --preset cpu --publish`"
    )


def missing_mapper_message(domain: str) -> str:
    return (
        f"no latent mapper for {domain} at {imagine_dir(domain) / 'mapper'}; train one with "
        f"`rlzero train-mapper --domain {domain} --encoder efficientnet-lite0 --publish`"
    )


def grounding_dir(domain: str) -> Path:
    """The committed grounding set of ``domain``: states of FB rollouts that videos are projected onto."""
    return artifacts_root() / domain / "grounding"


def state_encoder_dir(domain: str) -> Path:
    """The committed state encoder of ``domain``: a CNN from frame stacks to the state they show."""
    return artifacts_root() / domain / "state_encoder"


def repertoire_dir(domain: str) -> Path:
    """The committed repertoire of ``domain``: reward-free z's and the statistics of what each was seen to do."""
    return artifacts_root() / domain / "repertoire"


def missing_repertoire_message(domain: str) -> str:
    return (f"no repertoire for {domain} at {repertoire_dir(domain)}; make it with "
            f"`rlzero repertoire --domain {domain} --publish` (rollouts of the FB model, 10-25 minutes on one core)")


def language_dir(domain: str) -> Path:
    """The committed caption library of ``domain``: grounding clips described in words, for text prompts."""
    return artifacts_root() / domain / "language"


def missing_language_message(domain: str) -> str:
    return (f"no caption library for {domain} at {language_dir(domain)}; make it with "
            f"`rlzero caption --domain {domain} --publish` (captions from the grounding set's states)")


def missing_grounding_message(domain: str) -> str:
    return (
        f"no grounding set or state encoder for {domain} under {artifacts_root() / domain}; make them with "
        f"`rlzero ground --domain {domain} --publish` (rollouts of the FB model, then the encoder's training)"
    )
