"""What a call of a Python law costs, against the same law written in Rust.

Runs specs/digital_consensus.ron (three single integrators) for DURATION s with the consensus
law called at every step (period = step = 10 ms), once as a Python law (`@cohort.protocol`)
and once as the Rust `SampledLaw` of examples/sampled_law.rs, and subtracts the same run with
the law called once (period longer than the run): what remains is the cost of the calls. The
runs alternate, REPEAT times each, and the medians are printed side by side.

    python python/benches/law_cost.py   (after `cargo build --release --example sampled_law`)
"""

import os
import pathlib
import statistics
import subprocess
import sys
import time

import numpy as np

import cohort

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPEC = ROOT / "specs" / "digital_consensus.ron"
EXTERNAL = 'sensors: [{"External": (signal: "chain_input", initial: [0.0, 0.0], record: false)}],'
DURATION, REPEAT, STEP = 30.0, 5, 0.01


def python_run(period: float) -> float:
    @cohort.protocol(name="bench", reads=["chain_state"], writes=["chain_input"], period=period)
    def law(t, signals):
        x, a = signals["chain_state"], signals["adjacency"]
        return -2.0 * (a.sum(axis=1)[:, None] * x - a @ x)

    text = SPEC.read_text().replace(EXTERNAL, 'protocol: {"PythonLaw": (law: "bench")},')
    spec = cohort.load(text=text)
    spec.set("time.duration", DURATION)
    sim = cohort.Simulation(spec)
    started = time.perf_counter()
    sim.advance(DURATION)
    return time.perf_counter() - started


def rust_run(period: float) -> float:
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    text = SPEC.read_text().replace("duration: 3.0", f"duration: {DURATION}")
    spec = pathlib.Path("/tmp") / f"law_cost_{os.getpid()}.ron"
    spec.write_text(text)
    started = time.perf_counter()
    subprocess.run([str(target / "release/examples/sampled_law"), str(spec), "2.0", str(period)],
                   check=True, capture_output=True, cwd=ROOT)
    elapsed = time.perf_counter() - started
    spec.unlink()
    return elapsed


def main() -> None:
    calls = round(DURATION / STEP)
    once = 10 * DURATION
    samples: dict[str, list[float]] = {"python": [], "python once": [], "rust": [], "rust once": []}
    for _ in range(REPEAT):
        samples["python"].append(python_run(STEP))
        samples["python once"].append(python_run(once))
        samples["rust"].append(rust_run(STEP))
        samples["rust once"].append(rust_run(once))
    med = {k: statistics.median(v) for k, v in samples.items()}
    py = (med["python"] - med["python once"]) / calls
    rs = (med["rust"] - med["rust once"]) / calls
    print(f"{calls} calls of the law (3 agents), medians of {REPEAT} runs each")
    print(f"  Python law: {med['python']:.3f} s, {med['python once']:.3f} s called once: {py * 1e6:.1f} µs per call")
    print(f"  Rust law:   {med['rust']:.3f} s, {med['rust once']:.3f} s called once: {rs * 1e6:.2f} µs per call")
    if rs > 0:
        print(f"  ratio: {py / rs:.0f}×")
    sys.stdout.flush()


if __name__ == "__main__":
    np.seterr(all="raise")
    main()
