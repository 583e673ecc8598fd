"""The errors a user of `rlzero imitate / prompt / serve` meets: one line on stderr, exit code 2, naming
the problem and what to do (the command that makes a missing artefact, what a prompt needs)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rlzero.artifacts import REPO_ARTIFACTS
from rlzero.cli import app
from rlzero.pipeline import ArtefactError, RLZero

REFERENCE = str(REPO_ARTIFACTS / "walker" / "demo" / "reference.mp4")


def _run(*args: str):
    result = CliRunner().invoke(app, list(args))
    assert result.exit_code == 2, result.output
    assert result.stderr.startswith("error: ") and result.stderr.count("\n") == 1, result.stderr
    return result.stderr


@pytest.fixture
def no_artefacts(tmp_path, monkeypatch):
    monkeypatch.setenv("RLZERO_ARTIFACTS", str(tmp_path))
    return tmp_path


@pytest.fixture
def model_only(tmp_path, monkeypatch):
    """Artefacts with the walker FB model but no grounding set."""
    (tmp_path / "walker").mkdir()
    os.symlink(REPO_ARTIFACTS / "walker" / "bfm", tmp_path / "walker" / "bfm")
    monkeypatch.setenv("RLZERO_ARTIFACTS", str(tmp_path))
    return tmp_path


def test_ground_coverage_without_a_repertoire_says_how_to_make_one_before_any_work(model_only, tmp_path):
    err = _run("ground", "--domain", "walker", "--run", str(tmp_path / "run"), "--coverage", "5")
    assert "rlzero repertoire --domain DOMAIN --publish" in err and not (tmp_path / "run").exists()


def test_caption_with_repertoire_without_one_says_how_to_make_it_before_any_work(model_only, tmp_path):
    err = _run("caption", "--domain", "walker", "--run", str(tmp_path / "run"), "--with-repertoire")
    assert "`rlzero repertoire --domain walker --publish`" in err and not (tmp_path / "run").exists()


def test_caption_keep_refuses_a_missing_library_and_one_of_other_zs_before_any_work(tmp_path):
    err = _run("caption", "--domain", "walker", "--run", str(tmp_path / "run"), "--keep", str(tmp_path / "none"))
    assert "--keep: no caption library at" in err
    # the committed walker library holds the repertoire's z's too: without --with-repertoire it is no prefix
    err = _run("caption", "--domain", "walker", "--run", str(tmp_path / "run"), "--out", str(tmp_path / "out"),
               "--keep", str(REPO_ARTIFACTS / "walker" / "language" / "behaviours"))
    assert "other z's than the first 1824" in err and not (tmp_path / "run").exists()


def test_caption_refuses_a_negative_number_of_check_resets_before_any_work(tmp_path):
    err = _run("caption", "--domain", "walker", "--run", str(tmp_path / "run"), "--checks", "-1")
    assert "--checks must be 0 or more" in err and not (tmp_path / "run").exists()


@pytest.mark.parametrize("command", [["imitate", REFERENCE], ["prompt", "do lunges"], ["serve"]])
def test_unknown_domain(command):
    err = _run(*command, "--domain", "humanoidx")
    assert "unknown domain 'humanoidx'; choose one of: walker, cheetah, quadruped, stickman" in err


@pytest.mark.parametrize("command", [["imitate", REFERENCE], ["prompt", "do lunges"], ["serve"]])
def test_missing_model_names_the_commands_that_make_it(no_artefacts, command):
    err = _run(*command, "--domain", "walker")
    assert f"no trained FB model for walker at {no_artefacts / 'walker' / 'bfm'}" in err
    assert "`rlzero collect --domain walker" in err and "`rlzero train --domain walker" in err


@pytest.mark.parametrize("command", [["imitate", REFERENCE], ["prompt", "do lunges"], ["serve"]])
def test_missing_grounding_names_the_command_that_makes_it(model_only, command):
    err = _run(*command, "--domain", "walker")
    assert f"no grounding set or state encoder for walker under {model_only / 'walker'}" in err
    assert "`rlzero ground --domain walker --publish`" in err


def test_serve_with_no_domain_ready_says_what_to_make(no_artefacts):
    err = _run("serve")
    assert err.startswith("error: no domain has its artefacts yet; no trained FB model for walker")


def test_prompt_imagined_without_a_video_model_says_what_to_do(tmp_path):
    """A real process: exit code 2 and the pipeline's own message, which names a command to run; no traceback."""
    with pytest.raises(ArtefactError) as raised:
        RLZero.load("quadruped").from_prompt("do lunges", route="imagine")
    r = subprocess.run([sys.executable, "-m", "rlzero.cli", "prompt", "do lunges", "--domain", "quadruped",
                        "--route", "imagine", "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert (r.returncode, r.stdout, r.stderr) == (2, "", f"error: {raised.value}\n")
    assert "`rlzero " in r.stderr
    assert not (tmp_path / "o").exists()


def test_empty_prompt():
    assert "the prompt is empty" in _run("prompt", "  ", "--domain", "walker")


def test_broken_video_names_the_file_and_reason_without_ffmpegs_log(tmp_path):
    broken = tmp_path / "broken.mp4"
    broken.write_bytes(b"\0" * 500)
    err = _run("imitate", str(broken), "--domain", "walker")
    assert err.startswith(f"error: {broken} is not a video this reader knows") and "00 00 00 00" in err
    truncated = tmp_path / "cut.mp4"
    truncated.write_bytes(Path(REFERENCE).read_bytes()[:2000])  # an mp4 cut off before its index
    err = _run("imitate", str(truncated), "--domain", "walker")
    assert err.startswith(f"error: cannot read {truncated} as a video or image sequence") and "moov" in err
    assert "ffmpeg version" not in err


@pytest.mark.parametrize(("content", "message"), [(b"", "is empty (0 bytes)"),
                                                  (b"hello, not a video\n", "is a text file (19 bytes), not a video")])
def test_empty_or_text_file_named_mp4_says_what_it_is(tmp_path, content, message):
    fake = tmp_path / "clip.mp4"
    fake.write_bytes(content)
    assert _run("imitate", str(fake), "--domain", "walker") == f"error: {fake} {message}\n"


def test_an_out_that_is_a_file_is_refused_before_any_work(tmp_path):
    taken = tmp_path / "summary.txt"
    taken.write_text("mine")
    assert _run("imitate", str(REFERENCE), "--domain", "walker", "--out", str(taken)) == (
        f"error: --out {taken} is a file; name a folder for the outputs\n")
    assert taken.read_text() == "mine"


def test_missing_video_file(tmp_path):
    err = _run("imitate", str(tmp_path / "nowhere.mp4"), "--domain", "walker")
    assert err == f"error: {tmp_path / 'nowhere.mp4'} does not exist\n"


def test_collect_unknown_task_explorer_names_the_domains_tasks(tmp_path):
    err = _run("collect", "--domain", "stickman", "--explorer", "task:fly", "--steps", "1000",
               "--out", str(tmp_path / "x"))
    assert err == "error: explorer 'task:fly': stickman has no task 'fly'; choose one of: task:stand, task:walk, task:run\n"
    assert not (tmp_path / "x").exists()


def test_collect_task_explorer_takes_its_own_settings(tmp_path):
    err = _run("collect", "--domain", "stickman", "--explorer", "task:stand", "--steps", "1000",
               "--out", str(tmp_path / "x"), "--set", "rnd_dim=8")
    assert err.startswith("error: --set 'rnd_dim=8': expected key=value with key one of ")
    assert "update_every" in err and err.count("rnd_dim") == 1
    assert not (tmp_path / "x").exists()


def test_set_overrides_are_typed_and_a_bad_value_is_named():
    from rlzero.bfm.config import FBConfig
    from rlzero.configs import parse_overrides

    assert parse_overrides(["bf16=false", "obs_norm=Yes", "z_dim=8", "discount=0.9"], FBConfig) == {
        "bf16": False, "obs_norm": True, "z_dim": 8, "discount": 0.9}
    with pytest.raises(ValueError, match="'bf16=flase': 'flase' is not a valid bool"):
        parse_overrides(["bf16=flase"], FBConfig)
    with pytest.raises(ValueError, match="expected key=value with key one of"):
        parse_overrides(["z_dim=8"], FBConfig, exclude=("z_dim",))


def test_a_method_on_a_route_that_imitates_nothing_is_refused():
    err = _run("prompt", "stand up", "--domain", "walker", "--method", "search")
    assert err == ("error: --method search imitates states; the behaviours route gives a z without them "
                   "(use --route captions or --route imagine)\n")


def test_ray_without_ray_installed_says_what_to_install(monkeypatch):
    import sys

    from rlzero.data.ray_jobs import init_ray

    monkeypatch.setitem(sys.modules, "ray", None)  # import ray now raises ImportError
    with pytest.raises(RuntimeError, match=r"pip install 'rlzero\[ray\]'"):
        init_ray(None, 2)


@pytest.mark.parametrize("option, value, named", [("--size", "16", "--size must be at least 32 px"),
                                                  ("--pool", "-1", "--pool at least 0"),
                                                  ("--max-minutes", "0", "--max-minutes positive"),
                                                  ("--crop", "1.5", "--crop in (0, 1]"),
                                                  ("--stack-gap", "0", "--stack-gap must be positive"),
                                                  ("--b-weight", "-1", "--b-weight must be 0 or positive"),
                                                  ("--coverage", "-1", "--coverage must be 0 or positive")])
def test_ground_refuses_bad_encoder_settings_before_any_work(tmp_path, option, value, named):
    err = _run("ground", "--domain", "walker", "--run", str(tmp_path / "run"), option, value)
    assert named in err and not (tmp_path / "run").exists()


def _heavy_imports(argv: list[str]) -> tuple[str, str]:
    """What ``rlzero <argv>`` printed, and which of the heavy libraries it imported."""
    probe = ("import sys; from rlzero.cli import app\n"
             "try:\n    app(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
             "heavy = [m for m in ('torch', 'zarr', 'faiss', 'fastapi', 'dm_control') if m in sys.modules]\n"
             "sys.stdout.write('\\nheavy=' + ','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", probe, *argv], capture_output=True, text=True, check=True).stdout
    printed, heavy = out.rsplit("\n", 1)
    return printed, heavy.removeprefix("heavy=")


@pytest.mark.parametrize("argv", [["--help"], ["imitate", REFERENCE, "--domain", "humanoidx"],
                                  ["prompt", "stand up", "--domain", "walker", "--method", "nope"],
                                  ["prompt", "stand up", "--domain", "walker", "--route", "nope"],
                                  ["serve", "--domain", "humanoidx"], ["train", "--domain", "humanoidx",
                                                                        "--dataset", "data/none"]])
def test_help_and_bad_arguments_import_no_torch(argv):
    """`rlzero --help` and a mistyped option answer in about a second: torch, zarr, FAISS and FastAPI
    are imported only by the commands that run."""
    printed, heavy = _heavy_imports(argv)
    assert heavy == "", printed[-300:]


@pytest.mark.parametrize("option", [["--explorer", "ppo"], ["--set", "widht=3"]])
def test_collect_checks_its_explorer_and_settings_before_importing_torch(tmp_path, option):
    printed, heavy = _heavy_imports(["collect", "--domain", "walker", "--steps", "9", "--out", str(tmp_path / "x"),
                                     *option])
    assert "torch" not in heavy.split(",") and not (tmp_path / "x").exists(), (heavy, printed[-300:])


def test_info_reads_a_dataset_without_torch(tmp_path):
    from rlzero.data.collect import collect

    collect("walker", "random", 1000, tmp_path / "d", progress=False)
    printed, heavy = _heavy_imports(["info", str(tmp_path / "d")])
    assert heavy == "zarr" and '"steps": 1000' in printed, (heavy, printed[-300:])


def test_lazy_packages_give_every_name_they_list_and_no_other():
    import importlib

    for name in ("rlzero.imitate", "rlzero.project", "rlzero.imagine", "rlzero.web"):
        package = importlib.import_module(name)
        for attribute in package.__all__:
            assert getattr(package, attribute) is not None, (name, attribute)
        assert not hasattr(package, "no_such_name")
