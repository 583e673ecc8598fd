"""Load test of `rlzero serve` on loopback: 1, 4 and 16 concurrent clients posting the demo video.

The server runs as a user would start it (``rlzero serve --domain walker --workers W``). Every worker is
warmed first (one request each, not counted: a worker loads the artefacts on its first request). Then the
single-request latency (sequential requests, median), and for each client count C the same fixed number of
requests spread over C threads: p50 / p95 latency, errors, and the floor the issue sets,
p95 <= 4 x single x C / W.

    python benchmarks/load_test.py [--workers 2] [--requests 16]
"""

from __future__ import annotations

import argparse
import http.client
import json
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from rlzero.artifacts import REPO_ARTIFACTS
from rlzero.files import atomic_write_text

RESULTS = Path(__file__).parent / "results"
CLIP = REPO_ARTIFACTS / "walker" / "demo" / "reference.mp4"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def post_video(port: int, body: bytes) -> tuple[int, float]:
    """(status, seconds) of one video request."""
    start = time.perf_counter()
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=600)
    conn.request("POST", "/api/video?domain=walker&filename=reference.mp4", body,
                 {"Content-Type": "video/mp4", "Content-Length": str(len(body))})
    response = conn.getresponse()
    response.read()
    conn.close()
    return response.status, time.perf_counter() - start


def serve(workers: int, outputs: Path) -> tuple[subprocess.Popen, int]:
    port = _free_port()
    proc = subprocess.Popen([sys.executable, "-m", "rlzero.cli", "serve", "--domain", "walker", "--port", str(port),
                             "--workers", str(workers), "--max-queue", "64", "--outputs", str(outputs)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    deadline = time.monotonic() + 60
    while True:
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/api/domains", timeout=1)
            return proc, port
        except OSError:
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                raise RuntimeError("rlzero serve did not start")
            time.sleep(0.3)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--requests", type=int, default=16, help="requests per client count")
    p.add_argument("--clients", type=int, nargs="+", default=[1, 4, 16])
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args()
    body = CLIP.read_bytes()
    with tempfile.TemporaryDirectory() as tmp:
        proc, port = serve(args.workers, Path(tmp))
        try:
            with ThreadPoolExecutor(args.workers) as pool:  # warm every worker (artefacts load on first use)
                list(pool.map(lambda _: post_video(port, body), range(2 * args.workers)))
            single = [post_video(port, body)[1] for _ in range(5)]
            levels = {}
            for clients in args.clients:
                start = time.perf_counter()
                with ThreadPoolExecutor(clients) as pool:
                    answers = list(pool.map(lambda _: post_video(port, body), range(args.requests)))
                wall = time.perf_counter() - start
                seconds = np.array([s for _, s in answers])
                errors = sum(status != 200 for status, _ in answers)
                floor = 4 * float(np.median(single)) * clients / args.workers
                levels[clients] = {"p50_s": float(np.median(seconds)), "p95_s": float(np.percentile(seconds, 95)),
                                   "errors": int(errors), "wall_s": wall, "requests_per_s": args.requests / wall,
                                   "floor_p95_s": floor}
                print(f"{clients} clients: p50 {levels[clients]['p50_s']:.2f} s, p95 {levels[clients]['p95_s']:.2f} s, "
                      f"{errors} errors (floor {floor:.1f} s)", flush=True)
        finally:
            proc.terminate()
            proc.wait(timeout=30)
    result = {"workers": args.workers, "requests": args.requests, "single_s": float(np.median(single)),
              "single_all_s": single, "levels": levels,
              "command": f"python benchmarks/load_test.py --workers {args.workers} --requests {args.requests}"}
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "load_test.json", json.dumps(result, indent=1))
    lines = ["# Load test: `rlzero serve` on loopback", "", f"`{result['command']}`", "",
             f"Each request posts the walker demo clip (video -> project -> imitate -> 1000-step rollout -> videos). "
             f"{args.workers} worker processes on this machine's cores; single-request latency (sequential, median "
             f"of 5): {result['single_s']:.2f} s. Floor: p95 <= 4 x single x clients / workers.", "",
             "| clients | requests | p50 s | p95 s | errors | requests/s | floor p95 s | met |", "|---|---|---|---|---|---|---|---|"]
    for clients, lv in levels.items():
        met = lv["errors"] == 0 and lv["p95_s"] <= lv["floor_p95_s"]
        lines.append(f"| {clients} | {args.requests} | {lv['p50_s']:.2f} | {lv['p95_s']:.2f} | {lv['errors']} | "
                     f"{lv['requests_per_s']:.2f} | {lv['floor_p95_s']:.1f} | {'yes' if met else 'no'} |")
    atomic_write_text(args.out / "load_test.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
