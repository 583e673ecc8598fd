"""``make demo``: RLZero's main job on the embedded default, offline, in about a minute on two cores.

A short reference video of the walker (shipped in artifacts/walker/demo/) is read by the committed state
encoder, its predicted states are imitated with the domain's default method and the committed FB model,
and pi_z is rolled out; the grounding set's nearest states make the projection picture. Written under
``--out``: the query and behaviour videos, the query-over-projection picture, z and summary.json with the
stage timings, similarities and the ground-truth return.

``--prompt TEXT`` runs the same job from a text prompt (imagine first); it needs a video model trained on
a video-language encoder's embeddings, and says what to pass where there is none.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from .artifacts import artifacts_root  # noqa: E402
from .pipeline import ArtefactError, RLZero, write_outputs  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("outputs/demo"))
    parser.add_argument("--domain", default="walker")
    parser.add_argument("--task", default="stand", help="task whose ground-truth return is reported")
    parser.add_argument("--prompt", help="a text prompt instead of the shipped reference video")
    args = parser.parse_args()
    video = artifacts_root() / args.domain / "demo" / "reference.mp4"
    try:
        rz = RLZero.load(args.domain)
        result = rz.from_prompt(args.prompt) if args.prompt else rz.from_video(video)
    except ArtefactError as exc:
        sys.exit(f"error: {exc}")
    summary = write_outputs(result, args.out, task=args.task, seed=0)
    print(json.dumps({k: summary[k] for k in ("domain", "frames", "timings_s", "task", "return")}, indent=2))
    print(f"mean similarity of the projection: {summary['similarity']['mean']:.3f}")
    print("wrote " + ", ".join(summary["outputs"].values()))


if __name__ == "__main__":
    main()
