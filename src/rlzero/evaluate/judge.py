"""Multimodal-LLM judge for pairwise behaviour comparisons, with the paper's protocol (Appendix B).

Two rollout videos are subsampled (every 8th frame, the first 64 of those, 256x256), shown as "Video A"
and "Video B" in an order drawn per comparison from its seed (against anchoring bias), and the model is
asked which video the task description (or, for cross-embodied tasks, an original video) explains better.
The letter it answers is mapped back through the drawn order to which of the two inputs won.

Any OpenAI-compatible ``POST {base_url}/chat/completions`` endpoint works. Answers are cached on disk by
a hash of the full request, so re-running an evaluation never pays twice for a comparison, and transient
failures (HTTP 429/5xx, connection errors, timeouts) are retried with exponential backoff.
"""

from __future__ import annotations

import base64
import hashlib
import http.client
import json
import math
import os
import random
import re
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import imageio.v3 as iio
import numpy as np

from ..files import atomic_write_text

OPENAI_BASE_URL = "https://api.openai.com/v1"
DEFAULT_MODEL = "gpt-4o"  # the paper's judge

PROMPT_INSTRUCTIONS = (
    "FIRST provide a one-sentence comparison of the two videos and explain which you feel the given "
    "summarization explains better. SECOND, on a new line, state only 'A' or 'B' to indicate which video is "
    "better explained by the given summarization. Your response should use the format:\n"
    "Comparison: <one-sentence comparison and explanation>\n"
    "Better explained by summarization: <'A' or 'B'>"
)
VIDEO_INSTRUCTIONS = (
    "FIRST provide a one-sentence comparison of the two videos and explain which you feel matches the "
    "behavior shown in original video better. SECOND, on a new line, state only 'A' or 'B' to indicate which "
    "video is better aligned to the task demonstrated in the original video. Your response should use the "
    "format:\n"
    "Comparison: <one-sentence comparison and explanation>\n"
    "Better matches the original video: <'A' or 'B'>"
)


class JudgeError(RuntimeError):
    """The judge could not give a verdict; the message says what to fix."""


class JudgeConfigError(JudgeError):
    """No usable endpoint configuration."""


class JudgeAuthError(JudgeError):
    """The endpoint rejected the API key (HTTP 401/403)."""


@dataclass(frozen=True)
class JudgeConfig:
    """Where and how to ask. ``from_env`` fills what is not given from the environment."""

    base_url: str
    model: str = DEFAULT_MODEL
    api_key: str | None = None
    cache_dir: str | Path | None = None
    timeout_s: float = 120.0
    max_retries: int = 5  # transient HTTP/connection failures, per request
    parse_retries: int = 2  # extra requests when an answer names neither video
    backoff_s: float = 2.0  # first wait; doubles per retry
    max_backoff_s: float = 60.0
    temperature: float = 0.0
    stride: int = 8
    max_frames: int = 64
    size: int = 256

    @classmethod
    def from_env(cls, base_url: str | None = None, model: str | None = None, api_key: str | None = None,
                 **kwargs: Any) -> JudgeConfig:
        """Arguments first, then RLZERO_JUDGE_{BASE_URL,MODEL,API_KEY}, then OPENAI_{BASE_URL,API_KEY}.

        With only an API key set, the base URL is OpenAI's; a custom base URL may need no key (a local server).
        """
        env = os.environ.get
        api_key = api_key or env("RLZERO_JUDGE_API_KEY") or env("OPENAI_API_KEY") or None
        base_url = base_url or env("RLZERO_JUDGE_BASE_URL") or env("OPENAI_BASE_URL") or (
            OPENAI_BASE_URL if api_key else None)
        if not base_url:
            raise JudgeConfigError(
                "no judge endpoint configured: set RLZERO_JUDGE_BASE_URL (an OpenAI-compatible server, e.g. "
                "http://localhost:8000/v1) and, if it needs one, RLZERO_JUDGE_API_KEY; or set OPENAI_API_KEY "
                "(and optionally OPENAI_BASE_URL); RLZERO_JUDGE_MODEL picks the model (default gpt-4o)")
        if base_url.rstrip("/") == OPENAI_BASE_URL and not api_key:
            raise JudgeConfigError("the OpenAI endpoint needs a key: set RLZERO_JUDGE_API_KEY or OPENAI_API_KEY")
        return cls(base_url=base_url.rstrip("/"), model=model or env("RLZERO_JUDGE_MODEL") or DEFAULT_MODEL,
                   api_key=api_key, **kwargs)


