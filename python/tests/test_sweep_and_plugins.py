"""A sweep's rows are those of `runs.parquet` written by `cohort sweep`; list_plugins knows
what `cohort list-plugins` knows."""

import pyarrow
import pyarrow.parquet

import cohort
from conftest import PAPER, run_cli
from test_tables import assert_same_bits

SWEEP = """(
    base: "{base}",
    seed: 3,
    set: {{"time.duration": 0.5}},
    vary: [Grid({{"templates.quadrotor.observer.RangeObserver.gamma": [3.0, 5.0, 8.0]}})],
)
"""


def test_sweep_rows_equal_the_command_lines_runs_parquet(tmp_path):
    path = tmp_path / "gammas.ron"
    path.write_text(SWEEP.format(base=PAPER))
    done = run_cli("sweep", str(path), "--out", str(tmp_path / "cli"), "-q", "--no-figures")
    assert done.returncode == 0, done.stderr
    theirs = pyarrow.parquet.read_table(tmp_path / "cli" / "runs.parquet")
    rows = cohort.sweep(path, threads=2)
    ours = pyarrow.table(rows)
    assert_same_bits(ours, theirs)
    assert ours.num_rows == 3
    assert ours.column("index").to_pylist() == [0, 1, 2]
    assert ours.column("templates.quadrotor.observer.RangeObserver.gamma").to_pylist() == [3.0, 5.0, 8.0]
    assert ours.column("status").to_pylist() == ["ok", "ok", "ok"]
    assert ours.column("t_end").to_pylist() == [0.5, 0.5, 0.5]
    # the same sweep given as text, writing its folder
    again = cohort.sweep(SWEEP.format(base=PAPER), threads=1, out=tmp_path / "py")
    assert_same_bits(pyarrow.table(again), theirs)
    assert_same_bits(pyarrow.parquet.read_table(tmp_path / "py" / "runs.parquet"), theirs)


def test_a_sweep_with_a_wrong_path_raises_a_located_spec_error(tmp_path):
    text = SWEEP.format(base=PAPER).replace("RangeObserver.gamma", "RangeObserver.gama")
    path = tmp_path / "bad.ron"
    path.write_text(text)
    try:
        cohort.sweep(path)
    except cohort.SpecError as e:
        assert e.file == str(path)
        assert e.line == 5
        assert "gama" in e.message and "`gamma`" in e.message
    else:
        raise AssertionError("no SpecError")


def test_list_plugins_names_the_range_observer_with_its_fields_and_contract():
    every = cohort.list_plugins()
    plugins = {(p["kind"], p["name"]): p for p in every}
    assert len(plugins) == len(every)
    observer = plugins[("Observer", "RangeObserver")]
    assert observer["kind"] == "Observer"
    assert observer["field"].split(", ") == ["observer", "reference.observer"]
    fields = {f["name"]: f for f in observer["fields"]}
    assert {"alpha", "gamma", "sign", "initial_range", "excitation"} <= set(fields)
    assert fields["alpha"]["default"] is None  # required
    writes = {s["name"] for s in observer["contract"] if s["access"] == "Write"}
    assert "range_estimate" in writes
    listed = run_cli("list-plugins").stdout
    # every plugin line of `cohort list-plugins` (two spaces, the name, its summary)
    names = [line.split()[0] for line in listed.splitlines() if line.startswith("  ") and not line.startswith("   ")]
    # the package has one plugin more than the command line: the protocol of its Python laws
    assert ("Protocol", "PythonLaw") in plugins
    assert sorted(names + ["PythonLaw"]) == sorted(name for _, name in plugins)
