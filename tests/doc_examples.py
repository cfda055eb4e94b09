"""The shell examples of the docs, read from the Markdown and run, so the docs cannot drift.

What a document may contain, in order (each document runs in a fresh folder that holds a copy
of the bundled `examples/`):

* a `cltl` (or `toml`, `json`) block whose first line is `// NAME.cltl` (`# NAME.toml`): the file
  NAME is written with the block's text;
* an HTML comment `<!-- file NAME` ... `-->`: a file too, for inputs the text does not show;
* a `console` block: lines `$ cosmopc ARGS` each followed by the output it prints (stdout,
  then stderr). `$ .venv/bin/cosmopc` is the same command. A comment after
  the command may say `exit N` (the exit code expected; 0 otherwise). `| grep [-v] WORD` after
  the command filters the lines. In the output, a line `...` stands for any lines, and `...`
  inside a line for any text; timings (`"compile_s": 0.01`, `"seconds": ...`) never compare.
  A block opened as `console slow` runs only with `-m slow`.
"""

from __future__ import annotations

import re
import shlex
import shutil
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

_FENCE = re.compile(r"^```\s*([\w-]*)\s*(.*?)\s*$")
_FILE_LINE = re.compile(r"^(?://|#)\s*([\w./-]+\.(?:cltl|toml|json))\s*$")
_TIMING = re.compile(r'("(?:\w+_s|seconds)"): -?[0-9][0-9.e+-]*')


@dataclass
class Command:
    """One `$ cosmopc ...` line of a console block and the output shown under it."""

    line: int  #: 1-based line of the `$` in the document
    text: str  #: the command as written
    args: list[str]
    exit_code: int
    grep: tuple[bool, str] | None  #: (keep matching lines?, word)
    expected: list[str] = field(default_factory=list)


@dataclass
class Step:
    """A file to write, or a console block to run."""

    line: int
    file: tuple[str, str] | None = None
    commands: list[Command] = field(default_factory=list)
    slow: bool = False


def read_steps(path: Path) -> list[Step]:
    """The files and console blocks of a Markdown document, in order."""
    lines = path.read_text(encoding="utf-8").splitlines()
    steps: list[Step] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("<!-- file "):
            name = line[len("<!-- file "):].strip()
            end = next(j for j in range(i + 1, len(lines)) if lines[j].strip() == "-->")
            steps.append(Step(i + 1, file=(name, "\n".join(lines[i + 1:end]) + "\n")))
            i = end + 1
            continue
        fence = _FENCE.match(line)
        if fence is None:
            i += 1
            continue
        end = next(j for j in range(i + 1, len(lines)) if lines[j].startswith("```"))
        body = lines[i + 1:end]
        lang, rest = fence.group(1), fence.group(2)
        if lang == "console":
            steps.append(Step(i + 1, commands=_commands(body, i + 2, path),
                              slow="slow" in rest.split()))
        elif lang in ("cltl", "toml", "json") and body:
            named = _FILE_LINE.match(body[0])
            if named:
                steps.append(Step(i + 1, file=(named.group(1), "\n".join(body) + "\n")))
        i = end + 1
    return steps


def _commands(body: list[str], first_line: int, path: Path) -> list[Command]:
    commands: list[Command] = []
    for offset, text in enumerate(body):
        if text.startswith("$ "):
            commands.append(_command(text[2:], first_line + offset, path))
        elif commands:
            commands[-1].expected.append(text)
        elif text.strip():
            raise ValueError(f"{path}:{first_line + offset}: a console block starts with `$ `")
    return commands


