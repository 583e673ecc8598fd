"""The web page end to end: `rlzero serve` on the committed walker artefacts, driven by Debian's
Chromium (headless, through Playwright), plus the HTTP limits a browser cannot easily show."""

import http.client
import json
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path

import pytest
from playwright.sync_api import expect, sync_playwright

from rlzero.artifacts import REPO_ARTIFACTS


REFERENCE = REPO_ARTIFACTS / "walker" / "demo" / "reference.mp4"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    outputs = tmp_path_factory.mktemp("web-outputs")
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "rlzero.cli", "serve", "--port", str(port), "--domain", "walker",
                             "--max-upload-mb", "1", "--outputs", str(outputs)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    url = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 30
    while True:
        try:
            urllib.request.urlopen(url + "/api/domains", timeout=1)
            break
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                pytest.fail(f"rlzero serve did not start: {proc.communicate()[0]}")
            time.sleep(0.2)
    yield url, outputs
    workers = _children(proc.pid)
    proc.terminate()
    proc.wait(timeout=10)
    deadline = time.monotonic() + 10
    while _running(workers) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not _running(workers), f"the server's worker processes {_running(workers)} outlived it"


def _children(pid: int) -> list[int]:
    """The processes ``pid`` started (Linux /proc), here the server's pool workers."""
    return [int(c) for task in Path(f"/proc/{pid}/task").iterdir() for c in (task / "children").read_text().split()]


def _running(pids: list[int]) -> list[int]:
    """Those of ``pids`` still running (an exited orphan may stay a zombie until init reaps it)."""
    def state(pid: int) -> str:
        try:
            return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            return "gone"
    return [pid for pid in pids if state(pid) not in ("gone", "Z", "X")]


@pytest.fixture(scope="module")
def page(server):
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.fail("Debian's chromium is not installed; `make system` installs it")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, headless=True, args=CHROMIUM_ARGS)
        page = browser.new_page()
        page.goto(server[0])
        expect(page.locator("#domain option")).to_have_text(["walker"])
        yield page
        browser.close()


def test_video_upload_shows_three_videos_timings_and_return(server, page):
    url, outputs = server
    expect(page.locator("#person-label")).to_be_hidden()  # walker has no pose path: no "a person" box
    page.set_input_files("#video-file", str(REFERENCE))
    page.click("#video-go")
    expect(page.locator("#results")).to_be_visible(timeout=45_000)
    expect(page.locator("#error")).to_be_hidden()
    for video in ("#query-video", "#projected-video", "#behaviour-video"):  # served and decoded by the browser
        page.wait_for_function(f"document.querySelector('{video}').videoWidth > 0", timeout=10_000)
    page.wait_for_function("document.querySelector('#projection-image').naturalWidth > 0")
    stages = page.locator("#timings tbody tr").evaluate_all("rows => rows.map(r => r.dataset.stage)")
    assert {"load_video", "project", "imitate", "rollout"} <= set(stages)
    assert all(float(t) >= 0 for t in page.locator("#timings tbody td:last-child").all_inner_texts())
    assert page.inner_text("#return").endswith("on stand")
    assert 0 <= float(page.inner_text("#return").split()[0]) <= 1000
    assert page.inner_text("#query-caption") == "Query"
    summary_url = page.get_attribute("#summary-link", "href")
    summary = json.loads(urllib.request.urlopen(url + summary_url).read())
    assert summary["frames"] == 32 and summary["task"] == "stand"
    assert page.inner_text("#distinct") == f"{summary['distinct_states']} of 32 frames"
    assert page.locator("#warnings").is_hidden() == (not summary["warnings"])
    folder = outputs / summary_url.split("/")[2]
    assert {p.name for p in folder.iterdir()} >= {"behaviour.mp4", "query.mp4", "projected.mp4", "projection.png",
                                                  "z.safetensors", "summary.json"}


