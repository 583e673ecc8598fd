"""The caption library: clips of the grounding set, captioned from their states, searchable by text.

Each z stretch of the grounding rollouts is cut into windows (after ``skip`` steps, when the previous z
has worn off); every window is captioned by :mod:`rlzero.language.describe`, and the unique captions are
embedded once with the offline text encoder. A prompt is embedded the same way; a clip scores the best
cosine between the prompt and any of its captions, and the best clips are the prompt's meaning in the
agent's own experience: their states are imitated exactly as a projected video's would be.

The library is a small committed artefact per domain (``rlzero caption --domain D --publish``), tied to
its grounding set by the latter's checksum, since it stores row numbers into it.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

import numpy as np
import torch

from ..bfm import FBModel
from ..bfm.model import z_from_weighted_b
from ..bfm.networks import project_z
from ..encoders.text import TextEncoder
from ..files import read_table_folder, save_table_folder
from ..project.grounding import META_FILE as GROUNDING_META
from ..project.grounding import GroundingSet
from . import describe
from .behaviours import BehaviourConfig, Behaviours
from .features import Clip, Frames, control_dt, frames
from .sides import Side

FORMAT = "rlzero-captions"
VERSION = 1
META_FILE = "captions.json"
TENSORS_FILE = "captions.safetensors"
LABELS = tuple(describe.PHRASES)
MAX_CLIPS = 32  # clips pooled for one prompt
MARGIN = 0.05  # ... all within this cosine of the best clip
UNKNOWN_PROMPT = 0.5  # best caption cosine below which a prompt is said to be outside the vocabulary


class LanguageError(RuntimeError):
    """A caption library that is missing, damaged, or does not fit its grounding set."""


@dataclass(frozen=True)
class WindowConfig:
    """Windows of ``length`` steps every ``hop`` steps, from ``skip`` steps after each z switch."""

    skip: int = 50
    length: int = 100
    hop: int = 50


def windows(grounding: GroundingSet, cfg: WindowConfig, z_every: int) -> list[np.ndarray]:
    """Grounding rows of each window, in row order; a window never spans two z's."""
    key = grounding.episode.astype(np.int64) * (int(grounding.segment.max()) + 1) + grounding.segment
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    ends = np.r_[starts[1:], len(key)]
    out = []
    for a, b in zip(starts, ends):
        steps = grounding.step[a:b] - grounding.step[a]
        for first in range(cfg.skip, z_every - cfg.length + 1, cfg.hop):
            rows = a + np.flatnonzero((steps >= first) & (steps < first + cfg.length))
            if len(rows) > 1:
                out.append(rows)
    return out


def _csr(lists: list[list[int]]) -> tuple[np.ndarray, np.ndarray]:
    offsets = np.cumsum([0] + [len(x) for x in lists]).astype(np.int64)
    flat = np.array([i for x in lists for i in x], dtype=np.int32)
    return flat, offsets


def _earned(domain: str, qpos: np.ndarray, dt: float) -> set[str]:
    """The captions one rollout's kept joint positions earn (``dt``: seconds between them)."""
    return set(describe.captions(domain, Clip.of(frames(domain, qpos), dt)))


