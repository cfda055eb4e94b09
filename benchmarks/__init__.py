"""The paper's benchmark (CoSMoP §VI, Tables II-V): `python -m benchmarks --help`.

The work is done by `cosmop_lang.report.bench`; this package is only the command-line runner.
"""
