"""Many evaluations: sweeps over a grid of scenario values and regression checks.

- plan.py: a sweep's grid, methods and shard, and one point's row;
- sweep.py: the rows computed on processes (or a Dask cluster) and written as they finish;
- table.py: sweep CSVs read back, and shards merged;
- cluster.py: the points of a sweep on the workers of a Dask scheduler;
- check.py: the ``expect:`` cases of scenario files, as a table, JSON or JUnit XML.
"""
