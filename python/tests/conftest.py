"""Shared fixtures: the repository's root, the command-line program, short specs."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAPER = ROOT / "specs" / "paper_section5.ron"


def cohort_bin() -> pathlib.Path:
    """The `cohort` program: $COHORT_BIN (the Rust test sets it), else the release build."""
    named = os.environ.get("COHORT_BIN")
    candidates = [pathlib.Path(named)] if named else []
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    candidates.append(target / "release" / "cohort")
    for c in candidates:
        if c.is_file():
            return c
    pytest.fail(f"no cohort program at {candidates}: build it with `cargo build --release -p cohort-cli`")


def run_cli(*args: str) -> subprocess.CompletedProcess[str]:
    """Runs the command-line program, its output captured."""
    return subprocess.run([str(cohort_bin()), *args], capture_output=True, text=True, timeout=600)


@pytest.fixture
def paper_text() -> str:
    return PAPER.read_text()


def paper_with_command_offsets(seconds: float | None = None) -> "cohort.Spec":
    """The paper's scenario with an action input on every vehicle: an `External` sensor of
    `command_offset` and the formation law wrapped in `CommandOffset` (as the Rust tests'
    `util::paper_with_command_offsets`)."""
    import cohort

    text = PAPER.read_text()
    law = 'protocol: {"SlotineLiFormation": (alpha_1: 2.0, k_1: 3.0, alpha_2: 3.0, k_2: 3.0)},'
    sensors = 'sensors: [{"Attitude": ()}, {"AngularRate": ()}, {"BodyVelocity": ()}],'
    for old in (law, sensors):
        assert old in text, f"the paper's spec has no `{old}`"
    text = text.replace(law, law.replace("protocol: ", 'protocol: {"CommandOffset": (protocol: ').rstrip(",") + ")},")
    text = text.replace(
        sensors,
        sensors.replace(
            '{"BodyVelocity": ()}]',
            '{"BodyVelocity": ()}, {"External": (signal: "command_offset", initial: [0.0, 0.0, 0.0])}]',
        ),
    )
    spec = cohort.load(text=text, name="paper_with_command_offsets")
    if seconds is not None:
        spec.set("time.duration", seconds)
    return spec
