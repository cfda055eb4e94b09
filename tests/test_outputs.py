"""Outputs: every file is written atomically, and no output may overwrite an input.

An interrupted or failed write (SIGKILL, SIGINT, a file-size limit) leaves the old file as it
was, byte for byte. The kills are sent while the run is inside its write: the child cosmopc has
`os.fsync` wrapped to announce itself on stderr and wait, so the signal lands between the data
being written and the rename, the moment an in-place write would have left a truncated file.
Pointing `compile -o`, `solve --plan-out`, `plot -o` or `run --log` at the spec, the scene or the
plan, directly, through a symlink or through a hard link, exits 2 naming both paths.
"""

from __future__ import annotations

import os
import resource
import signal
import stat
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import run_cli

from cosmop_lang.errors import FileError, UsageError
from cosmop_lang.jsonlines import JsonLinesWriter, read_json_lines
from cosmop_lang.outputs import (
    atomic_path,
    refuse_overwriting_inputs,
    write_bytes_atomic,
    write_text_atomic,
)

ROOT = Path(__file__).resolve().parent.parent
CLEANUP = ROOT / "examples" / "cleanup"
OLD = "the old file, which must survive\n"

#: a cosmopc whose fsync says so on stderr and then waits for the test's signal (in short
#: sleeps, as a slow disk's write makes progress: the pipeline thread is stopped between two)
PAUSED_IN_WRITE = """
import os, sys, time
def paused_fsync(fd, _real=os.fsync):
    sys.stderr.write("IN-WRITE\\n"); sys.stderr.flush()
    for _ in range(1200):
        time.sleep(0.05)
    _real(fd)
os.fsync = paused_fsync
sys.argv = ["cosmopc", *sys.argv[1:]]
from cosmop_lang.cli import main
main()
"""


def temporaries(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".tmp" in p.name)


# ---------------------------------------------------------------------------------------------
# the library


def test_an_atomic_write_replaces_the_file_and_keeps_its_permissions(tmp_path: Path) -> None:
    target = tmp_path / "out.txt"
    target.write_text(OLD)
    os.chmod(target, 0o640)
    write_text_atomic(target, "new\n")
    assert target.read_text() == "new\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert temporaries(tmp_path) == []


def test_a_new_file_gets_the_umask_permissions(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        write_bytes_atomic(tmp_path / "new.bin", b"\x00\x01")
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "new.bin").stat().st_mode) == 0o640


def test_writing_through_a_symlink_replaces_the_file_it_points_to(tmp_path: Path) -> None:
    real = tmp_path / "real.txt"
    real.write_text(OLD)
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    write_text_atomic(link, "new\n")
    assert link.is_symlink() and real.read_text() == "new\n"


def test_a_device_is_written_in_place() -> None:
    write_text_atomic(os.devnull, "into the void\n")
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)


def test_a_folder_or_a_missing_folder_is_a_file_error(tmp_path: Path) -> None:
    with pytest.raises(FileError) as info:
        write_text_atomic(tmp_path, "x")
    assert str(info.value) == f"{tmp_path}: error: cannot write: Is a directory"
    with pytest.raises(FileError) as info:
        write_text_atomic(tmp_path / "no" / "such.txt", "x")
    assert str(info.value).startswith(f"{tmp_path / 'no' / 'such.txt'}: error: cannot write")


def test_an_interrupt_inside_the_write_leaves_the_old_file_and_no_temporary(tmp_path: Path
                                                                            ) -> None:
    target = tmp_path / "plan.json"
    target.write_text(OLD)
    with pytest.raises(KeyboardInterrupt), atomic_path(target) as tmp:
        assert tmp is not None
        tmp.write_text("half a pl")
        raise KeyboardInterrupt
    assert target.read_text() == OLD
    assert temporaries(tmp_path) == []


def test_a_temporary_left_by_a_killed_process_is_removed_by_the_next_write(tmp_path: Path
                                                                          ) -> None:
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True)
    stale = tmp_path / f".out.smt2.{dead.stdout.strip()}.abcd.tmp.smt2"
    stale.write_text("half")
    mine = tmp_path / f".out.smt2.{os.getpid()}.efgh.tmp.smt2"  # a live writer's: kept
    mine.write_text("busy")
    write_text_atomic(tmp_path / "out.smt2", "new\n")
    assert temporaries(tmp_path) == [mine.name]


