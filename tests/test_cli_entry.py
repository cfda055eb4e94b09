"""The console script's fast answers: `cosmopc --help` printed from the kept text is typer's own,
byte for byte, the text is kept per terminal width, and `--version` is typer's answer too."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from conftest import ROOT

ENTRY = ("import sys\nsys.argv = ['cosmopc', *sys.argv[1:]]\n"
         "from cosmop_lang.cli_entry import main\n"
         "try:\n    main()\nfinally:\n"
         "    sys.stderr.write('typer loaded\\n' if 'typer' in sys.modules else 'no typer\\n')\n")
TYPER = ("import sys\nsys.argv = ['cosmopc', *sys.argv[1:]]\n"
         "from cosmop_lang.cli import main\nmain()\n")


def run(code: str, *args: str, cache: Path, **env: str) -> tuple[int, str, str]:
    environ = dict(os.environ, COSMOP_CACHE_DIR=str(cache), PYTHONPATH=str(ROOT), **env)
    done = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                          env=environ, timeout=120, check=False)
    return done.returncode, done.stdout, done.stderr


def test_the_kept_help_is_typer_s_help(tmp_path: Path) -> None:
    code, typer_text, _ = run(TYPER, "--help", cache=tmp_path)
    assert code == 0 and typer_text.startswith("Usage: cosmopc [OPTIONS] COMMAND")
    first = run(ENTRY, "--help", cache=tmp_path)
    second = run(ENTRY, "--help", cache=tmp_path)
    assert first == (0, typer_text, "typer loaded\n")
    assert second == (0, typer_text, "no typer\n")
    assert len(list(tmp_path.glob("help-*.txt"))) == 1


def test_each_width_and_flag_keeps_its_own_text(tmp_path: Path) -> None:
    narrow = run(TYPER, "-h", cache=tmp_path, COLUMNS="56")[1]
    assert run(ENTRY, "-h", cache=tmp_path, COLUMNS="56")[1] == narrow
    assert run(ENTRY, "-h", cache=tmp_path, COLUMNS="56") == (0, narrow, "no typer\n")
    wide = run(ENTRY, "-h", cache=tmp_path, COLUMNS="120")
    assert wide[2] == "typer loaded\n" and wide[1] == run(TYPER, "-h", cache=tmp_path,
                                                          COLUMNS="120")[1]
    assert narrow != wide[1]


def test_a_changed_kept_file_of_another_key_is_not_used(tmp_path: Path) -> None:
    run(ENTRY, "--help", cache=tmp_path)
    (kept,) = tmp_path.glob("help-*.txt")
    head, _, _ = kept.read_text(encoding="utf-8").partition("\0\n")
    kept.write_text("another key\0\nnot the help\n", encoding="utf-8")
    code, out, err = run(ENTRY, "--help", cache=tmp_path)
    assert code == 0 and out.startswith("Usage: cosmopc") and err == "typer loaded\n"
    assert kept.read_text(encoding="utf-8").startswith(head)


def test_version_is_typer_s_answer(tmp_path: Path) -> None:
    assert run(ENTRY, "--version", cache=tmp_path) == (0, run(TYPER, "--version",
                                                              cache=tmp_path)[1], "no typer\n")


def test_other_commands_go_to_typer(tmp_path: Path) -> None:
    code, _out, err = run(ENTRY, "check", str(ROOT / "examples" / "missing.cltl"), cache=tmp_path)
    assert code == 2 and "typer loaded" in err


def test_a_full_disk_is_an_output_error_both_ways(tmp_path: Path) -> None:
    environ = dict(os.environ, COSMOP_CACHE_DIR=str(tmp_path), PYTHONPATH=str(ROOT))
    for kept in (False, True):  # typer itself, then the kept text: the same answer
        if kept:
            run(ENTRY, "--help", cache=tmp_path)  # (kept for a pipe, as for /dev/full)
        with open("/dev/full", "w") as full:
            done = subprocess.run([sys.executable, "-c", ENTRY, "--help"], stdout=full,
                                  stderr=subprocess.PIPE, text=True, env=environ, timeout=120,
                                  check=False)
        assert done.returncode == 2
        assert done.stderr.startswith("<stdout>: error: cannot write: No space left on device\n")
        assert "Traceback" not in done.stderr
        assert done.stderr.endswith("no typer\n" if kept else "typer loaded\n")
