"""Errors say where: a bad spec raises SpecError with its file, line and column, the message
the command line prints; a mistyped path of Spec.set raises a located PathError."""

import pytest

import cohort
from conftest import PAPER, run_cli


def line_and_column(text: str, needle: str, offset: int = 0) -> tuple[int, int]:
    """The 1-based line and column of the first `needle` in `text` (plus `offset` characters)."""
    at = text.index(needle) + offset
    line = text.count("\n", 0, at) + 1
    column = at - (text.rfind("\n", 0, at) + 1) + 1
    return line, column


def test_a_bad_spec_raises_spec_error_with_its_line_column_and_the_command_lines_message(tmp_path, paper_text):
    # a misspelt field: a parse error at its name, as for the command line
    bad = paper_text.replace("sample_period: 0.01)", "sample_periode: 0.01)", 1)
    path = tmp_path / "bad.ron"
    path.write_text(bad)
    with pytest.raises(cohort.SpecError) as caught:
        cohort.load(path)
    e = caught.value
    assert (e.line, e.column) == line_and_column(bad, "sample_periode")
    assert (e.line, e.column) == (11, 41)
    assert e.file == str(path)
    assert str(e) == e.message
    assert e.message.startswith(f"{path}:{e.line}:{e.column}: ")
    assert "`sample_periode`" in e.message and "`sample_period`" in e.message
    done = run_cli("check", str(path))
    assert done.returncode == 2
    # the command line prints the same message (its first line, before the excerpt of the text)
    printed = " ".join(done.stderr.split())
    assert " ".join(e.message.split()) in printed.replace("│ ", "").replace(" │", ""), done.stderr


def test_a_spec_given_as_text_is_located_in_its_text():
    text = "(\n  time: (step: 0.001, duration: 1.0, sample_period: 0.01),\n  wrld: (),\n)\n"
    with pytest.raises(cohort.SpecError) as caught:
        cohort.load(text=text, name="tiny")
    e = caught.value
    assert e.file.endswith("tiny.ron")
    assert (e.line, e.column) == (3, 3)
    assert "wrld" in e.message


def test_an_invalid_value_is_raised_by_check_with_its_field(paper_text):
    spec = cohort.load(text=paper_text.replace('"uav2": ["uav1"]', '"uav2": ["uav9"]', 1), name="paper")
    with pytest.raises(cohort.SpecError) as caught:
        spec.check()
    assert "uav9" in caught.value.message


def test_a_mistyped_path_of_set_raises_a_located_path_error(paper_text):
    spec = cohort.load(PAPER)
    with pytest.raises(cohort.PathError) as caught:
        spec.set("templates.quadrotor.observer.RangeObserver.gama", 2.0)
    e = caught.value
    assert isinstance(e, cohort.SpecError)
    assert e.path == "templates.quadrotor.observer.RangeObserver.gama"
    # located at the RangeObserver that has no field `gama`: the quadrotor's, the first
    assert (e.line, e.column) == line_and_column(paper_text, '{"RangeObserver": (', len('{"RangeObserver": '))
    assert e.file == str(PAPER)
    assert "`gamma`" in e.message and "`alpha`" in e.message
    # the spec is unchanged
    assert spec.text == paper_text


def test_set_writes_values_that_the_loader_reads():
    spec = cohort.load(PAPER)
    spec.set("templates.*.observer.RangeObserver.gamma", 7.5)
    spec.set("agents[uav2].initial.position", (3.0, 2.5, 6.0))
    spec.set("time.duration", 0.25)
    spec.set("topology.inactive_edges", "Freeze", raw=True)
    assert spec.text.count("gamma: 7.5") == 2
    assert "position: (3.0, 2.5, 6.0)" in spec.text
    assert "inactive_edges: Freeze" in spec.text
    found = spec.check()
    assert found["agents"] == ["uav1", "uav2", "uav3", "uav4", "auv5"]
    assert found["duration"] == 0.25
    assert found["warnings"] == []
    copy = spec.copy()
    copy.set("time.duration", 0.5)
    assert spec.check()["duration"] == 0.25
    run = cohort.run(spec)
    assert run.summary["steps"] == 250
    assert run.summary["summary"]["samples"] == 26
    assert run.agents.column("t")[-1] == 0.25


def test_a_run_that_cannot_start_raises_run_error(tmp_path):
    spec = cohort.load(PAPER)
    spec.set("time.duration", 0.1)
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    with pytest.raises(cohort.RunError) as caught:
        cohort.run(spec, out=blocker)
    assert "is a file, not a folder" in str(caught.value)
