"""A sweep's shards fanned out on a Ray cluster, merged into the table ``cohort sweep`` writes.

Each of N Ray tasks runs one shard of the sweep, ``cohort.sweep(file, shard=(k, n),
threads=1)`` (the runs whose index modulo N is k − 1, as ``cohort sweep --shard k/N``), and
sends back its rows as Arrow IPC bytes; the driver joins them with ``cohort.merge_shards``
into the table of the whole sweep (the rows of ``runs.parquet``, bit for bit) and writes it as
Parquet.

    ray start --head --port 6379                # or any running cluster
    python examples/python/ray_sweep.py specs/sweeps/monte_carlo.ron runs.parquet --address 127.0.0.1:6379
    RAY_ADDRESS=127.0.0.1:6379 python examples/python/ray_sweep.py SWEEP.ron OUT.parquet --shards 8

The address is ``--address``, else ``RAY_ADDRESS``, else Ray's own choice (a cluster running on
this machine, or a new local one). N is ``--shards``, by default the cluster's CPUs. Every
node runs the tasks with its own Python, which needs the ``cohort-sim`` package, and reads the
sweep file and its base spec at the same path: put them on a file system every node sees (as
for ``examples/slurm/``). A cluster with token authentication (Ray's default) needs its token
here too (``RAY_AUTH_TOKEN`` or ``RAY_AUTH_TOKEN_PATH``). Needs ray and pyarrow.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

import pyarrow
import pyarrow.ipc
import pyarrow.parquet
import ray

import cohort


@ray.remote(num_cpus=1)
def shard_rows(sweep: str, k: int, n: int) -> bytes:
    """Runs shard k of n of the sweep on one thread; its rows as an Arrow IPC stream."""
    import cohort  # the worker's own

    rows = pyarrow.table(cohort.sweep(sweep, threads=1, shard=(k, n)))
    sink = pyarrow.BufferOutputStream()
    with pyarrow.ipc.new_stream(sink, rows.schema) as writer:
        writer.write_table(rows)
    return sink.getvalue().to_pybytes()


def rows_of(ipc: bytes) -> pyarrow.Table:
    """An Arrow IPC stream back as a table."""
    return pyarrow.ipc.open_stream(ipc).read_all()


def run_sharded(sweep: pathlib.Path, shards: int) -> cohort.Table:
    """Runs every shard as a task on the connected cluster and merges their rows."""
    pending = {shard_rows.remote(str(sweep), k, shards): k for k in range(1, shards + 1)}
    tables: list[pyarrow.Table] = []
    started = time.monotonic()
    while pending:
        done, _ = ray.wait(list(pending), num_returns=1)
        k = pending.pop(done[0])
        tables.append(rows_of(ray.get(done[0])))
        print(f"  shard {k}/{shards}: {tables[-1].num_rows} runs ({time.monotonic() - started:.1f} s)", flush=True)
    # in the order the shards finished: merge_shards orders the rows by run index
    return cohort.merge_shards(tables)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=pathlib.Path, help="the sweep file")
    parser.add_argument("out", type=pathlib.Path, help="the Parquet file of the merged rows")
    parser.add_argument("--address", default=os.environ.get("RAY_ADDRESS"), help="the cluster (default: RAY_ADDRESS)")
    parser.add_argument("--shards", type=int, help="N, the number of tasks (default: the cluster's CPUs)")
    args = parser.parse_args(argv)
    sweep = args.sweep.resolve()
    if not sweep.is_file():
        raise SystemExit(f"{sweep}: no such sweep file")
    if __name__ != "__main__":
        # imported (as a test does): the workers cannot import this file, so send the task by value
        ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    ray.init(address=args.address, log_to_driver=False)
    try:
        shards = args.shards or max(1, int(ray.cluster_resources().get("CPU", 1)))
        print(f"{sweep.name}: {shards} shards on {ray.get_runtime_context().gcs_address}", flush=True)
        merged = run_sharded(sweep, shards)
    finally:
        ray.shutdown()
    table = pyarrow.table(merged)
    pyarrow.parquet.write_table(table, args.out)
    ok = sum(1 for s in table.column("status").to_pylist() if s == "ok")
    print(f"wrote {args.out}: {table.num_rows} runs ({ok} ok), merged from {shards} shards")
    return 0


if __name__ == "__main__":
    sys.exit(main())
