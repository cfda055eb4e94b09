"""docs/api.md: every `pycon` example runs and prints what the page shows (so it cannot drift).

The examples run in one shared namespace, in a folder that holds `cosmopc example cleanup`.
"""

from __future__ import annotations

import doctest
import os
import re
from pathlib import Path

from cosmop_lang.examples import write_cleanup

DOC = Path(__file__).resolve().parent.parent / "docs" / "api.md"


def test_every_example_of_the_api_page_prints_what_it_shows(tmp_path: Path) -> None:
    write_cleanup(tmp_path / "cleanup")
    blocks = re.findall(r"```pycon\n(.*?)```", DOC.read_text(encoding="utf-8"), re.DOTALL)
    assert len(blocks) >= 8
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    here = Path.cwd()
    os.chdir(tmp_path)
    try:
        globs: dict = {}
        for i, block in enumerate(blocks):
            test = parser.get_doctest(block, globs, f"api.md block {i + 1}", str(DOC), 0)
            runner.run(test, clear_globs=False)
            globs = test.globs
    finally:
        os.chdir(here)
    results = runner.summarize(verbose=False)
    assert results.attempted >= 25
    assert results.failed == 0
