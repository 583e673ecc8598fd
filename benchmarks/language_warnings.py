"""Does the missing-behaviour warning of a text prompt tell a user when the answer will fail?

A prompt nearer a phrasing that no clip of the domain's library earned than to any caption it holds is
warned that the library cannot do it (:meth:`rlzero.language.library.CaptionLibrary.match`). This reads
result files of ``benchmarks/language.py`` (behaviours route), recomputes each prompt's warning with the
committed libraries, and compares the success of warned and unwarned prompts. Pass only result files made
with the committed libraries, or the warning is judged against another library's outcomes.

    python benchmarks/language_warnings.py --results 'benchmarks/results/session40/L_C_ho1*_seed*.json' ...
"""

from __future__ import annotations

import argparse
import glob
import json
import sys
from pathlib import Path

import numpy as np
from _results import write_results

from rlzero.envs import DOMAINS
from rlzero.pipeline import RLZero

RESULTS = Path(__file__).resolve().parent / "results"


def outcomes(files: list[str], domain: str) -> dict[tuple[str, str], list[float]]:
    """(split, prompt) -> the behaviours route's success in each file that holds it."""
    out: dict[tuple[str, str], list[float]] = {}
    for f in files:
        results = json.loads(Path(f).read_text())["results"]
        for row in results.get(domain, {}).get("rows", []):
            if "behaviours" in row:
                out.setdefault((row["split"], row["prompt"]), []).append(row["behaviours"]["success"])
    return out


def evaluate(domain: str, files: list[str]) -> dict:
    rz = RLZero.load(domain)
    library, absent = rz.library("behaviours"), rz.absent_phrases("behaviours")
    rows = []
    for (split, prompt), success in sorted(outcomes(files, domain).items()):
        missing = library.match(rz.embed_prompt(prompt), absent).missing
        rows.append({"split": split, "prompt": prompt, "success": float(np.mean(success)), "runs": len(success),
                     "missing": missing is not None})
    summary = {}
    for warned in (True, False):
        part = [r["success"] for r in rows if r["missing"] == warned]
        summary["warned" if warned else "not_warned"] = {"prompts": len(part),
                                                         "success": float(np.mean(part)) if part else None}
    return {"rows": rows, "summary": summary}


def _rate(success: float | None) -> str:
    return "-" if success is None else f"{success:.0%}"


def markdown(results: dict, command: str) -> str:
    lines = ["# The missing-behaviour warning against what the prompt then did", "", f"Command: `{command}`", "",
             "| domain | warned prompts | their success | other prompts | their success |", "|---|---|---|---|---|"]
    for d, r in results.items():
        w, n = r["summary"]["warned"], r["summary"]["not_warned"]
        lines.append(f"| {d} | {w['prompts']} | {_rate(w['success'])} | {n['prompts']} | {_rate(n['success'])} |")
    lines += ["", "Warned prompts:", ""]
    for d, r in results.items():
        lines += [f"- {d}, {x['split']}: \"{x['prompt']}\" ({x['success']:.0%})" for x in r["rows"] if x["missing"]]
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--results", nargs="+", required=True, help="globs of benchmarks/language.py result files")
    p.add_argument("--domains", nargs="+", default=list(DOMAINS))
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--name", default="language_warnings")
    args = p.parse_args()
    files = sorted({f for pattern in args.results for f in glob.glob(pattern)})
    if not files:
        raise SystemExit(f"no result files match {args.results}")
    results = {d: evaluate(d, files) for d in args.domains}
    results = {d: r for d, r in results.items() if r["rows"]}
    command = "python benchmarks/language_warnings.py " + " ".join(
        f"'{a}'" if "*" in a else a for a in sys.argv[1:])
    write_results(args.out, args.name, {"results": results, "files": files}, markdown(results, command))


if __name__ == "__main__":
    main()