def _command(text: str, line: int, path: Path) -> Command:
    where = f"{path.name}:{line}"
    command, _, comment = text.partition(" #")
    exit_code = re.search(r"\bexit (\d+)\b", comment)
    grep = None
    if "|" in command:
        command, _, filt = command.partition("|")
        words = shlex.split(filt)
        if words[:2] == ["grep", "-v"] and len(words) == 3:
            grep = (False, words[2])
        elif words[:1] == ["grep"] and len(words) == 2:
            grep = (True, words[1])
        else:
            raise ValueError(f"{where}: only `| grep [-v] WORD` may follow a command")
    args = shlex.split(command)
    if not args or Path(args[0]).name != "cosmopc":
        raise ValueError(f"{where}: a console block runs `cosmopc` only, not {text!r}")
    return Command(line, text, args[1:], int(exit_code.group(1)) if exit_code else 0, grep)


def prepare_folder(folder: Path) -> None:
    """A fresh folder for one document: the bundled examples under `examples/`."""
    shutil.copytree(ROOT / "examples", folder / "examples")


def normalised(text: str) -> str:
    """Output with trailing spaces and timings taken out."""
    lines = [_TIMING.sub(r"\1: T", line).rstrip() for line in text.splitlines()]
    while lines and not lines[-1]:
        lines.pop()
    return "\n".join(lines)


def matches(expected: list[str], output: str) -> bool:
    """Whether `output` is what the document shows (`...` as a wildcard, see the module)."""
    parts = []
    for line in normalised("\n".join(expected)).split("\n"):
        if line.strip() == "...":
            parts.append(r"(?:[^\n]*\n)*?")
        else:
            parts.append("[^\n]*?".join(re.escape(p) for p in line.split("...")) + r"\n")
    return re.fullmatch("".join(parts), normalised(output) + "\n") is not None


def filtered(output: str, grep: tuple[bool, str] | None) -> str:
    if grep is None:
        return output
    keep, word = grep
    return "".join(line for line in output.splitlines(keepends=True) if (word in line) == keep)


def cosmopc(args: list[str]) -> tuple[int, str]:
    """Run cosmopc in-process: its exit code, and its stdout followed by its stderr (the order
    a terminal shows when the diagnostics come after the results, as they do in cosmopc)."""
    from typer.testing import CliRunner

    from cosmop_lang.cli import app

    result = CliRunner().invoke(app, args)
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    return result.exit_code, result.stdout + result.stderr


def update(document: Path, folder: Path) -> list[str]:
    """Rewrite the outputs shown in `document` that differ from what the commands print now (in
    `folder`), except those with a `...`; the commands whose exit code differs from their
    comment."""
    import os

    prepare_folder(folder)
    lines = document.read_text(encoding="utf-8").split("\n")
    replaced: dict[int, tuple[int, list[str]]] = {}  # first output line -> (count, new)
    problems = []
    here = os.getcwd()
    os.chdir(folder)
    try:
        for step in read_steps(document):
            if step.file is not None:
                (folder / step.file[0]).parent.mkdir(parents=True, exist_ok=True)
                (folder / step.file[0]).write_text(step.file[1], encoding="utf-8")
                continue
            for command in step.commands:
                code, output = cosmopc(command.args)
                output = filtered(output, command.grep)
                if code != command.exit_code:
                    problems.append(f"{document.name}:{command.line}: exit {code}")
                if not matches(command.expected, output) and \
                        not any("..." in e for e in command.expected):
                    new = [line.rstrip() for line in output.rstrip("\n").split("\n")
                           ] if output.strip() else []
                    replaced[command.line] = (len(command.expected), new)
    finally:
        os.chdir(here)
    out: list[str] = []
    i = 0
    while i < len(lines):
        out.append(lines[i])
        if i + 1 in replaced:
            count, new = replaced[i + 1]
            out.extend(new)
            i += count
        i += 1
    document.write_text("\n".join(out), encoding="utf-8")
    return problems


if __name__ == "__main__":  # python tests/doc_examples.py docs/language.md: refresh its outputs
    import sys
    import tempfile

    sys.path.insert(0, str(ROOT))
    for name in sys.argv[1:]:
        with tempfile.TemporaryDirectory() as tmp:
            for problem in update(Path(name).resolve(), Path(tmp)):
                print(problem)
