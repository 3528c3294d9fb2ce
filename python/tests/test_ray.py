"""examples/python/ray_sweep.py on a Ray head this test starts on the loopback interface and
stops after: the merged rows of the sweep's shards equal those `cohort sweep` writes."""

import os
import pathlib
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

import pyarrow
import pyarrow.parquet
import pytest
import ray  # noqa: F401  (installed with the tests' packages: its `ray` program starts the head)

from conftest import PAPER, ROOT, run_cli
from test_tables import assert_same_bits

EXAMPLE = ROOT / "examples" / "python" / "ray_sweep.py"
RAY = pathlib.Path(sys.executable).parent / "ray"

# eight runs of 0.5 s: four shards of two
SWEEP = """(
    base: "{base}",
    seed: 11,
    set: {{"time.duration": 0.5}},
    vary: [
        Grid({{"templates.quadrotor.observer.RangeObserver.gamma": [3.0, 5.0]}}),
        Random(draws: 4, per: {{"agents[*].initial.position": Offset(Uniform(-0.5, 0.5))}}),
    ],
)
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def group(pgid: int) -> list[int]:
    """The processes of a process group (from /proc)."""
    out = []
    for entry in pathlib.Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            # pid (comm) state ppid pgrp ...: comm may hold spaces, so split after its ')'
            if int(stat.rsplit(")", 1)[1].split()[2]) == pgid:
                out.append(int(entry.name))
    return out


def listening(pids: list[int]) -> list[str]:
    """The local addresses (hex, as /proc/net/tcp writes them) of the TCP sockets these
    processes listen on."""
    inodes = set()
    for pid in pids:
        try:
            for fd in pathlib.Path(f"/proc/{pid}/fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("socket:["):
                    inodes.add(target[8:-1])
        except OSError:
            continue
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in pathlib.Path(table).read_text().splitlines()[1:]:
            field = line.split()
            if field[3] == "0A" and field[9] in inodes:  # 0A: LISTEN
                out.append(field[1].split(":")[0])
    return out


# 127.0.0.1, ::ffff:127.0.0.1 and ::1 as /proc/net/tcp and tcp6 write them
LOOPBACK = {"0100007F", "0000000000000000FFFF00000100007F", "00000000000000000000000001000000"}


def stop(head: subprocess.Popen) -> None:
    """Stops every process of the head's group (they are this test's alone): SIGTERM, then
    SIGKILL for what is left after a few seconds (Ray drains for up to 30 s otherwise)."""
    pgid = head.pid  # the head leads its own session and group
    for sig, wait in ((signal.SIGTERM, 3.0), (signal.SIGKILL, 10.0)):
        try:
            os.killpg(pgid, sig)
        except ProcessLookupError:
            pass
        deadline = time.monotonic() + wait
        while time.monotonic() < deadline:
            head.poll()
            if not group(pgid):
                return
            time.sleep(0.2)


def test_ray_shards_merge_into_the_command_lines_table(tmp_path):
    sweep = tmp_path / "sweep.ron"
    sweep.write_text(SWEEP.format(base=PAPER))
    done = run_cli("sweep", str(sweep), "--out", str(tmp_path / "cli"), "-q", "--no-figures")
    assert done.returncode == 0, done.stderr
    theirs = pyarrow.parquet.read_table(tmp_path / "cli" / "runs.parquet")
    assert theirs.num_rows == 8

    port = free_port()
    # a short folder: Ray's socket paths must stay under the 107 bytes of a Unix socket name
    temp = pathlib.Path(tempfile.mkdtemp(prefix="cohort-ray-", dir="/tmp"))
    env = dict(os.environ)
    env.update(
        {
            # a token of this test's own (Ray's token authentication stays on)
            "RAY_AUTH_TOKEN": secrets.token_hex(32),
            # every address loopback: Ray otherwise replaces 127.0.0.1 by the machine's address
            "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0",
            "RAY_USAGE_STATS_ENABLED": "0",
        }
    )
    env.pop("RAY_ADDRESS", None)
    head = subprocess.Popen(
        [str(RAY), "start", "--head", "--block", "--node-ip-address=127.0.0.1", f"--port={port}"]
        + ["--include-dashboard=false", "--num-cpus=2", "--disable-usage-stats", f"--temp-dir={temp}"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        started, log = time.monotonic(), []
        for line in head.stdout:
            log.append(line)
            if "Ray runtime started" in line:
                break
            assert time.monotonic() - started < 90, "".join(log)
        else:
            pytest.fail("the Ray head stopped:\n" + "".join(log))
        # every socket the head's processes listen on is on the loopback interface
        addresses = listening(group(head.pid))
        assert addresses, "the head listens on no TCP socket"
        assert set(addresses) <= LOOPBACK, addresses

        out = tmp_path / "ray.parquet"
        env["RAY_ADDRESS"] = f"127.0.0.1:{port}"
        done = subprocess.run(
            [sys.executable, str(EXAMPLE), str(sweep), str(out), "--shards", "4"],
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert done.returncode == 0, done.stdout + done.stderr
        assert "wrote" in done.stdout and "merged from 4 shards" in done.stdout
        for k in range(1, 5):
            assert f"shard {k}/4: 2 runs" in done.stdout
        ours_rows = pyarrow.parquet.read_table(out)
        # every column, floats bit for bit (the table has no wall-clock column)
        assert_same_bits(ours_rows, theirs)
        assert ours_rows.column("index").to_pylist() == list(range(8))
    finally:
        stop(head)
        left = group(head.pid)
        head.stdout.close()
        shutil.rmtree(temp, ignore_errors=True)
    assert left == [], f"Ray processes left running: {left}"
