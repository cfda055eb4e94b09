"""Campaigns and sweeps: grids of seeded runtime executions and of solves, run serially or on a
dask.distributed cluster, every finished task appended to a JSON Lines results file.

config.py reads the TOML grid; tasks.py holds the pure task functions the workers call;
results.py the results file; execute.py the serial and Dask executors; summary.py the tables
and the plot; commands.py ties them together for `cosmopc campaign` and `cosmopc sweep`.
"""
