"""The mutation experiment of issue 12: six bugs injected, one at a time, into scratch copies.

Each mutation edits one line of a scratch copy of the package (the lowering: U non-strict at
K, X weak at K, S wrong at instant 0, strong `next` treated as weak; the expansion: `exists`
skipping the set's last element; the step invariants: boxes one unit too tight). A corpus of
specs (random core and Boolean formulas, asymmetric quantifier specs, random programs with
primitives, rooms 4 and 9, Clean Up) is solved by the unmutated checkout for the known answers,
then by each mutant with `--verify all` and with `--verify sat`. It prints, per mutation, how
many answers were wrong with exit 0 (sat) or exit 1 (unsat), and how many runs ended in exit 4.

    nice -n 10 python benchmarks/mutation_experiment.py [--out /tmp/mutations] [--n 100]
"""

from __future__ import annotations

import argparse
import json
import random
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

MUTATIONS = {
    "U non-strict at K": ("cosmop_lang/temporal/lower.py",
                          '        if op == "U":\n            out[K] = psi[K]\n',
                          '        if op == "U":\n            out[K] = b.or2(psi[K], phi[K])\n'),
    "X weak at K": ("cosmop_lang/temporal/lower.py",
                    'end = self.b.true if n.op == "wX" else self.b.false',
                    'end = self.b.true'),
    "S wrong at instant 0": ("cosmop_lang/temporal/lower.py",
                             "        phi, psi = kids\n        out[0] = psi[0]\n",
                             "        phi, psi = kids\n        out[0] = b.false\n"),
    "strong next as weak": ("cosmop_lang/temporal/lower.py",
                            'marker = STRONG if n.attr in ("next", "prev") else WEAK',
                            'marker = STRONG if n.attr == "prev" else WEAK'),
    "exists skips the last element": (
        "cosmop_lang/passes/expand.py",
        "            domains.append([self.element(e) for e in info.elements])",
        ("            elems = info.elements[:-1] if node.op == 'exists' else info.elements\n"
         "            domains.append([self.element(e) for e in elems])")),
    "boxes one unit too tight": ("cosmop_lang/temporal/reach.py",
                                 '        out.append(f"(<= {sym} {num_text(hi, real)})")',
                                 '        out.append(f"(<= {sym} {num_text(hi - 1, real)})")'),
}

DRIVER = r'''
import json, sys
from typer.testing import CliRunner
from cosmop_lang.cli import app
corpus = json.load(open(sys.argv[1]))
mode = sys.argv[2]
out = {}
runner = CliRunner()
for entry in corpus:
    args = ["solve", entry["spec"], "--bound", str(entry["bound"]), "--verify", mode,
            "--verify-timeout", "60", "--timeout", "60"]
    if entry["scene"]:
        args += ["--scene", entry["scene"]]
    result = runner.invoke(app, args)
    out[entry["name"]] = result.exit_code
import cosmop_lang
print(json.dumps({"package": cosmop_lang.__file__, "codes": out}))
'''