def test_non_video_and_broken_video_show_the_problem(page, tmp_path):
    notes = tmp_path / "notes.txt"
    notes.write_text("not a video")
    page.set_input_files("#video-file", str(notes))
    page.click("#video-go")
    expect(page.locator("#error")).to_contain_text("'notes.txt' is not a video")
    expect(page.locator("#results")).to_be_hidden()  # the previous test's answer is not left beside the error
    broken = tmp_path / "broken.mp4"
    broken.write_bytes(b"\0" * 2000)
    page.set_input_files("#video-file", str(broken))
    page.click("#video-go")
    expect(page.locator("#error")).to_contain_text("'broken.mp4' could not be decoded as a video", timeout=20_000)
    too_big = tmp_path / "big.mp4"
    too_big.write_bytes(b"\0" * 1_500_000)
    page.set_input_files("#video-file", str(too_big))
    page.click("#video-go")
    expect(page.locator("#error")).to_contain_text("big.mp4 is 1.5 MB; this server accepts videos up to 1 MB")


def test_prompt_shows_the_retrieved_clips_and_the_behaviour(page):
    page.fill("#prompt", "stand up")
    page.click("#prompt-go")
    expect(page.locator("#results")).to_be_visible(timeout=45_000)
    expect(page.locator("#error")).to_be_hidden()
    for video in ("#query-video", "#behaviour-video"):
        page.wait_for_function(f"document.querySelector('{video}').videoWidth > 0", timeout=10_000)
    assert page.inner_text("#query-caption") == 'Clips captioned "stand up"'
    assert page.locator("#projection-image").is_hidden()


def _post(url: str, path: str, body, headers: dict) -> tuple[int, dict]:
    host, port = url.removeprefix("http://").split(":")
    # a functional check, not a latency one: 4 prompts on 2 workers took over 30 s on a slow machine
    conn = http.client.HTTPConnection(host, int(port), timeout=120)
    conn.request("POST", path, body=body, headers=headers, encode_chunked="Content-Length" not in headers)
    response = conn.getresponse()
    return response.status, json.loads(response.read())


def test_upload_limits_and_bad_requests_over_http(server):
    url, outputs = server
    before = set(outputs.iterdir())
    declared = _post(url, "/api/video?domain=walker&filename=a.mp4", b"\0" * 1_200_000,
                     {"Content-Type": "video/mp4", "Content-Length": "1200000"})
    assert declared == (413, {"error": "'a.mp4' is 1.2 MB; this server accepts videos up to 1.0 MB "
                                       "(rlzero serve --max-upload-mb)"})
    status, answer = _post(url, "/api/video?domain=walker&filename=a.mp4", (b"\0" * 100_000 for _ in range(15)),
                           {"Content-Type": "video/mp4"})  # chunked: no declared size, cut off while streaming
    assert status == 413 and "larger than 1.0 MB" in answer["error"]
    status, answer = _post(url, "/api/video?domain=walker&filename=a.mp4", REFERENCE.read_bytes(),
                           {"Content-Type": "text/html", "Content-Length": str(REFERENCE.stat().st_size)})
    assert status == 400 and "text/html, which is not a video type" in answer["error"]
    status, answer = _post(url, "/api/video?domain=humanoidx&filename=a.mp4", b"x", {"Content-Length": "1"})
    assert status == 400 and answer["error"].startswith("unknown domain 'humanoidx'")
    status, answer = _post(url, "/api/video?domain=walker&encoder=pose&filename=a.mp4", b"x", {"Content-Length": "1"})
    assert status == 400 and "encoder 'pose' is not served for walker" in answer["error"]
    body = json.dumps({"domain": "walker", "prompt": "  "})
    status, answer = _post(url, "/api/prompt", body, {"Content-Type": "application/json",
                                                      "Content-Length": str(len(body))})
    assert status == 400 and "the prompt is empty" in answer["error"]
    assert set(outputs.iterdir()) == before  # refused requests leave no folders behind


