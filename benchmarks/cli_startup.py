"""How long the ``rlzero`` command takes before it does anything: help, a subcommand's help, a bad argument;
with ``--requests``, also a whole cold request (the README's first prompt, outputs written).

A user's first minutes with the tool are ``--help``, mistyped options and a first prompt; tests call the CLI
many times too.
Each invocation runs as a fresh ``python -m rlzero.cli`` process (wall time, the file cache warm after a first
untimed run), ``--repeats`` times, on the machine as it is ("idle") and while ``--hogs`` processes spin on the
CPU ("busy"). With ``--baseline REF`` the same invocations of git revision REF (a temporary worktree) are
timed alternately with the working tree's, so both see the same machine.

    python benchmarks/cli_startup.py --baseline 2f9cc32
    python benchmarks/cli_startup.py --baseline 9bc5c78 --requests --repeats 3 --name cold_request

Writes benchmarks/results/<--name>.{json,md} (cli_startup by default).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _load import busy_cores
from _results import write_results

REPO = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).parent / "results"
INVOCATIONS = {
    "rlzero --help": (["--help"], 0),
    "rlzero prompt --help": (["prompt", "--help"], 0),
    "rlzero imitate clip.mp4 --domain nowhere (an error)": (["imitate", "clip.mp4", "--domain", "nowhere"], 2),
}
REQUESTS = {  # "{out}": a temporary output folder
    'rlzero prompt "stand up" --domain walker --task stand (a cold request)':
        (["prompt", "stand up", "--domain", "walker", "--task", "stand", "--out", "{out}"], 0),
}


def time_once(src: Path, argv: list[str], expected_rc: int) -> float:
    env = {**os.environ, "PYTHONPATH": str(src)}
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "rlzero.cli", *argv], env=env, cwd=REPO, capture_output=True)
    elapsed = time.perf_counter() - start
    if done.returncode != expected_rc:
        raise RuntimeError(f"{argv} under {src} exited {done.returncode}, expected {expected_rc}: "
                           f"{done.stderr.decode()[-500:]}")
    return elapsed


def time_all(trees: dict[str, Path], invocations: dict, repeats: int) -> dict[str, dict[str, float]]:
    """Median seconds per (invocation, tree); trees alternate within each repeat."""
    times: dict[str, dict[str, list[float]]] = {inv: {t: [] for t in trees} for inv in invocations}
    for inv, (argv, rc) in invocations.items():
        for src in trees.values():
            time_once(src, argv, rc)  # file cache
        for _ in range(repeats):
            for tree, src in trees.items():
                times[inv][tree].append(time_once(src, argv, rc))
    return {inv: {t: statistics.median(v) for t, v in per.items()} for inv, per in times.items()}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--baseline", help="a git revision to time beside the working tree")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--hogs", type=int, default=2)
    p.add_argument("--requests", action="store_true", help="also time a whole cold text request")
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--name", default="cli_startup", help="result file stem")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"working tree": REPO / "src"}
        if args.baseline:
            worktree = Path(tmp) / "baseline"
            subprocess.run(["git", "worktree", "add", "--detach", str(worktree), args.baseline], cwd=REPO, check=True,
                           capture_output=True)
            trees = {f"baseline {args.baseline}": worktree / "src", **trees}
        invocations = dict(INVOCATIONS)
        if args.requests:
            invocations.update({inv: ([a.replace("{out}", str(Path(tmp) / "out")) for a in argv], rc)
                                for inv, (argv, rc) in REQUESTS.items()})
        try:
            results = {}
            for condition in ("idle", "busy"):
                with busy_cores(args.hogs if condition == "busy" else 0):
                    timed = time_all(trees, invocations, args.repeats)
                    # read at the end: the 1-minute average lags, and at the start it shows the idle runs
                    results[condition] = {"load_average_1min": os.getloadavg()[0], **timed}
        finally:
            if args.baseline:
                subprocess.run(["git", "worktree", "remove", "--force", str(worktree)], cwd=REPO, check=True)
    write_results(args.out, args.name, {"trees": list(trees), "repeats": args.repeats, "hogs": args.hogs,
                                        "results": results}, markdown(results, list(trees), args))


def markdown(results: dict, trees: list[str], args: argparse.Namespace) -> str:
    command = ("python benchmarks/cli_startup.py" + (f" --baseline {args.baseline}" if args.baseline else "")
               + (" --requests" if args.requests else ""))
    lines = ["# Start-up of the `rlzero` command", "",
             f"`{command} --repeats {args.repeats} --hogs {args.hogs}`: median wall seconds of {args.repeats} fresh "
             f"`python -m rlzero.cli` processes per cell; busy = {args.hogs} processes spinning on the CPU.", "",
             "| condition | invocation | " + " | ".join(trees) + (" | ratio |" if len(trees) == 2 else ""),
             "|---|---|" + "---|" * (len(trees) + (len(trees) == 2))]
    for condition, per in results.items():
        for inv in [k for k in per if k != "load_average_1min"]:
            cells = [f"{per[inv][t]:.2f}" for t in trees]
            ratio = [f"{per[inv][trees[0]] / per[inv][trees[1]]:.1f}x"] if len(trees) == 2 else []
            lines.append(f"| {condition} (load {per['load_average_1min']:.1f}) | `{inv}` | " + " | ".join(cells + ratio)
                         + " |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
