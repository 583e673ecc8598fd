"""`rlzero verify`: every artefact under a folder checked against its checksums, damage named by file."""

from __future__ import annotations

import subprocess
import sys

from rlzero.bfm import FBConfig, FBModel
from rlzero.verify import verify


def test_verify_names_the_damaged_file_and_exits_2(tmp_path):
    model = FBModel(FBConfig(obs_dim=24, action_dim=6, z_dim=4, f_hidden=8, b_hidden=8, actor_hidden=8), "walker")
    good, bad = model.save(tmp_path / "a" / "bfm"), model.save(tmp_path / "b" / "bfm")
    assert [(f, problem) for f, _, problem in verify(tmp_path)] == [(good, ""), (bad, "")]
    weights = bad / "model.safetensors"
    data = bytearray(weights.read_bytes())
    data[len(data) // 2] ^= 0xFF
    weights.write_bytes(bytes(data))
    r = subprocess.run([sys.executable, "-m", "rlzero.cli", "verify", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stdout.splitlines()
    assert lines[0].startswith(f"ok   {good}: rlzero.fb of walker")
    assert lines[1].startswith(f"FAIL {bad}: {weights} is damaged or was replaced")
    r = subprocess.run([sys.executable, "-m", "rlzero.cli", "verify", str(tmp_path / "nothing")],
                       capture_output=True, text=True)
    assert (r.returncode, r.stderr) == (2, f"error: {tmp_path / 'nothing'} is not a folder\n")


def test_a_caption_library_cut_from_another_grounding_set_fails(tmp_path):
    import shutil

    from rlzero.artifacts import REPO_ARTIFACTS

    walker = tmp_path / "walker"
    for part in ("grounding", "language/grounding"):
        shutil.copytree(REPO_ARTIFACTS / "walker" / part, walker / part)
    library = walker / "language" / "grounding"
    assert {f: problem for f, _, problem in verify(tmp_path)}[library] == ""
    shutil.rmtree(walker / "grounding")
    shutil.copytree(REPO_ARTIFACTS / "stickman" / "grounding", walker / "grounding")  # a rebuilt set, in effect
    assert "was cut from another grounding set" in {f: problem for f, _, problem in verify(tmp_path)}[library]