def _form(name: str, data: bytes, content_type: str = "video/mp4") -> tuple[bytes, dict]:
    """A multipart/form-data body with one file field, as `curl -F video=@NAME` sends it."""
    boundary = "rlzeroBoundary7MA4YWxk"
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"video\"; filename=\"{name}\"\r\n"
            f"Content-Type: {content_type}\r\n\r\n").encode() + data + f"\r\n--{boundary}--\r\n".encode()
    return body, {"Content-Type": f"multipart/form-data; boundary={boundary}", "Content-Length": str(len(body))}


def test_multipart_uploads_work_like_raw_ones(server):
    url, outputs = server
    before = set(outputs.iterdir())
    status, answer = _post(url, "/api/video?domain=walker&task=stand", *_form("clip.mp4", REFERENCE.read_bytes()))
    assert status == 200, answer
    assert answer["frames"] == 32 and answer["task"] == "stand" and 0 <= answer["return"] <= 1000
    status, answer = _post(url, "/api/video?domain=walker", *_form("notes.txt", b"hello", "text/plain"))
    assert status == 400 and "'notes.txt' is not a video" in answer["error"]
    body, headers = _form("big.mp4", b"\0" * 1_200_000)
    status, answer = _post(url, "/api/video?domain=walker", body, headers)
    assert status == 413 and "up to 1.0 MB" in answer["error"]
    no_file = b"--b\r\nContent-Disposition: form-data; name=\"note\"\r\n\r\nhi\r\n--b--\r\n"
    status, answer = _post(url, "/api/video?domain=walker", no_file,
                           {"Content-Type": "multipart/form-data; boundary=b", "Content-Length": str(len(no_file))})
    assert status == 400 and "the form holds no file" in answer["error"]
    status, answer = _post(url, "/api/video?domain=walker", (c for c in [body[:100]]),
                           {"Content-Type": headers["Content-Type"]})  # chunked, no declared length
    assert status == 411 and "must declare its Content-Length" in answer["error"]
    assert len(set(outputs.iterdir()) - before) == 1  # only the accepted upload left a folder


def test_decoding_an_upload_caps_its_frames(tmp_path):
    import numpy as np

    from rlzero.evaluate.video import write_video
    from rlzero.web.uploads import UploadError, decode_video

    clip = write_video(tmp_path / "clip.mp4", np.zeros((12, 64, 64, 3), np.uint8), upscale=1)
    assert len(decode_video(clip, "clip.mp4", max_frames=12)) == 12
    big = write_video(tmp_path / "big.mp4", np.zeros((2, 720, 1280, 3), np.uint8), upscale=1)
    assert [f.shape for f in decode_video(big, "big.mp4", max_frames=2)] == [(360, 640, 3)] * 2  # shrunk as decoded
    with pytest.raises(UploadError, match="'clip.mp4' has more than 5 frames; send a short clip") as raised:
        decode_video(clip, "clip.mp4", max_frames=5)
    assert raised.value.status == 400


def test_service_keeps_only_the_newest_request_folders(tmp_path):
    import os

    from rlzero.web.service import Service

    (tmp_path / "notes").mkdir()  # not a request folder: never deleted
    service = Service(("walker",), tmp_path, keep_outputs=2, loader=lambda d: pytest.fail("nothing is loaded"))
    made = []
    for i in range(4):
        rid, folder = service.new_folder()
        os.utime(folder, ns=(i * 10**9, i * 10**9))  # distinct ages, whatever the clock's resolution
        made.append(folder)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["notes", made[2].name, made[3].name])
    assert Service(("walker",), tmp_path, keep_outputs=0).new_folder()[1].exists()
    assert len([p for p in tmp_path.iterdir()]) == 4


def test_error_messages_do_not_show_the_servers_folders(tmp_path):
    from rlzero.artifacts import artifacts_root
    from rlzero.web.app import public_message

    message = f"no caption library for walker at {artifacts_root() / 'walker' / 'language'}; see {tmp_path / 'x'}"
    assert public_message(message, tmp_path) == (
        "no caption library for walker at artifacts/walker/language; see outputs/x")


