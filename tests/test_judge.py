"""The LLM judge against a real local HTTP endpoint that checks every request and answers deterministically.

The fake judge prefers the video whose first frame is brighter, so each test knows the right winner and
can check that the randomised A/B order is undone.
"""

from __future__ import annotations

import base64
import json
import math
import socket
import threading
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, HTTPServer

import imageio.v3 as iio
import numpy as np
import pytest

from rlzero.evaluate.judge import (Judge, JudgeAuthError, JudgeConfig, JudgeConfigError, JudgeError, parse_answer,
                                   subsample, wilson_interval, win_rate)

KEY, MODEL, TASK = "test-key", "fake-judge", "Walk like a human"
ENV_VARS = ("RLZERO_JUDGE_BASE_URL", "RLZERO_JUDGE_MODEL", "RLZERO_JUDGE_API_KEY", "OPENAI_BASE_URL", "OPENAI_API_KEY")


@dataclass
class FakeState:
    expected_images: int = 0
    script: list[str] = field(default_factory=list)  # per request: "ok", "500", "429", "garbage"
    requests: int = 0
    errors: list[str] = field(default_factory=list)


def _decode(part: dict) -> np.ndarray:
    url = part["image_url"]["url"]
    assert url.startswith("data:image/png;base64,")
    return iio.imread(base64.b64decode(url.split(",", 1)[1]), extension=".png")


def _check_and_pick(state: FakeState, path: str, headers, body: dict) -> tuple[int, str]:
    """(status, reply text); records a failed check and answers 400 so the test sees it."""
    if path != "/v1/chat/completions":
        return 404, f"bad path {path}"
    if headers.get("Authorization") != f"Bearer {KEY}":
        return 401, "invalid api key"
    problems = []
    if body.get("model") != MODEL:
        problems.append(f"model {body.get('model')!r}")
    system, user = body["messages"]
    if TASK not in system["content"]:
        problems.append("task missing from the prompt")
    images, current, labels = {}, None, []
    for part in user["content"]:
        if part["type"] == "text":
            current = part["text"]
            labels.append(current)
        else:
            images.setdefault(current, []).append(_decode(part))
    n = sum(len(v) for v in images.values())
    if n != state.expected_images:
        problems.append(f"{n} images, expected {state.expected_images}")
    if any(img.shape != (256, 256, 3) for v in images.values() for img in v):
        problems.append("an image is not 256x256x3")
    if "Video A" not in images or "Video B" not in images or "'A' or 'B'" not in labels[-1]:
        problems.append(f"unexpected layout {labels}")
    if problems:
        state.errors += problems
        return 400, "; ".join(problems)
    brighter = "A" if images["Video A"][0].mean() > images["Video B"][0].mean() else "B"
    return 200, f"Comparison: one video is brighter.\nBetter explained by summarization: **{brighter}**"


@pytest.fixture
def endpoint():
    state = FakeState()

    class Handler(BaseHTTPRequestHandler):
        def do_POST(self) -> None:
            state.requests += 1
            body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
            status, text = _check_and_pick(state, self.path, self.headers, body)
            action = state.script.pop(0) if state.script else "ok"
            if status == 200 and action in ("500", "429"):
                status, text = int(action), "try again"
            elif status == 200 and action == "garbage":
                text = "Both videos are lovely."
            reply = {"choices": [{"message": {"role": "assistant", "content": text}}]} if status == 200 else {
                "error": {"message": text}}
            data = json.dumps(reply).encode()
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            self.end_headers()
            self.wfile.write(data)

        def log_message(self, *args) -> None:
            pass

    server = HTTPServer(("127.0.0.1", 0), Handler)
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/v1", state
    server.shutdown()
    server.server_close()


def video(brightness: int, steps: int) -> np.ndarray:
    return np.full((steps, 64, 64, 3), brightness, np.uint8)


def make_judge(base_url: str, sleeps: list[float] | None = None, **kw) -> Judge:
    cfg = JudgeConfig(base_url=base_url, model=MODEL, api_key=kw.pop("api_key", KEY), backoff_s=0.01, **kw)
    return Judge(cfg, sleep=(sleeps.append if sleeps is not None else lambda s: None))


def test_winner_is_unrandomised_over_seeds(endpoint):
    url, state = endpoint
    judge = make_judge(url)
    state.expected_images = 2 * math.ceil(100 / 8)
    shown = set()
    for seed in range(8):
        good_first = judge.compare(TASK, video(200, 100), video(30, 100), seed=seed)
        good_second = judge.compare(TASK, video(30, 100), video(200, 100), seed=seed)
        assert good_first.first_wins and not good_second.first_wins
        assert good_first.first_shown_as == good_second.first_shown_as  # the order depends on the seed only
        shown.add(good_first.first_shown_as)
    assert shown == {"A", "B"}, "the order was never randomised"
    state.expected_images = 2 * 64  # 600 steps -> 75 subsampled frames, capped at 64
    assert judge.compare(TASK, video(200, 600), video(30, 600), seed=0).first_wins
    assert state.errors == [] and state.requests == 17


def test_cross_embodied_prompt_sends_the_reference(endpoint):
    url, state = endpoint
    state.expected_images = 3 * 2
    verdict = make_judge(url).compare(TASK, video(10, 9), video(250, 9), seed=1, reference=video(90, 16))
    assert not verdict.first_wins and state.errors == []


