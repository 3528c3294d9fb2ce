"""The examples of examples/python/, run short: the figures hold the tables' numbers, the
histogram counts every complete run, the tuned gain is a minimum inside its bracket."""

import importlib.util
import pathlib
import struct
import sys

import numpy
import pyarrow
import pyarrow.compute
import pytest

import cohort
from conftest import PAPER, ROOT

EXAMPLES = ROOT / "examples" / "python"


def example(name: str):
    """An example file imported as a module."""
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def png_size(path: pathlib.Path) -> tuple[int, int]:
    """The width and height of a PNG file (its IHDR chunk), after checking its signature."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_fig5_draws_every_agents_position_and_attitude_errors_from_the_table(tmp_path, capsys):
    fig5 = example("fig5")
    png = tmp_path / "fig5.png"
    assert fig5.main([str(png), "--duration", "6"]) == 0
    assert png_size(png) == (1200, 800)
    assert png.stat().st_size > 50_000  # six panels of curves, not an empty canvas
    assert "wrote" in capsys.readouterr().out

    spec = cohort.load(PAPER)
    spec.set("time.duration", 6.0)
    run = cohort.run(spec)
    agents = pyarrow.table(run.agents)
    names = ["uav1", "uav2", "uav3", "uav4", "auv5"]
    fig = fig5.figure(run)
    panels = fig.axes
    assert len(panels) == 6
    left = [(panels[2 * r], c) for r, c in enumerate(["formation_error_x", "formation_error_y", "formation_error_z"])]
    right = [(panels[2 * r + 1], a) for r, a in enumerate(["phi", "theta", "psi"])]
    for ax, column in left + right:
        curves = [line for line in ax.get_lines() if line.get_gid() != "switch"]
        assert [line.get_label() for line in curves] == names
        # the topology switches at t = 5 s (G1 -> G2), one dashed line
        switches = [line.get_xdata()[0] for line in ax.get_lines() if line.get_gid() == "switch"]
        assert switches == [5.0]
        for name, line in zip(names, curves):
            rows = agents.filter(pyarrow.compute.equal(agents.column("agent"), name))
            assert numpy.array_equal(line.get_xdata(), rows.column("t").to_numpy())
            if column.startswith("formation_error"):
                # the table's column itself, bit for bit
                assert numpy.array_equal(line.get_ydata(), rows.column(column).to_numpy())
            else:
                error = rows.column(column).to_numpy() - rows.column(column + "_d").to_numpy()
                wrapped = numpy.angle(numpy.exp(1j * error))
                assert numpy.allclose(line.get_ydata(), wrapped, rtol=0, atol=1e-12)
                assert numpy.all(numpy.abs(line.get_ydata()) <= numpy.pi)
    # the final position errors of the figure are those of the summary
    final = {a["name"]: a["final_formation_error"] for a in run.summary["summary"]["agents"]}
    for k, name in enumerate(names):
        xyz = [ax.get_lines()[k].get_ydata()[-1] for ax, _ in left]
        assert numpy.hypot.reduce(xyz) == pytest.approx(final[name], rel=1e-12)


def test_monte_carlo_histogram_counts_every_complete_run(tmp_path):
    mc = example("monte_carlo")
    png = tmp_path / "mc.png"
    args = ["--draws", "12", "--duration", "1", "--metric", "formation_final_error", "--bins", "6", "--threads", "2"]
    assert mc.main([str(png), *args]) == 0
    assert png_size(png) == (800, 500)
    assert png.stat().st_size > 10_000

    # the edited copy of the sweep file: 12 runs of 1 s, as in the file otherwise
    text = mc.sweep_text(mc.SWEEP, 12, 1.0)
    assert '"time.duration": 1.0' in text and "draws: 12" in text and str(PAPER) in text
    rows = cohort.sweep(text, threads=2)
    table = pyarrow.table(rows)
    assert table.num_rows == 12
    assert table.column("t_end").to_pylist() == [1.0] * 12
    complete = [r for r in table.to_pylist() if r["status"] == "ok" and r["formation_final_error"] is not None]
    assert len(complete) == 12
    fig, counts = mc.histogram(rows, "formation_final_error", bins=6)
    assert len(counts) == 6
    assert counts.sum() == len(complete)
    # the bars span the values
    (bars,) = fig.axes[0].containers
    lefts = [b.get_x() for b in bars]
    values = [r["formation_final_error"] for r in complete]
    # a bar's left is its centre less half its width, so the edges agree to rounding
    assert lefts[0] == pytest.approx(min(values), rel=1e-12)
    assert bars[-1].get_x() + bars[-1].get_width() == pytest.approx(max(values), rel=1e-12)


def test_tune_gain_finds_a_minimum_strictly_inside_its_bracket(capsys):
    tune_gain = example("tune_gain")
    spec = cohort.load(PAPER)
    spec.set("time.duration", 6.0)
    low, high = 0.5, 3.0
    found = tune_gain.tune(spec, tune_gain.GAIN, low, high, tolerance=1e-2)
    assert found.converged
    assert low < found.gain < high
    assert found.objective <= found.at_low and found.objective <= found.at_high
    # an interior optimum: no better a little to either side, and far better than the ends
    for step in (-0.1, 0.1):
        assert found.objective <= tune_gain.objective(spec, tune_gain.GAIN, found.gain + step)
    assert found.objective < 0.5 * min(found.at_low, found.at_high)
    # the objective is the largest final formation error of a run with that gain
    trial = spec.copy()
    trial.set(tune_gain.GAIN, found.gain)
    run = cohort.run(trial)
    assert found.objective == max(a["final_formation_error"] for a in run.summary["summary"]["agents"])
    assert tune_gain.main(["--duration", "6", "--tolerance", "0.01"]) == 0
    said = capsys.readouterr().out
    assert said.startswith(f"{tune_gain.GAIN} = ") and "converged" in said and "NOT" not in said