def test_service_loads_one_pipeline_per_domain_and_encoder(tmp_path):
    from rlzero.web.service import Service
    from rlzero.web.uploads import UploadError

    calls = []
    service = Service(("stickman",), tmp_path, loader=lambda d, encoder=None: calls.append((d, encoder)) or object())
    default, _ = service.pipeline("stickman")
    pose, _ = service.pipeline("stickman", "pose")
    assert service.pipeline("stickman", "pose")[0] is pose and default is not pose
    assert calls == [("stickman", None), ("stickman", "pose")]
    assert service.describe()[0]["encoders"] == ["state-cnn", "pose"]
    with pytest.raises(UploadError, match="encoder 'pixels' is not served for stickman"):
        service.check("stickman", None, "pixels")


def test_requests_run_in_parallel_workers_and_report_progress(server):
    from concurrent.futures import ThreadPoolExecutor

    url, outputs = server
    body = json.dumps({"domain": "walker", "prompt": "stand up"})
    headers = {"Content-Type": "application/json", "Content-Length": str(len(body))}
    ids = [f"{i:012x}" for i in range(0xABC000, 0xABC004)]
    with ThreadPoolExecutor(4) as pool:
        answers = list(pool.map(lambda rid: _post(url, f"/api/prompt?request_id={rid}", body, headers), ids))
    assert all(status == 200 for status, _ in answers)
    assert [a["id"] for _, a in answers] == ids
    assert len({a["worker"] for _, a in answers}) == 2  # both worker processes served requests
    with urllib.request.urlopen(f"{url}/api/domains") as response:
        (walker,) = [d for d in json.loads(response.read())["domains"] if d["name"] == "walker"]
    assert walker["loaded"] and walker["workers_loaded"] == 2
    with urllib.request.urlopen(f"{url}/api/progress/{ids[0]}") as response:
        assert json.loads(response.read())["stage"] == "done"
    with pytest.raises(urllib.error.HTTPError) as missing:
        urllib.request.urlopen(f"{url}/api/progress/ffffffffffff")
    assert missing.value.code == 404


def test_a_request_past_the_time_limit_is_stopped(tmp_path):
    from rlzero.web import workers

    config = workers.WorkerConfig(("walker",), tmp_path, 0, 16, time_limit=0.05)
    workers.start(config)
    (tmp_path / "r").mkdir()
    with pytest.raises(workers.RequestTimeout, match="longer than 0.05 s"):
        workers.work(workers.Job("r", tmp_path / "r", "walker", None, "prompt", "stand up"))


def test_a_timeout_a_library_wraps_in_its_own_error_is_still_a_timeout(tmp_path, monkeypatch):
    import time

    from rlzero.web import workers

    workers.start(workers.WorkerConfig(("walker",), tmp_path, 0, 16, time_limit=0.05))

    def wrapping_loader(domain: str, encoder: str | None = None):
        try:
            time.sleep(5)
        except workers.RequestTimeout as exc:  # as safetensors' loader turns it into its own error
            raise ValueError(f"unreadable file: {exc}") from None

    monkeypatch.setattr(workers._service, "_loader", wrapping_loader)
    (tmp_path / "r").mkdir()
    job = workers.Job("r", tmp_path / "r", "walker", None, "prompt", "stand up")
    with pytest.raises(workers.RequestTimeout, match="longer than 0.05 s"):
        workers.work(job)

    def broken_loader(domain: str, encoder: str | None = None):
        raise ValueError("a real error, before the limit")

    monkeypatch.setattr(workers._service, "_loader", broken_loader)
    with pytest.raises(ValueError, match="a real error"):
        workers.work(job)


def test_upload_errors_cross_back_from_a_worker_whole():
    import pickle

    from rlzero.web.uploads import UploadError

    again = pickle.loads(pickle.dumps(UploadError(413, "too big")))
    assert again.status == 413 and str(again) == "too big"