@dataclass(frozen=True)
class Verdict:
    """One comparison: ``first_wins`` refers to the order the caller passed, not the order shown."""

    first_wins: bool
    letter: str  # what the judge answered, in the shown order
    first_shown_as: str  # "A" or "B"
    text: str
    cached: bool


def subsample(frames: np.ndarray, *, stride: int = 8, max_frames: int = 64, size: int = 256) -> np.ndarray:
    """Every ``stride``-th frame, the first ``max_frames`` of them, resized (nearest) to ``size`` x ``size``."""
    frames = np.asarray(frames)
    if frames.ndim != 4 or frames.shape[-1] != 3 or frames.dtype != np.uint8 or len(frames) == 0:
        raise ValueError(f"expected a non-empty uint8 video (T, H, W, 3), got {frames.dtype} {frames.shape}")
    picked = frames[::stride][:max_frames]
    h, w = picked.shape[1:3]
    rows = np.arange(size) * h // size
    cols = np.arange(size) * w // size
    return picked[:, rows][:, :, cols]


def _png_data_url(frame: np.ndarray) -> str:
    png = iio.imwrite("<bytes>", frame, extension=".png")
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _images(frames: np.ndarray) -> list[dict[str, Any]]:
    return [{"type": "image_url", "image_url": {"url": _png_data_url(f)}} for f in frames]


def _text(text: str) -> dict[str, str]:
    return {"type": "text", "text": text}


_LABELLED = re.compile(r"(?i:better[^:\n]*|answer|verdict|choice|winner|preferred)\s*[:=-]\s*(?i:video\s*)?([AB])\b")
_ALONE = re.compile(r"^(?:video\s*)?([AB])\s*[.!)]?$", re.IGNORECASE)


def parse_answer(text: str) -> str | None:
    """'A' or 'B' from a judge's reply, or None when it names neither unambiguously.

    A labelled answer ("Better explained by summarization: B", "Answer: Video A") wins, the last one if
    several; otherwise a reply or last line that is just the letter ("B", "Video A", "**B**").
    """
    clean = re.sub(r"[*_`'\"<>]", "", text)
    labelled = _LABELLED.findall(clean)
    if labelled:
        return labelled[-1].upper()
    lines = [ln.strip() for ln in clean.strip().splitlines() if ln.strip()]
    for candidate in (clean.strip(), lines[-1] if lines else ""):
        m = _ALONE.match(candidate)
        if m:
            return m.group(1).upper()
    return None