def corpus(out: Path, n: int) -> list[dict]:
    sys.path.insert(0, str(ROOT / "tests"))
    from strategies import random_bool_spec, random_core_spec, random_quantifier_spec
    from test_reach import _random_program

    from cosmop_lang.examples import write_rooms

    specs: list[tuple[str, str, str | None, int]] = []
    rng = random.Random(12)
    for seed in range(n):
        specs.append((f"core{seed}", random_core_spec(seed, rng.randint(2, 4)).text, None,
                      rng.randint(0, 3)))
        specs.append((f"bool{seed}", random_bool_spec(seed, rng.randint(2, 5)).text, None,
                      rng.randint(0, 3)))
        specs.append((f"quant{seed}", random_quantifier_spec(seed, rng.randint(1, 4)), None,
                      rng.randint(0, 2)))
        program = _random_program(seed).replace("spec true", f"spec F(c == {rng.randint(-3, 6)})")
        specs.append((f"prim{seed}", program, None, rng.randint(1, 4)))
    entries = []
    folder = out / "corpus"
    folder.mkdir(parents=True, exist_ok=True)
    for name, text, scene, bound in specs:
        path = folder / f"{name}.cltl"
        path.write_text(text, encoding="utf-8")
        entries.append({"name": name, "spec": str(path), "scene": scene, "bound": bound})
    for rooms, bounds in ((4, range(3, 9)), (9, range(7, 15))):
        where = out / f"rooms{rooms}"
        write_rooms(rooms, 32, where)
        entries += [{"name": f"rooms{rooms}@{k}", "spec": str(where / "task.cltl"),
                     "scene": str(where / "scene.toml"), "bound": k} for k in bounds]
    cleanup = ROOT / "examples" / "cleanup"
    entries += [{"name": f"cleanup@{k}", "spec": str(cleanup / "task.cltl"),
                 "scene": str(cleanup / "scene.toml"), "bound": k} for k in (22, 23, 24)]
    return entries


def run(package_root: Path, corpus_file: Path, mode: str) -> dict[str, int]:
    env = {"PYTHONPATH": str(package_root), "PATH": "/usr/bin:/bin:/usr/local/bin",
           "PYTHONDONTWRITEBYTECODE": "1"}
    done = subprocess.run([sys.executable, "-c", DRIVER, str(corpus_file), mode],
                          capture_output=True, text=True, env=env, check=True,
                          cwd=corpus_file.parent)  # not the checkout: '' on sys.path is the cwd
    answer = json.loads(done.stdout.strip().splitlines()[-1])
    assert answer["package"].startswith(str(package_root)), answer["package"]
    return answer["codes"]


def scratch_copy(out: Path, name: str, edit: tuple[str, str, str]) -> Path:
    where = out / ("scratch-" + "".join(c if c.isalnum() else "_" for c in name))
    if where.exists():
        shutil.rmtree(where)
    for part in ("cosmop_lang", "grammar", "stdlib"):
        shutil.copytree(ROOT / part, where / part)
    path, old, new = edit
    text = (where / path).read_text(encoding="utf-8")
    assert text.count(old) == 1, (name, "the line to mutate is not found once")
    (where / path).write_text(text.replace(old, new), encoding="utf-8")
    return where


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="/tmp/mutations")
    ap.add_argument("--n", type=int, default=100, help="specs of each random kind")
    args = ap.parse_args()
    out = Path(args.out)
    entries = corpus(out, args.n)
    corpus_file = out / "corpus.json"
    corpus_file.write_text(json.dumps(entries), encoding="utf-8")
    truth = run(ROOT, corpus_file, "all")
    assert all(code in (0, 1) for code in truth.values()), {k: c for k, c in truth.items()
                                                            if c not in (0, 1)}
    sat = sum(1 for c in truth.values() if c == 0)
    print(f"{len(entries)} specs: {sat} sat, {len(entries) - sat} unsat (unmutated, "
          "--verify all)")
    print("| mutation | --verify | wrong sat, exit 0 | wrong unsat, exit 1 | exit 4 | other |")
    print("|---|---|---:|---:|---:|---:|")
    for name, edit in MUTATIONS.items():
        root = scratch_copy(out, name, edit)
        for mode in ("all", "sat"):
            got = run(root, corpus_file, mode)
            wrong_sat = sum(1 for k, c in got.items() if c == 0 and truth[k] == 1)
            wrong_unsat = sum(1 for k, c in got.items() if c == 1 and truth[k] == 0)
            exit4 = sum(1 for c in got.values() if c == 4)
            other = sum(1 for c in got.values() if c not in (0, 1, 4))
            print(f"| {name} | {mode} | {wrong_sat} | {wrong_unsat} | {exit4} | {other} |",
                  flush=True)


if __name__ == "__main__":
    main()
