"""Re-score recorded language results under today's checks, from the features they stored: no rollout.

A check corrected after a set was run (session 45: the arm and leg checks ask the torso upright) changes what
its episodes were worth; a result holds its first episode's clip features, and since session 45 the others'
(``episode_features``), so its score under the new check is exact. A cell of several episodes recorded before
that is skipped and counted as such, not guessed at.

    python benchmarks/language_rescore.py FILE.json [FILE.json ...] [--name language_rescore]
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

from _results import write_results
from language import RESULTS, Check, prompts

from rlzero.language.features import Clip


def rescore(path: Path, checks: dict[tuple[str, str], Check]) -> dict[str, dict]:
    """Per domain and route: episodes, passes as recorded, passes under ``checks`` ((domain, prompt) -> today's
    check), and the prompts that changed."""
    out: dict[str, dict] = {}
    for domain, table in json.loads(path.read_text())["results"].items():
        for row in table["rows"]:
            check = checks.get((domain, row["prompt"]))
            if check is None:
                raise ValueError(f"{path}: {domain} prompt {row['prompt']!r} is not in benchmarks/language.py")
            for route, res in row.items():
                if not isinstance(res, dict) or "features" not in res:
                    continue
                cell = out.setdefault(f"{domain}/{route}", {"episodes": 0, "recorded": 0.0, "now": 0.0,
                                                            "skipped": 0, "changed": []})
                clips = [res["features"]] + res.get("episode_features", [])
                if len(clips) != res["episodes"]:
                    cell["skipped"] += res["episodes"]
                    continue
                now = float(sum(check(Clip(**f)) for f in clips))
                cell["episodes"] += len(clips)
                cell["recorded"] += res["success"] * len(clips)
                cell["now"] += now
                now /= len(clips)
                if now != res["success"]:
                    cell["changed"].append(f"{row['prompt']}: {res['success']:.2f} -> {now:.2f}")
    return out


def run_name(path: Path) -> str:
    """A set's run: its result files differ only in the benchmark seed (``..._seed216510.json``)."""
    return re.sub(r"_seed\d+$", "", str(path.with_suffix("")))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("files", nargs="+", type=Path)
    p.add_argument("--out", default=str(RESULTS))
    p.add_argument("--name", default="language_rescore")
    a = p.parse_args()
    checks = {(p.domain, p.text): p.check for p in prompts()}
    result = {str(f): rescore(f, checks) for f in a.files}
    runs: dict[tuple[str, str], list[float]] = {}
    for f, cells in result.items():
        for key, c in cells.items():
            t = runs.setdefault((run_name(Path(f)), key), [0, 0.0, 0.0, 0])
            t[0] += c["episodes"]
            t[1] += c["recorded"]
            t[2] += c["now"]
            t[3] += c["skipped"]
    lines = ["| run (its seeds' files) | domain / route | episodes | passed as recorded | under today's checks | "
             "skipped (no features) |", "|---|---|---|---|---|---|"]
    lines += [f"| {r} | {k} | {n} | {x:.0f} ({x / max(n, 1):.0%}) | {w:.0f} ({w / max(n, 1):.0%}) | {sk} |"
              for (r, k), (n, x, w, sk) in runs.items()]
    changed = [f"- {f}, {k}: {x}" for f, cells in result.items() for k, c in cells.items() for x in c["changed"]]
    text = ("# Language results re-scored under today's checks\n\n" + f"{len(a.files)} files.\n\n"
            + "\n".join(lines) + "\n\nChanged episodes:\n" + ("\n".join(changed) or "none") + "\n")
    write_results(Path(a.out), a.name, {"files": result, "runs": {f"{r} {k}": v for (r, k), v in runs.items()}},
                  text)


if __name__ == "__main__":
    main()