def test_cache_hit_sends_no_request(endpoint, tmp_path):
    url, state = endpoint
    state.expected_images = 2 * 2
    first = make_judge(url, cache_dir=tmp_path).compare(TASK, video(200, 16), video(30, 16), seed=3)
    assert not first.cached and state.requests == 1
    again = make_judge(url, cache_dir=tmp_path)  # a fresh judge: the cache is on disk
    hit = again.compare(TASK, video(200, 16), video(30, 16), seed=3)
    assert hit.cached and hit.first_wins and again.requests_made == 0 and state.requests == 1
    assert [p.suffix for p in tmp_path.iterdir()] == [".json"]  # no temporary file left behind
    again.compare(TASK, video(200, 16), video(31, 16), seed=3)  # different request, new call
    assert state.requests == 2


def test_retries_server_errors_then_succeeds(endpoint):
    url, state = endpoint
    state.expected_images, state.script = 2, ["500", "429"]
    sleeps: list[float] = []
    assert make_judge(url, sleeps).compare(TASK, video(200, 8), video(30, 8), seed=0).first_wins
    assert state.requests == 3 and sleeps == [0.01, 0.02]  # exponential backoff


def test_gives_up_after_max_retries(endpoint):
    url, state = endpoint
    state.expected_images, state.script = 2, ["500"] * 5
    with pytest.raises(JudgeError, match="failed 3 times.*HTTP 500"):
        make_judge(url, max_retries=2).compare(TASK, video(200, 8), video(30, 8), seed=0)
    assert state.requests == 3


def test_connection_errors_are_retried_then_reported():
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sleeps: list[float] = []
    with pytest.raises(JudgeError, match="failed 2 times"):
        make_judge(f"http://127.0.0.1:{port}/v1", sleeps, max_retries=1).compare(TASK, video(1, 8), video(2, 8), seed=0)
    assert sleeps == [0.01]


def test_bad_key_is_a_clear_error(endpoint):
    url, state = endpoint
    with pytest.raises(JudgeAuthError, match="401.*API key was rejected.*RLZERO_JUDGE_API_KEY"):
        make_judge(url, api_key="wrong").compare(TASK, video(200, 8), video(30, 8), seed=0)
    assert state.requests == 1  # not retried


def test_unparseable_answers_raise_after_retries(endpoint):
    url, state = endpoint
    state.expected_images, state.script = 2, ["garbage"] * 3
    with pytest.raises(JudgeError, match="neither video A nor B in 3 replies.*lovely"):
        make_judge(url, parse_retries=2).compare(TASK, video(200, 8), video(30, 8), seed=0)
    state.script = ["garbage"]
    assert make_judge(url, parse_retries=1).compare(TASK, video(200, 8), video(30, 8), seed=0).first_wins
    assert state.requests == 5


@pytest.mark.parametrize("text, letter", [
    ("A", "A"), ("b", "B"), ("Video A", "A"), ("**B**", "B"), ("Answer: B", "B"), ("'A'", "A"),
    ("Comparison: Video A is better than video B at walking.\nBetter explained by summarization: B", "B"),
    ("Comparison: both walk.\nBetter matches the original video: <'A'>", "A"),
    ("Comparison: B falls over, A walks.\n\n**A**", "A"),
    ("Both videos are equally good.", None), ("A or B", None), ("", None), ("Answer: neither", None),
])
def test_parse_answer(text, letter):
    assert parse_answer(text) == letter


def test_missing_configuration_names_the_env_vars(monkeypatch):
    for var in ENV_VARS:
        monkeypatch.delenv(var, raising=False)
    with pytest.raises(JudgeConfigError, match="RLZERO_JUDGE_BASE_URL.*RLZERO_JUDGE_API_KEY.*OPENAI_API_KEY"):
        Judge()
    monkeypatch.setenv("OPENAI_API_KEY", "sk-x")
    cfg = JudgeConfig.from_env()
    assert (cfg.base_url, cfg.model, cfg.api_key) == ("https://api.openai.com/v1", "gpt-4o", "sk-x")
    monkeypatch.setenv("RLZERO_JUDGE_BASE_URL", "http://localhost:9/v1/")
    monkeypatch.setenv("RLZERO_JUDGE_MODEL", "m")
    monkeypatch.setenv("RLZERO_JUDGE_API_KEY", "k")
    cfg = JudgeConfig.from_env()
    assert (cfg.base_url, cfg.model, cfg.api_key) == ("http://localhost:9/v1", "m", "k")
    assert JudgeConfig.from_env(model="other").model == "other"


def test_wilson_interval_known_values():
    rate, low, high = win_rate([True] * 8 + [False] * 2)
    assert rate == 0.8 and low == pytest.approx(0.4902, abs=1e-4) and high == pytest.approx(0.9433, abs=1e-4)
    assert wilson_interval(0, 5) == pytest.approx((0.0, 0.4345), abs=1e-4)
    assert wilson_interval(5, 5) == pytest.approx((0.5655, 1.0), abs=1e-4)
    with pytest.raises(ValueError):
        win_rate([])


def test_subsample_strides_caps_and_resizes():
    frames = np.arange(600, dtype=np.uint8)[:, None, None, None].repeat(64, 1).repeat(64, 2).repeat(3, 3)
    out = subsample(frames)
    assert out.shape == (64, 256, 256, 3) and list(out[:3, 0, 0, 0]) == [0, 8, 16]
    grad = np.arange(64, dtype=np.uint8)[None, None, :, None].repeat(64, 1).repeat(3, 3)
    assert list(subsample(grad)[0, 0, :8, 0]) == [0, 0, 0, 0, 1, 1, 1, 1]  # nearest neighbour, 4x
