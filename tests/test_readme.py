"""The README's "Use it" commands run as written, on the committed artefacts (the server excepted: it
would not return; tests/test_web.py drives it)."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def use_it_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Use it"):]
    block = re.search(r"```bash\n(.*?)```", section, re.S).group(1)
    lines = [line.split("  #")[0].strip() for line in block.splitlines()]
    return [line for line in lines if line and not line.startswith("rlzero serve")]


def test_the_readme_names_commands_to_run():
    assert len(use_it_commands()) >= 5


@pytest.mark.parametrize("command", use_it_commands())
def test_a_readme_command_runs_as_written(command, tmp_path):
    argv = shlex.split(command)
    assert argv[0] == "rlzero"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    r = subprocess.run([sys.executable, "-m", "rlzero.cli", *argv[1:]], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, f"{command}\n{r.stderr[-2000:]}"