def _pool(per_clip: np.ndarray, resets: np.ndarray, allowed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The best of the ``allowed`` clips by their best caption cosine ``per_clip`` (more ``resets`` first among
    equals, then the first made), and those within MARGIN of it, with their scores."""
    scores = np.where(allowed, per_clip, -1.0)
    order = np.lexsort((np.arange(len(scores)), -resets, -scores))[:MAX_CLIPS]
    chosen = order[scores[order] >= scores[order[0]] - MARGIN]
    return chosen, scores[chosen]


@dataclass
class Match:
    """What a prompt found: the clips pooled and their scores, and the nearest captions."""

    clips: np.ndarray
    scores: np.ndarray  # per clip in ``clips``
    nearest: list[tuple[str, float]]  # the best captions and their cosines
    missing: tuple[str, float] | None = None  # a phrasing no clip earned, nearer the prompt than every caption
    kept_to: tuple[tuple[str, ...], ...] = ()  # the sides (their labels) the prompt's words kept the match to
    steady: np.ndarray | None = None  # per clip in ``clips``: check rollouts that earned the caption it matched by

    @property
    def best(self) -> float:
        return float(self.scores.max())

    @property
    def steadiest(self) -> np.ndarray:
        """The pooled clips whose matched caption the most check rollouts earned: the ones seen doing what the
        prompt asks from the most starts (all of them where the library holds no checks)."""
        if self.steady is None:
            return self.clips
        return self.clips[self.steady == self.steady.max()]

    def warning(self) -> str | None:
        near = "; ".join(f"\"{c}\" ({s:.2f})" for c, s in self.nearest[:3])
        if self.missing is not None:
            phrase, cos = self.missing
            return (f"the prompt is nearest \"{phrase}\" ({cos:.2f}), which no clip of this domain's library was "
                    f"seen doing; the behaviour follows the nearest captions it holds: {near}")
        if self.best >= UNKNOWN_PROMPT:
            return None
        return (f"the prompt is far from every caption of this domain's clips (best cosine {self.best:.2f} < "
                f"{UNKNOWN_PROMPT}); the behaviour follows the nearest ones: {near}")


SHOWN = 8  # poses kept per behaviour clip, for pictures


@dataclass
class CaptionLibrary:
    """Captioned clips of one of two kinds. ``grounding``: windows of the grounding rollouts, ``clip_rows``
    point into the grounding set. ``behaviours``: the second half of z rollouts from fresh resets
    (:mod:`rlzero.language.behaviours`), ``shown`` keeps a few of their poses."""

    domain: str
    kind: str
    captions: list[str]
    embeddings: np.ndarray  # [C, 384] unit vectors
    clip_captions: list[np.ndarray]  # caption ids of each clip
    clip_labels: list[list[str]]
    features: np.ndarray  # [clips, len(Clip fields)]
    mean_b: np.ndarray  # [clips, z_dim] mean B over each clip's states: pooled, the closed form of their union
    source_z: np.ndarray  # [clips, z_dim] the z that was acting during the clip
    meta: dict
    clip_rows: list[np.ndarray] | None = None  # grounding: the clip's grounding rows
    shown: np.ndarray | None = None  # behaviours: [clips, SHOWN, nq] joint positions
    shown_states: np.ndarray | None = None  # behaviours: [clips, SHOWN, state_dim] the states there
    caption_checks: list[np.ndarray] | None = None  # behaviours: per caption of each clip, check rollouts earning it

    @classmethod
    def _captioned(cls, domain: str, kind: str, clips: list[Clip], encoder: TextEncoder, mean_b: np.ndarray,
                   source_z: np.ndarray, meta: dict, agree: Sequence[list[Clip]] = (),
                   given: Sequence[list[str]] = (), **where) -> CaptionLibrary:
        """Caption ``clips``, embed the unique captions once, and assemble the library. ``given``: the captions
        of the first ``len(given)`` clips, decided elsewhere (clips kept from another library). With ``agree``
        (other clips of the same behaviours as the rest), clip i keeps only the captions every ``agree[j][i]``
        earns too."""
        texts = list(given)
        for i, c in enumerate(clips[len(given):]):
            held = [set(describe.captions(domain, other[i])) for other in agree]
            texts.append([t for t in describe.captions(domain, c) if all(t in h for h in held)])
        vocab: dict[str, int] = {}
        ids = [np.array([vocab.setdefault(t, len(vocab)) for t in c], np.int32) for c in texts]
        meta = {"format": FORMAT, "version": VERSION, "domain": domain, "kind": kind, "encoder": encoder.spec,
                **meta, "captions": list(vocab)}
        return cls(domain, kind, list(vocab), encoder.encode(list(vocab)), ids,
                   [describe.labels(domain, c) for c in clips],
                   np.array([[getattr(c, f.name) for f in fields(Clip)] for c in clips], np.float32),
                   mean_b.astype(np.float32), source_z.astype(np.float32), meta, **where)

    @classmethod
    def build(cls, grounding: GroundingSet, model: FBModel, encoder: TextEncoder, z_every: int,
              cfg: WindowConfig = WindowConfig(), grounding_sha256: str = "") -> CaptionLibrary:
        """Windows of the grounding rollouts, captioned."""
        domain = grounding.domain
        stride = int(np.diff(grounding.step[:2])[0]) if len(grounding) > 1 else 1
        per_frame = frames(domain, grounding.qpos)
        rows = windows(grounding, cfg, z_every)
        clips = [Clip.of(Frames(**{f.name: getattr(per_frame, f.name)[r] for f in fields(Frames)}),
                         control_dt(domain) * stride) for r in rows]
        mean_b = np.stack([model.backward(grounding.states[r]).mean(0) for r in rows])
        source_z = grounding.z[[grounding.segment[r[0]] for r in rows]]
        meta = {"windows": asdict(cfg), "grounding_sha256": grounding_sha256,
                "source": "windows of the grounding rollouts, captioned from their joint positions"}
        return cls._captioned(domain, "grounding", clips, encoder, mean_b, source_z, meta, clip_rows=rows)

    @classmethod
    def from_behaviours(cls, domain: str, behaviours: Behaviours, model: FBModel, encoder: TextEncoder,
                        cfg: BehaviourConfig, also: Sequence[Behaviours] = (),
                        kept: CaptionLibrary | None = None,
                        kept_also: Sequence[tuple[np.ndarray, Behaviours]] = ()) -> CaptionLibrary:
        """One clip per z: the kept second half of its rollout from a fresh reset, captioned.

        ``also``: rollouts of the same z's from other resets. A z keeps only the captions that all of its
        rollouts earn, so a prompt is matched with what the z does from any start, not from one: a
        stickman z captioned "walk" from one reset lay on its back from the benchmark's.
        ``kept``: a behaviours library whose clips come first, as they are, recaptioned by :meth:`recaptioned`
        (rolled out again on another machine, the same z's can end in other behaviours). ``kept_also``: (kept
        clip ids, their z's rolled out from one more reset) pairs; those clips keep only the captions that rollout
        earns too, and count one reset more."""
        if any(not np.array_equal(other.z, behaviours.z) for other in also):
            raise ValueError("rollouts from other resets must be of the same z's, in the same order")
        if kept is not None and kept.kind != "behaviours":
            raise ValueError(f"only a behaviours library's clips can be kept, not a {kept.kind} library's")
        dt = control_dt(domain) * cfg.stride
        clips = [Clip.of(frames(domain, q), dt) for q in behaviours.qpos]
        agree = [[Clip.of(frames(domain, q), dt) for q in other.qpos] for other in also]
        mean_b = model.backward(behaviours.states).mean(1) if len(behaviours.z) else np.zeros((0, model.cfg.z_dim))
        pick = np.linspace(0, behaviours.qpos.shape[1] - 1, SHOWN).round().astype(int)
        shown, shown_states = behaviours.qpos[:, pick], behaviours.states[:, pick]
        meta = {"behaviours": asdict(cfg), "source": "z rollouts from fresh resets, second halves captioned"}
        if also:
            meta["resets"] = 1 + len(also)
            meta["source"] = (f"z rollouts from {1 + len(also)} fresh resets each, second halves captioned; a z keeps "
                              "the captions all its rollouts earn")
        given: list[list[str]] = []
        source_z = behaviours.z
        if kept is not None:
            given = kept.recaptioned()
            counts = kept.resets()
            for ids, other in kept_also:
                for i, q in zip(ids, other.qpos):
                    earned = _earned(domain, q, dt)
                    given[i] = [t for t in given[i] if t in earned]
                counts[ids] += 1
            clips = [Clip(*row.tolist()) for row in kept.features] + clips
            mean_b = np.concatenate([kept.mean_b, mean_b])
            source_z = np.concatenate([kept.source_z, source_z])
            shown = np.concatenate([kept.shown, shown.astype(np.float32)])
            shown_states = np.concatenate([kept.shown_states, shown_states.astype(np.float32)])
            cuts = np.flatnonzero(np.diff(counts)) + 1
            meta["kept"] = {"clips": len(given), "sha256": kept.meta.get("sha256"), "source": kept.meta["source"],
                            "resets": [[len(run), int(run[0])] for run in np.split(counts, cuts) if len(run)],
                            "rolled_out_again": int(sum(len(ids) for ids, _ in kept_also))}
        return cls._captioned(domain, "behaviours", clips, encoder, mean_b, source_z, meta, agree, given,
                              shown=shown, shown_states=shown_states)

    def recaptioned(self) -> list[list[str]]:
        """Each clip's captions by today's describer from its stored features, within the captions it holds:
        the resets it was rolled out from agreed on those, and the features are of one of them."""
        out = []
        for row, ids in zip(self.features, self.clip_captions):
            now = set(describe.captions(self.domain, Clip(*row.tolist())))
            out.append([self.captions[i] for i in ids if self.captions[i] in now])
        return out

    def with_checks(self, checks: Sequence[Behaviours], resets: Sequence[int]) -> CaptionLibrary:
        """The library with each caption of each clip counted in ``checks``: its z's rolled out again from the
        reset seeds ``resets``. Checks filter no caption (the agreeing resets did that); they rank the clips a
        prompt pools, since a clip captioned alike from two starts may still do something else from a third (of
        the walker's six clips pooled for "stand up", the typical one stood from 2 of 10 fresh starts, another
        from 8)."""
        if self.kind != "behaviours":
            raise ValueError(f"only a behaviours library's clips can be checked, not a {self.kind} library's")
        for run in checks:
            if len(run.z) != len(self.source_z) or not np.array_equal(run.z.astype(np.float16),
                                                                       self.source_z.astype(np.float16)):
                raise ValueError("check rollouts must be of the library's z's, in its order")
        dt = control_dt(self.domain) * self.meta["behaviours"]["stride"]
        earned = [[_earned(self.domain, q, dt) for q in run.qpos] for run in checks]
        counts = [np.array([sum(self.captions[i] in run[c] for run in earned) for i in ids], np.uint8)
                  for c, ids in enumerate(self.clip_captions)]
        meta = {**self.meta, "checks": {"resets": [int(r) for r in resets],
                                        "source": "the clips' z's rolled out again from these resets; each caption "
                                                  "counts the rollouts that earned it too"}}
        return replace(self, meta=meta, caption_checks=counts)

    def save(self, folder: str | Path) -> Path:
        caps, cap_off = _csr([c.tolist() for c in self.clip_captions])
        labs, lab_off = _csr([[LABELS.index(x) for x in ls] for ls in self.clip_labels])
        tensors = {"embeddings": self.embeddings.astype(np.float16), "captions": caps, "caption_offsets": cap_off,
                   "labels": labs, "label_offsets": lab_off, "features": self.features, "mean_b": self.mean_b,
                   "source_z": self.source_z.astype(np.float16)}
        if self.clip_rows is not None:
            tensors["rows"], tensors["row_offsets"] = _csr([r.tolist() for r in self.clip_rows])
        if self.caption_checks is not None:
            tensors["caption_checks"] = np.concatenate([np.zeros(0, np.uint8), *self.caption_checks])
        if self.shown is not None:
            tensors["shown"] = self.shown.astype(np.float16)
            tensors["shown_states"] = self.shown_states.astype(np.float16)
        meta = {**self.meta, "labels": list(LABELS), "feature_names": [f.name for f in fields(Clip)],
                "clips": len(self.clip_captions)}
        return save_table_folder(folder, META_FILE, TENSORS_FILE, tensors, meta)

    @classmethod
    def load(cls, folder: str | Path, grounding_folder: str | Path | None = None,
             expected_domain: str | None = None) -> CaptionLibrary:
        """Load and verify: the tensors' checksum, and (given ``grounding_folder``) that the library was cut
        from that very grounding set."""
        meta, t = read_table_folder(folder, META_FILE, TENSORS_FILE, fmt=FORMAT, version=VERSION,
                                    what="caption library", error=LanguageError, expected_domain=expected_domain,
                                    hint=f"make one with `rlzero caption --domain {expected_domain or 'DOMAIN'} "
                                         "--publish`")
        if grounding_folder is not None and meta.get("kind") == "grounding":
            g_meta = json.loads((Path(grounding_folder) / GROUNDING_META).read_text())
            if g_meta["sha256"] != meta["grounding_sha256"]:
                raise LanguageError(f"{folder} was cut from another grounding set than {grounding_folder}; "
                                    f"remake it with `rlzero caption --domain {meta['domain']} --publish`")

        def split(key: str, offsets: str | None = None) -> list[np.ndarray]:
            flat, off = t[key], t[offsets or key.rstrip("s") + "_offsets"]
            return [flat[a:b] for a, b in zip(off[:-1], off[1:])]

        labels = [[meta["labels"][i] for i in ids] for ids in split("labels")]
        checks = split("caption_checks", "caption_offsets") if "caption_checks" in t else None
        return cls(meta["domain"], meta["kind"], meta["captions"], t["embeddings"].astype(np.float32),
                   split("captions"), labels, t["features"], t["mean_b"], t["source_z"].astype(np.float32), meta,
                   clip_rows=split("rows") if "rows" in t else None,
                   shown=t["shown"].astype(np.float32) if "shown" in t else None,
                   shown_states=t["shown_states"].astype(np.float32) if "shown_states" in t else None,
                   caption_checks=checks)

    def resets(self) -> np.ndarray:
        """Per clip, how many rollouts its captions were agreed on. The kept clips' counts are stored as runs
        ([clips, resets], ...), or as one count for all of them."""
        kept = self.meta.get("kept", {})
        runs = kept.get("resets", 1)
        head = np.repeat([r for _, r in runs], [n for n, _ in runs]) if isinstance(runs, list) else \
            np.full(kept.get("clips", 0), runs)
        tail = np.full(len(self.clip_captions) - len(head), self.meta.get("resets", 1))
        return np.concatenate([head, tail]).astype(np.int64)

    def absent_phrases(self) -> list[str]:
        """The phrasings of every label the domain's vocabulary has and no clip here earned: what a prompt can
        ask for that this library cannot replay (no walker clip runs). A label counts as earned where a clip
        holding it kept a caption of it: the resets a clip was rolled out from may not agree on every label."""
        noun = describe.NOUNS[self.domain]
        held = {label for labels, ids in zip(self.clip_labels, self.clip_captions) for label in labels
                if any(p.format(body=noun) in self.captions[i] for i in ids for p in describe.PHRASES[label])}
        return [p.format(body=noun) for label in describe.vocabulary(self.domain) if label not in held
                for p in describe.PHRASES[label]]

    def match(self, prompt: np.ndarray, absent: tuple[list[str], np.ndarray] | None = None,
              sides: Sequence[Side] = ()) -> Match:
        """The clips whose best caption is closest to the unit prompt embedding ``prompt``. Of clips that score
        alike, those whose captions more resets agreed on come first (then the first made): a pool of equally
        captioned clips should hold the ones seen to do it from more starts. ``sides``: the sides the prompt's
        words name (:func:`rlzero.language.sides.named`); where the best clip does a behaviour of a side's
        family (it lies, travels, stands, raises an arm or holds a posture), the match is made again over the
        clips of the named side, if any (each group narrows what the ones before it left).
        ``absent``: :meth:`absent_phrases` and their embeddings; where one is nearer the prompt than every
        caption (and near enough to be what it asks for), the match says so. With checks (:meth:`with_checks`),
        each pooled clip's ``steady`` counts the check rollouts that earned its caption nearest the prompt."""
        prompt = np.asarray(prompt, np.float32)
        cos = self.embeddings @ prompt
        per_clip = np.array([cos[c].max() if len(c) else -1.0 for c in self.clip_captions])
        resets = self.resets()
        keep = np.ones(len(per_clip), bool)
        captioned = np.array([len(c) > 0 for c in self.clip_captions])  # a side never narrows to clips with no words
        chosen, scores = _pool(per_clip, resets, keep)
        kept_to: list[tuple[str, ...]] = []
        for side in sides:
            if side.family.intersection(self.clip_labels[chosen[0]]):
                narrowed = keep & captioned & np.array([bool(side.labels.intersection(labels))
                                                        for labels in self.clip_labels])
                if narrowed.any():
                    keep = narrowed
                    kept_to.append(tuple(sorted(side.labels)))
        if not keep.all():
            chosen, scores = _pool(per_clip, resets, keep)
        held = np.zeros(len(cos), bool)
        for c in np.flatnonzero(keep):
            held[self.clip_captions[c]] = True
        best = np.argsort(-np.where(held, cos, -2.0), kind="stable")[:5]
        missing = None
        if absent is not None and absent[0]:
            phrases, embedded = absent
            far = embedded @ prompt
            if far.max() > max(scores.max(), UNKNOWN_PROMPT):
                missing = (phrases[int(np.argmax(far))], float(far.max()))
        steady = None if self.caption_checks is None else \
            np.array([int(self.caption_checks[c][np.argmax(cos[self.clip_captions[c]])]) for c in chosen])
        return Match(chosen, scores, [(self.captions[i], float(cos[i])) for i in best], missing, tuple(kept_to),
                     steady)

    def typical(self, clips: np.ndarray) -> int:
        """The clip of ``clips`` whose behaviour is most like theirs together: the highest cosine between its
        mean B and the mean of their unit mean B's. Clips that match a prompt equally well (walker's "stand
        up" ties seven clips captioned alike) differ in how well they do it (stand returns 618-923 over
        3 episodes); the typical one keeps an outlier, such as a frozen stance, from being replayed."""
        unit = self.mean_b[clips] / np.linalg.norm(self.mean_b[clips], axis=1, keepdims=True)
        return int(clips[int(np.argmax(unit @ unit.mean(0)))])

    def closed_form(self, clips: np.ndarray) -> np.ndarray:
        """z imitating the union of ``clips``' states: normalise(mean B), from the stored per-clip means
        (clips of one library hold equally many states, up to a row at a window's edge)."""
        return z_from_weighted_b(torch.from_numpy(self.mean_b[clips]), torch.ones(len(clips))).numpy()

    def pairs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(caption embedding, clip's closed-form z, clip id) for every caption of every clip: the mapper's
        data, as the paper's (a rollout's embedding and the z that imitates it)."""
        ids = np.concatenate(self.clip_captions)
        clip = np.repeat(np.arange(len(self.clip_captions)), [len(c) for c in self.clip_captions])
        z = project_z(torch.from_numpy(self.mean_b)).numpy()  # each clip's own closed form
        return self.embeddings[ids], z[clip], clip
