"""The run's tables are those of the command line's Parquet files, to the bit."""

import numpy
import polars
import pyarrow
import pyarrow.parquet

import cohort
from conftest import PAPER, run_cli


def assert_same_bits(ours: pyarrow.Table, theirs: pyarrow.Table) -> None:
    assert ours.column_names == theirs.column_names
    assert ours.num_rows == theirs.num_rows
    assert ours.schema.equals(theirs.schema), (ours.schema, theirs.schema)
    for name in ours.column_names:
        a, b = ours.column(name).combine_chunks(), theirs.column(name).combine_chunks()
        assert a.null_count == b.null_count, name
        assert a.is_null().equals(b.is_null()), name
        if pyarrow.types.is_float64(a.type):
            # bit for bit: the 64-bit patterns of the values, nulls as 0
            bits_a = a.fill_null(0.0).to_numpy().view(numpy.uint64)
            bits_b = b.fill_null(0.0).to_numpy().view(numpy.uint64)
            assert numpy.array_equal(bits_a, bits_b), name
        else:
            assert a.equals(b), name


def test_the_paper_runs_tables_equal_the_command_lines_parquet_files_bit_for_bit(tmp_path):
    cli = tmp_path / "cli"
    done = run_cli("run", str(PAPER), "--format", "parquet", "--out", str(cli), "-q", "--no-figures", "--no-rrd")
    assert done.returncode == 0, done.stderr
    run = cohort.run(cohort.load(PAPER))
    assert run.status == "ok"
    assert run.out is None
    for name, table in [("agents", run.agents), ("edges", run.edges)]:
        theirs = pyarrow.parquet.read_table(cli / f"{name}.parquet")
        assert_same_bits(pyarrow.table(table), theirs)
    # 2001 samples of 5 agents, the 20 s run's end at its last row
    assert run.agents.num_rows == 2001 * 5
    assert run.agents.column("t")[-1] == 20.0
    assert run.summary["status"] == "ok"
    assert run.summary["summary"]["samples"] == 2001


def test_a_run_with_out_writes_the_files_the_command_line_writes(tmp_path):
    spec = cohort.load(PAPER)
    spec.set("time.duration", 1.0)
    (tmp_path / "short.ron").write_text(spec.text)
    cli = tmp_path / "cli"
    done = run_cli("run", str(tmp_path / "short.ron"), "--format", "parquet", "--out", str(cli), "-q", "--no-figures", "--no-rrd")
    assert done.returncode == 0, done.stderr
    run = cohort.run(spec, out=tmp_path / "py", format="parquet")
    assert run.out == tmp_path / "py"
    for name in ["agents", "edges"]:
        ours = pyarrow.parquet.read_table(tmp_path / "py" / f"{name}.parquet")
        assert_same_bits(ours, pyarrow.parquet.read_table(cli / f"{name}.parquet"))
        assert_same_bits(pyarrow.table(getattr(run, name)), ours)
    assert run.summary["status"] == "ok"
    assert run.summary["t_reached"] == 1.0
    # 101 samples (t = 0, every 10 ms, t = 1 s)
    assert run.agents.num_rows == 101 * 5


def test_the_tables_go_to_polars_pandas_and_numpy_with_the_same_numbers():
    spec = cohort.load(PAPER)
    spec.set("time.duration", 0.5)
    run = cohort.run(spec)
    arrow = pyarrow.table(run.agents)
    frame = polars.DataFrame(run.agents)
    assert frame.columns == run.agents.columns == arrow.column_names
    assert frame.height == len(run.agents) == 51 * 5
    x = run.agents.column("x")
    assert x.dtype == numpy.float64
    assert numpy.array_equal(x.view(numpy.uint64), frame["x"].to_numpy().view(numpy.uint64))
    assert numpy.array_equal(x, run.agents.to_pandas()["x"].to_numpy())
    assert numpy.array_equal(run.agents.to_polars()["x"].to_numpy(), x)
    # uav1 starts where the spec puts it
    first = frame.filter(polars.col("t") == 0.0).filter(polars.col("agent") == "uav1")
    assert (first["x"][0], first["y"][0], first["z"][0]) == (-1.0, 1.5, 7.0)
    names = run.agents.column("agent")
    assert list(names[:5]) == ["uav1", "uav2", "uav3", "uav4", "auv5"]
    active = run.edges.column("active")
    assert active.dtype == numpy.bool_
    # an absent value is a null in Arrow and a NaN in NumPy
    assert numpy.isnan(run.agents.column("thrust")).sum() == arrow.column("thrust").null_count