def test_the_input_check_follows_symlinks_and_hard_links(tmp_path: Path) -> None:
    spec = tmp_path / "spec.cltl"
    spec.write_text(OLD)
    (tmp_path / "soft.cltl").symlink_to(spec)
    os.link(spec, tmp_path / "hard.cltl")
    for alias in ("spec.cltl", "soft.cltl", "hard.cltl", "./spec.cltl"):
        out = tmp_path / alias
        with pytest.raises(UsageError) as info:
            refuse_overwriting_inputs([spec, None], [None, out])
        assert str(info.value).startswith(f"{out}: error: this output is also an input of "
                                          f"the run ({spec})")
    refuse_overwriting_inputs([spec], [tmp_path / "other.smt2", os.devnull])


# ---------------------------------------------------------------------------------------------
# JSON Lines results


def test_json_lines_are_appended_one_flushed_line_each(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    with JsonLinesWriter(path) as out:
        out.append({"seed": 1, "ok": True})
        assert path.read_text() == '{"ok":true,"seed":1}\n'  # on disk before close
        out.append({"seed": 2, "ok": False})
    assert read_json_lines(path).records == [{"ok": True, "seed": 1}, {"ok": False, "seed": 2}]


def test_a_torn_last_line_is_ignored_reported_and_appended_after(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    path.write_text('{"seed": 1}\n{"seed": 2}\n{"seed": 3, "ok')
    read = read_json_lines(path)
    assert read.records == [{"seed": 1}, {"seed": 2}]
    assert (read.torn, read.torn_line) == ('{"seed": 3, "ok', 3)
    with JsonLinesWriter(path) as out:  # resuming: the torn tail is dropped, then appended to
        out.append({"seed": 3})
    assert path.read_text() == '{"seed": 1}\n{"seed": 2}\n{"seed":3}\n'
    assert read_json_lines(path).torn is None


def test_a_bad_line_in_the_middle_is_an_error_naming_it(tmp_path: Path) -> None:
    path = tmp_path / "results.jsonl"
    path.write_text('{"seed": 1}\nnot json\n{"seed": 3}\n')
    with pytest.raises(FileError) as info:
        read_json_lines(path)
    assert str(info.value).startswith(f"{path}: error: line 2 is not valid JSON")


# ---------------------------------------------------------------------------------------------
# real runs killed inside their write


def _paused(args: list[str], cwd: Path) -> subprocess.Popen[str]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    env.pop("COSMOP_DEBUG", None)
    return subprocess.Popen([sys.executable, "-c", PAUSED_IN_WRITE, *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _kill_inside_the_write(process: subprocess.Popen[str], sig: int) -> tuple[int, str]:
    assert process.stderr is not None
    line = process.stderr.readline()  # blocks until the child is inside its write
    assert line == "IN-WRITE\n", line + process.stderr.read()
    os.kill(process.pid, sig)
    _, err = process.communicate(timeout=60)
    return process.returncode, err


@pytest.fixture(scope="module")
def rooms_example(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("rooms")
    assert run_cli("example", "rooms", "--rooms", "25", "-o", folder).exit_code == 0
    return folder


KILLS = [pytest.param(signal.SIGKILL, id="SIGKILL"), pytest.param(signal.SIGINT, id="SIGINT")]


@pytest.mark.parametrize("sig", KILLS)
def test_killing_compile_o_inside_its_write_leaves_the_old_file(sig: int, rooms_example: Path,
                                                                tmp_path: Path) -> None:
    target = tmp_path / "out.smt2"
    target.write_text(OLD)
    process = _paused(["compile", str(rooms_example / "task.cltl"), "--scene",
                       str(rooms_example / "scene.toml"), "-o", str(target)], tmp_path)
    code, err = _kill_inside_the_write(process, sig)
    assert target.read_text() == OLD
    if sig == signal.SIGINT:
        assert (code, err.strip()) == (3, "cosmopc: interrupted")
        assert temporaries(tmp_path) == []
    else:
        assert code == -signal.SIGKILL
        write_text_atomic(target, "next\n")  # the next write clears what the kill left
        assert temporaries(tmp_path) == []


@pytest.mark.parametrize("sig", KILLS)
def test_killing_solve_plan_out_inside_its_write_leaves_the_old_plan(sig: int,
                                                                     tmp_path: Path) -> None:
    target = tmp_path / "plan.json"
    target.write_text(OLD)
    process = _paused(["solve", str(CLEANUP / "task.cltl"), "--scene",
                       str(CLEANUP / "scene.toml"), "--plan-out", str(target)], tmp_path)
    code, err = _kill_inside_the_write(process, sig)
    assert target.read_text() == OLD
    if sig == signal.SIGINT:
        assert code == 3 and err.strip() == "cosmopc: interrupted", err
        assert temporaries(tmp_path) == []


def test_a_file_size_limit_leaves_the_old_plan_and_exits_2(tmp_path: Path) -> None:
    """`ulimit -f 1` used to leave 1,024 bytes of truncated JSON in place of a good plan."""
    target = tmp_path / "plan.json"
    target.write_text(OLD)
    env = dict(os.environ, PYTHONPATH=str(ROOT))

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (1024, 1024))

    run = subprocess.run([sys.executable, "-m", "cosmop_lang.cli", "solve",
                          str(CLEANUP / "task.cltl"), "--scene", str(CLEANUP / "scene.toml"),
                          "--plan-out", str(target)], preexec_fn=limit, env=env,
                         capture_output=True, text=True, timeout=120, check=False)
    assert run.returncode == 2, run.stderr
    assert run.stderr.strip() == f"{target}: error: cannot write: File too large"
    assert target.read_text() == OLD
    assert temporaries(tmp_path) == []


# ---------------------------------------------------------------------------------------------
# outputs that are inputs


@pytest.fixture
def cleanup_copy(tmp_path: Path) -> Path:
    for name in ("task.cltl", "scene.toml"):
        (tmp_path / name).write_bytes((CLEANUP / name).read_bytes())
    return tmp_path


def _unchanged(folder: Path, *names: str) -> bool:
    return all((folder / n).read_bytes() == (CLEANUP / n).read_bytes() for n in names)


@pytest.mark.parametrize("output", ["task.cltl", "scene.toml"])
def test_plan_out_at_the_spec_or_the_scene_exits_2(output: str, cleanup_copy: Path) -> None:
    d = cleanup_copy
    result = run_cli("solve", d / "task.cltl", "--scene", d / "scene.toml", "--plan-out",
                     d / output)
    assert result.exit_code == 2
    inp = d / ("task.cltl" if output == "task.cltl" else "scene.toml")
    assert result.stderr.startswith(f"{d / output}: error: this output is also an input of "
                                    f"the run ({inp})")
    assert _unchanged(d, "task.cltl", "scene.toml")


@pytest.mark.parametrize("alias", ["same", "symlink", "hard link"])
def test_compile_o_at_the_spec_exits_2(alias: str, cleanup_copy: Path) -> None:
    d = cleanup_copy
    out = d / "task.cltl"
    if alias == "symlink":
        out = d / "soft.cltl"
        out.symlink_to(d / "task.cltl")
    elif alias == "hard link":
        out = d / "hard.cltl"
        os.link(d / "task.cltl", out)
    result = run_cli("compile", d / "task.cltl", "--scene", d / "scene.toml", "-o", out)
    assert result.exit_code == 2
    assert f"is also an input of the run ({d / 'task.cltl'})" in result.stderr
    assert _unchanged(d, "task.cltl")


def test_compile_o_at_an_imported_library_exits_2(tmp_path: Path) -> None:
    lib = tmp_path / "lib.cltl"
    lib.write_text("var q: bool\n")
    spec = tmp_path / "spec.cltl"
    spec.write_text("import lib\nvar p: bool\nbound 1\nspec p & q\n")
    result = run_cli("compile", spec, "-o", lib)
    assert result.exit_code == 2, result.stderr
    assert result.stderr.startswith(f"{lib}: error: this output is also an input of the run")
    assert lib.read_text() == "var q: bool\n"


def test_run_log_at_the_plan_exits_2(cleanup_copy: Path) -> None:
    d = cleanup_copy
    plan = d / "plan.json"
    solved = run_cli("solve", d / "task.cltl", "--scene", d / "scene.toml", "--plan-out", plan)
    assert solved.exit_code == 0, solved.stderr
    before = plan.read_bytes()
    result = run_cli("run", d / "task.cltl", "--scene", d / "scene.toml", "--plan", plan,
                     "--log", plan)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"{plan}: error: this output is also an input of the run "
                                    f"({plan})")
    assert plan.read_bytes() == before


def test_plot_o_at_the_scene_exits_2(cleanup_copy: Path) -> None:
    d = cleanup_copy
    result = run_cli("plot", d / "task.cltl", "--scene", d / "scene.toml", "-o",
                     d / "scene.toml")
    assert result.exit_code == 2
    assert "is also an input of the run" in result.stderr
    assert _unchanged(d, "scene.toml")
