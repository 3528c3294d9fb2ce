"""A run releases the GIL, stops on Ctrl-C with its files complete, and reports divergence
without raising."""

import _thread
import json
import threading
import time

import pyarrow.parquet
import pytest

import cohort
from conftest import PAPER


def long_spec(seconds: float) -> cohort.Spec:
    spec = cohort.load(PAPER)
    spec.set("time.duration", seconds)
    return spec


def test_ctrl_c_raises_keyboard_interrupt_after_the_recorders_finish(tmp_path):
    spec = long_spec(2000.0)  # about a minute of simulation: stopped long before its end
    timer = threading.Timer(0.5, _thread.interrupt_main)
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        cohort.run(spec, out=tmp_path / "run", format="parquet")
    timer.cancel()
    assert time.monotonic() - started < 30.0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    assert 0.0 < summary["t_reached"] < 2000.0
    # the tables were closed: readable, up to the last sample
    agents = pyarrow.parquet.read_table(tmp_path / "run" / "agents.parquet")
    last = agents.column("t").to_pylist()[-1]
    assert last == summary["last_sample_t"]
    assert last <= summary["t_reached"]
    assert agents.num_rows == 5 * summary["summary"]["samples"]


def test_another_python_thread_runs_while_a_run_runs():
    spec = long_spec(20.0)
    count = 0
    running = threading.Event()
    done = threading.Event()

    def counter() -> None:
        nonlocal count
        running.set()
        while not done.is_set():
            count += 1

    thread = threading.Thread(target=counter)
    thread.start()
    running.wait()
    before = count
    started = time.monotonic()
    run = cohort.run(spec, threads=1)
    wall = time.monotonic() - started
    during = count - before
    done.set()
    thread.join()
    assert run.status == "ok"
    # the counter counted through the run: with the GIL held it would stand still
    assert wall > 0.05
    assert during > 10_000, (during, wall)


def test_progress_calls_back_with_the_simulated_time():
    seen: list[float] = []
    spec = long_spec(20.0)
    cohort.run(spec, progress=seen.append)
    assert seen, "no progress reported"
    assert seen[-1] == 20.0
    assert seen == sorted(seen)


def test_an_error_in_the_progress_callable_stops_the_run_and_reaches_the_caller(tmp_path):
    def fail(t: float) -> None:
        raise ValueError(f"stop at {t}")

    with pytest.raises(ValueError, match="stop at"):
        cohort.run(long_spec(2000.0), out=tmp_path / "run", progress=fail)
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"] == "interrupted"


def test_a_diverged_run_reports_its_status_without_raising():
    spec = cohort.load(PAPER)
    # the leader circles at 10 m above the origin: uav3's slot lies beyond 11 m from it
    spec.set("bounds", "(position: 11.0)", raw=True)
    spec.set("time.duration", 5.0)
    run = cohort.run(spec)
    assert run.status == "diverged"
    assert run.error is not None and "beyond its bound" in run.error
    summary = run.summary
    assert summary["status"] == "diverged"
    assert summary["error"] == run.error
    assert "`uav3`" in run.error
    assert summary["t_reached"] == 2.13
    # the tables hold the samples up to where it stopped: t = 0, 0.01, ..., 2.12 s
    assert summary["last_sample_t"] == 2.12
    assert run.agents.column("t")[-1] == 2.12
    assert run.agents.num_rows == 213 * 5
