"""Shards from Python: `cohort.sweep(..., shard=(k, n))` gives the rows `cohort sweep --shard
k/n` writes, and `cohort.merge_shards` joins them into the whole sweep's table, bit for bit."""

import polars
import pyarrow
import pyarrow.parquet
import pytest

import cohort
from conftest import PAPER, run_cli
from test_tables import assert_same_bits

# seven runs, so that three shards hold 3, 2 and 2 runs
SWEEP = """(
    base: "{base}",
    seed: 5,
    set: {{"time.duration": 0.3}},
    vary: [Random(draws: 7, per: {{"agents[*].initial.position": Offset(Uniform(-0.5, 0.5))}})],
)
"""


@pytest.fixture
def sweep_file(tmp_path):
    path = tmp_path / "mc.ron"
    path.write_text(SWEEP.format(base=PAPER))
    return path


def test_each_shard_has_the_rows_of_the_command_lines_shard_and_they_merge_to_the_whole(sweep_file, tmp_path):
    cli = tmp_path / "cli"
    for k in (1, 2, 3):
        done = run_cli("sweep", str(sweep_file), "--out", str(cli), "--shard", f"{k}/3", "-q", "--no-figures")
        assert done.returncode == 0, done.stderr
    whole = tmp_path / "whole"
    done = run_cli("sweep", str(sweep_file), "--out", str(whole), "-q", "--no-figures")
    assert done.returncode == 0, done.stderr
    theirs = pyarrow.parquet.read_table(whole / "runs.parquet")
    assert theirs.num_rows == 7

    shards = {k: cohort.sweep(sweep_file, threads=1, shard=(k, 3)) for k in (1, 2, 3)}
    for k, rows in shards.items():
        assert_same_bits(pyarrow.table(rows), pyarrow.parquet.read_table(cli / f"shard-{k}-of-3.parquet"))
        # shard k of 3 holds the runs whose index modulo 3 is k - 1
        assert list(rows.column("index")) == [i for i in range(7) if i % 3 == k - 1]
    # "k/n" is the same shard
    assert_same_bits(pyarrow.table(cohort.sweep(sweep_file, shard="2/3")), pyarrow.table(shards[2]))

    # in any order, as cohort Tables, pyarrow tables or polars frames
    merged = cohort.merge_shards([shards[3], shards[1], shards[2]])
    assert isinstance(merged, cohort.Table)
    assert_same_bits(pyarrow.table(merged), theirs)
    assert_same_bits(pyarrow.table(cohort.merge_shards(pyarrow.table(shards[k]) for k in (2, 3, 1))), theirs)
    assert_same_bits(pyarrow.table(cohort.merge_shards([polars.DataFrame(shards[k]) for k in (1, 3, 2)])), theirs)
    # the same table `cohort sweep merge` makes of the command line's shard files
    done = run_cli("sweep", "merge", str(cli))
    assert done.returncode == 0, done.stderr
    assert_same_bits(pyarrow.parquet.read_table(cli / "runs.parquet"), theirs)
    assert_same_bits(pyarrow.table(cohort.sweep(sweep_file, threads=2)), theirs)


def test_a_shard_with_out_writes_the_shard_files_that_cohort_sweep_merge_joins(sweep_file, tmp_path):
    out = tmp_path / "py"
    for k in (1, 2):
        rows = cohort.sweep(sweep_file, threads=1, out=out, shard=(k, 2))
        assert_same_bits(pyarrow.parquet.read_table(out / f"shard-{k}-of-2.parquet"), pyarrow.table(rows))
        assert (out / f"shard-{k}-of-2.json").is_file() and (out / f"shard-{k}-of-2.timing.csv").is_file()
    assert not (out / "runs.parquet").exists()
    done = run_cli("sweep", "merge", str(out))
    assert done.returncode == 0, done.stderr
    assert_same_bits(pyarrow.parquet.read_table(out / "runs.parquet"), pyarrow.table(cohort.sweep(sweep_file)))


def test_more_shards_than_runs_leaves_empty_shards_that_still_merge(sweep_file):
    parts = [cohort.sweep(sweep_file, threads=1, shard=(k, 9)) for k in range(1, 10)]
    assert [p.num_rows for p in parts] == [1] * 7 + [0, 0]
    assert parts[8].columns == parts[0].columns
    assert_same_bits(pyarrow.table(cohort.merge_shards(parts)), pyarrow.table(cohort.sweep(sweep_file)))


@pytest.mark.parametrize(
    ("shard", "says"),
    [
        ((0, 3), "shards count from 1"),
        ("0/3", "shards count from 1"),
        ((4, 3), "shard 4 of 3 does not exist; K runs from 1 to 3"),
        ((1, 0), "expected K/N"),
        ((-1, 3), "expected K/N"),
        ("1-3", "expected K/N"),
        ((1, 2, 3), 'expected (k, n) or "k/n"'),
        (2, 'expected (k, n) or "k/n"'),
    ],
)
def test_a_shard_that_does_not_exist_is_a_value_error_with_the_command_lines_message(sweep_file, shard, says):
    with pytest.raises(ValueError, match="^shard: ") as e:
        cohort.sweep(sweep_file, shard=shard)
    assert says in str(e.value)
    assert not isinstance(e.value, cohort.SpecError)


def test_merging_a_shard_twice_or_without_one_or_of_two_sweeps_is_refused(sweep_file, tmp_path):
    parts = [cohort.sweep(sweep_file, threads=1, shard=(k, 3)) for k in (1, 2, 3)]
    with pytest.raises(ValueError, match=r"run\(s\) 1, 4 are missing \(is a shard left out\?\)"):
        cohort.merge_shards([parts[0], parts[2]])
    with pytest.raises(ValueError, match=r"run 2 is in table 2 and in table 3: is a shard given twice\?"):
        cohort.merge_shards([parts[0], parts[1], parts[2], parts[2]])
    with pytest.raises(ValueError, match="no table to merge"):
        cohort.merge_shards([])
    other = tmp_path / "gammas.ron"
    other.write_text(
        SWEEP.format(base=PAPER).replace(
            'Random(draws: 7, per: {"agents[*].initial.position": Offset(Uniform(-0.5, 0.5))})',
            'Grid({"templates.quadrotor.observer.RangeObserver.gamma": [3.0, 5.0]})',
        )
    )
    foreign = cohort.sweep(other, shard=(2, 2))
    with pytest.raises(ValueError, match="table 1 has the columns .*: they are not shards of one sweep"):
        cohort.merge_shards([parts[0], foreign])
    with pytest.raises(ValueError, match="no column `index`"):
        cohort.merge_shards([pyarrow.table({"x": [1.0]})])
