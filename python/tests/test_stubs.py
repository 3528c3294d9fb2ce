"""The type stubs match the extension (mypy's stubtest)."""

import subprocess
import sys


def test_stubtest_passes():
    done = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "cohort", "--ignore-missing-stub"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stdout + done.stderr