def wilson_interval(wins: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval (95% by default): sensible at 0/n and n/n, unlike the normal approximation."""
    if n <= 0:
        raise ValueError("a win rate needs at least one outcome")
    p = wins / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def win_rate(outcomes: Sequence[bool]) -> tuple[float, float, float]:
    """(rate, ci_low, ci_high) of a method's wins over comparisons, with a Wilson 95% interval."""
    wins, n = sum(bool(o) for o in outcomes), len(outcomes)
    low, high = wilson_interval(wins, n)
    return wins / n, low, high


class Judge:
    """Pairwise comparisons through one endpoint; see the module docstring for the protocol."""

    def __init__(self, config: JudgeConfig | None = None, *, sleep: Callable[[float], None] = time.sleep) -> None:
        self.config = config or JudgeConfig.from_env()
        self._sleep = sleep
        self.requests_made = 0  # HTTP requests sent (cache hits send none)

    def compare(self, description: str, first: np.ndarray, second: np.ndarray, *, seed: int,
                reference: np.ndarray | None = None) -> Verdict:
        """Which of two full-rate videos (T, H, W, 3) uint8 better shows ``description``.

        Only the first ``stride * max_frames`` frames are used, so render just those. With ``reference``
        (an original video, same subsampling), the cross-embodied prompt asks which video matches it.
        The shown order depends on ``seed`` and ``description``, so tasks sharing a seed are not shown alike.
        """
        cfg = self.config
        videos = [subsample(v, stride=cfg.stride, max_frames=cfg.max_frames, size=cfg.size) for v in (first, second)]
        swapped = random.Random(f"{seed}|{description}").random() < 0.5
        shown = videos[::-1] if swapped else videos
        content: list[dict[str, Any]] = []
        if reference is None:
            system = (f"For the given summarization: '{description}', which video is more aligned with the "
                      "summarization?")
            instructions = PROMPT_INSTRUCTIONS
        else:
            ref = subsample(reference, stride=cfg.stride, max_frames=cfg.max_frames, size=cfg.size)
            system = (f"For the original video ('{description}'), shown first, which of the following given videos "
                      "describe a behavior more similar to the original video?")
            content += [_text("Original video"), *_images(ref)]
            instructions = VIDEO_INSTRUCTIONS
        content += [_text("Video A"), *_images(shown[0]), _text("Video B"), *_images(shown[1]), _text(instructions)]
        payload = {"model": cfg.model, "temperature": cfg.temperature,
                   "messages": [{"role": "system", "content": system}, {"role": "user", "content": content}]}
        letter, text, cached = self._ask(payload)
        first_shown_as = "B" if swapped else "A"
        return Verdict(letter == first_shown_as, letter, first_shown_as, text, cached)

    def _cache_path(self, payload: dict[str, Any]) -> Path | None:
        if self.config.cache_dir is None:
            return None
        key = json.dumps({"base_url": self.config.base_url, "payload": payload}, sort_keys=True)
        return Path(self.config.cache_dir) / f"{hashlib.sha256(key.encode()).hexdigest()}.json"

    def _ask(self, payload: dict[str, Any]) -> tuple[str, str, bool]:
        path = self._cache_path(payload)
        if path is not None and path.exists():
            entry = json.loads(path.read_text())
            return entry["letter"], entry["text"], True
        texts = []
        for _ in range(1 + self.config.parse_retries):
            text = self._post(payload)
            letter = parse_answer(text)
            if letter is not None:
                if path is not None:
                    _write_atomic(path, {"letter": letter, "text": text, "model": self.config.model})
                return letter, text, False
            texts.append(text)
        raise JudgeError(f"the judge named neither video A nor B in {len(texts)} replies; last reply: {texts[-1]!r}")

    def _post(self, payload: dict[str, Any]) -> str:
        cfg = self.config
        url = f"{cfg.base_url}/chat/completions"
        headers = {"Content-Type": "application/json"}
        if cfg.api_key:
            headers["Authorization"] = f"Bearer {cfg.api_key}"
        body = json.dumps(payload).encode()
        for attempt in range(cfg.max_retries + 1):
            wait = min(cfg.max_backoff_s, cfg.backoff_s * 2 ** attempt)
            try:
                self.requests_made += 1
                req = urllib.request.Request(url, data=body, headers=headers, method="POST")
                with urllib.request.urlopen(req, timeout=cfg.timeout_s) as resp:
                    return _content_text(resp.read(), url)
            except urllib.error.HTTPError as e:
                detail = e.read()[:500].decode(errors="replace")
                if e.code in (401, 403):
                    raise JudgeAuthError(f"HTTP {e.code} from {url}: the API key was rejected; check "
                                         f"RLZERO_JUDGE_API_KEY (or OPENAI_API_KEY). Server said: {detail}") from e
                if e.code != 429 and e.code < 500:
                    raise JudgeError(f"HTTP {e.code} from {url} (not retried): {detail}") from e
                failure = f"HTTP {e.code}: {detail}"
                retry_after = e.headers.get("Retry-After", "")
                if retry_after.replace(".", "", 1).isdigit():
                    wait = min(cfg.max_backoff_s, max(wait, float(retry_after)))
            except (urllib.error.URLError, http.client.HTTPException, ConnectionError, TimeoutError) as e:
                failure = f"{type(e).__name__}: {getattr(e, 'reason', e)}"
            if attempt < cfg.max_retries:
                self._sleep(wait)
        raise JudgeError(f"{url} failed {cfg.max_retries + 1} times; last failure: {failure}")


def _content_text(raw: bytes, url: str) -> str:
    try:
        content = json.loads(raw)["choices"][0]["message"]["content"]
    except (ValueError, KeyError, IndexError, TypeError) as e:
        raise JudgeError(f"{url} returned no chat completion: {raw[:500]!r}") from e
    if isinstance(content, list):  # some servers return content parts
        content = "".join(p.get("text", "") for p in content if isinstance(p, dict))
    if not isinstance(content, str):
        raise JudgeError(f"{url} returned non-text content: {content!r:.500}")
    return content


def _write_atomic(path: Path, entry: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(entry))


__all__ = ["Judge", "JudgeAuthError", "JudgeConfig", "JudgeConfigError", "JudgeError", "Verdict", "parse_answer",
           "subsample", "wilson_interval", "win_rate"]
