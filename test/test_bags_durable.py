"""Durable recordings: ``simulate --bag`` stopped by real signals, recordings that did not finish,
storage files that are not regular files."""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from contextlib import nullcontext
from pathlib import Path

import numpy as np
import pytest

from compass_walker.bags import BagWriter, MissingMetadataError, NotABagError, load
from compass_walker.cli import main

REPO = Path(__file__).resolve().parents[1]
PRESET = REPO / "config" / "uvpdw.yaml"
SUFFIX = {"mcap": ".mcap", "sqlite3": ".db3"}
DEADLINE = 300.0  # s: only a bound on a hung test, never a speed assumption


def _start(bag: Path, storage: str) -> subprocess.Popen:
    """``simulate --bag`` for many steps, in a session of its own (its process group: it and the
    bag writer process it forks)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    return subprocess.Popen(
        [sys.executable, "-m", "compass_walker.cli", "simulate", "--config", str(PRESET), "--steps", "100000",
         "--bag", str(bag), "--storage", storage], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=env, start_new_session=True)


def _wait_for_data(proc: subprocess.Popen, file: Path, size: int) -> None:
    """Poll until the storage file holds ``size`` bytes flushed by the writer (sqlite3: committed,
    no transaction under way: its pages can reach the file before the commit)."""
    journal = file.with_name(file.name + "-journal")
    start = time.monotonic()
    while not (file.is_file() and file.stat().st_size >= size and not journal.exists()):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() - start < DEADLINE, "the recording never reached the file"
        time.sleep(0.05)


def _states_are_consecutive_ticks(data) -> None:
    ticks = np.diff(data.state.stamp_ns)
    assert len(data.state) > 10
    assert np.all(ticks == ticks[0]) and ticks[0] == 1_000_000  # 1 kHz control, no tick lost inside


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
@pytest.mark.parametrize(("sig", "code"), [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_sigterm_and_sigint_close_the_bag_with_every_step(tmp_path: Path, storage: str, sig: int,
                                                          code: int, capsys: pytest.CaptureFixture) -> None:
    bag = tmp_path / "run"
    proc = _start(bag, storage)
    _wait_for_data(proc, bag / f"run{SUFFIX[storage]}", 2_500_000)  # > 2 steps
    if sig == signal.SIGINT:
        os.killpg(proc.pid, sig)  # Ctrl-C: the terminal signals the whole process group
    else:
        proc.send_signal(sig)  # kill PID
    out, err = proc.communicate(timeout=DEADLINE)
    assert proc.returncode == code, err
    assert "Traceback" not in err
    assert f"interrupted by {signal.Signals(sig).name}: bag {bag} closed" in err
    data = load(bag)  # a finished bag: metadata.yaml and index written
    assert data.recovered is None
    _states_are_consecutive_ticks(data)
    printed = [line for line in out.splitlines() if line and not line.startswith(("#", "step"))]
    assert len(printed) == len(data.gait_metrics) >= 1  # every step completed is in the table and the bag
    assert main(["analyze", str(bag)]) == 0
    assert "recovered" not in capsys.readouterr().err


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_after_sigkill_of_the_whole_run_analyze_recovers_the_recording(tmp_path: Path, storage: str,
                                                                      capsys: pytest.CaptureFixture) -> None:
    """SIGKILL of the process group (simulation and bag writer: as a power loss would)."""
    bag = tmp_path / "run"
    file = bag / f"run{SUFFIX[storage]}"
    proc = _start(bag, storage)
    _wait_for_data(proc, file, 600_000)
    on_disk = file.stat().st_size
    os.killpg(proc.pid, signal.SIGKILL)
    proc.communicate(timeout=DEADLINE)
    assert proc.returncode == -signal.SIGKILL
    assert not (bag / "metadata.yaml").exists()
    data = load(bag)
    assert data.recovered and data.recovered.startswith("recovered a truncated bag")
    _states_are_consecutive_ticks(data)
    # what had been flushed before the kill is recovered (a tick of the bag is about 900 bytes)
    assert len(data.state) >= 0.25 * on_disk / 1000
    assert main(["analyze", str(bag)]) == 0
    err = capsys.readouterr().err
    assert f"compass-walker: warning: {bag}: recovered a truncated bag" in err
    assert "Traceback" not in err


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_after_sigkill_of_the_simulation_the_writer_closes_the_bag(tmp_path: Path, storage: str) -> None:
    """The bag writer process outlives a killed simulation: it closes the bag with all it was sent."""
    bag = tmp_path / "run"
    file = bag / f"run{SUFFIX[storage]}"
    proc = _start(bag, storage)
    _wait_for_data(proc, file, 600_000)
    on_disk = file.stat().st_size
    proc.kill()
    proc.communicate(timeout=DEADLINE)  # the writer holds the pipes until it has closed the bag
    assert proc.returncode == -signal.SIGKILL
    data = load(bag)  # a finished bag: metadata.yaml and index written
    assert data.recovered is None
    _states_are_consecutive_ticks(data)
    assert len(data.state) >= 0.25 * on_disk / 1000
    assert len(data.gait_metrics) >= 1


def test_a_killed_bag_writer_stops_the_run_with_the_steps_so_far(tmp_path: Path) -> None:
    bag = tmp_path / "run"
    proc = _start(bag, "mcap")
    _wait_for_data(proc, bag / "run.mcap", 2_500_000)  # > 2 steps
    children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()
    assert len(children) == 1  # the bag writer process
    os.kill(int(children[0]), signal.SIGKILL)
    out, err = proc.communicate(timeout=DEADLINE)
    assert proc.returncode == 2, err
    assert f"compass-walker: error: {bag}: the bag writer process ended (killed by SIGKILL)" in err
    assert "Traceback" not in err
    printed = [line for line in out.splitlines() if line and not line.startswith(("#", "step"))]
    assert len(printed) >= 2  # the steps completed are not lost
    data = load(bag)
    assert data.recovered and len(data.gait_metrics) >= 1


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_every_flush_is_recoverable_while_the_writer_is_open(tmp_path: Path, storage: str) -> None:
    """What a flush wrote is what a recovery reads, with the writer still open (as at a SIGKILL)."""
    bag = tmp_path / "open"
    writer = BagWriter(bag, storage=storage, flush_interval=3600.0).open()
    try:
        for i in range(1, 4):
            for k in range(100):
                writer.write("/controller/commands", i * 1000 + k, {"data": [float(i), float(k)]})
            assert not (bag / "metadata.yaml").exists()
            with pytest.raises(MissingMetadataError) if i == 1 else nullcontext():
                assert len(load(bag).commands) == 100 * (i - 1)  # the last batch is not flushed yet
            writer.flush()
            data = load(bag)
            assert len(data.commands) == 100 * i and data.recovered
            assert data.commands.effort[-1].tolist() == [float(i), 99.0]
    finally:
        writer.close()
    assert load(bag).recovered is None and len(load(bag).commands) == 300


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_finished_bag_without_metadata_is_recovered_whole(tmp_path: Path, storage: str) -> None:
    bag = tmp_path / "run"
    assert main(["simulate", "--config", str(PRESET), "--steps", "1", "--bag", str(bag), "--storage", storage]) == 0
    full = load(bag)
    (bag / "metadata.yaml").unlink()
    recovered = load(bag)
    assert recovered.recovered and "recovered a truncated bag" in recovered.recovered
    assert recovered.definitions == full.definitions
    for key in ("state", "heel_strikes", "applied_torques", "gait_metrics", "config"):
        a, b = getattr(full, key), getattr(recovered, key)
        assert np.array_equal(a.stamp_ns, b.stamp_ns), key
    assert np.array_equal(full.state.x, recovered.state.x)


def test_nothing_to_recover_is_a_clear_error(tmp_path: Path) -> None:
    bag = tmp_path / "run"
    bag.mkdir()
    (bag / "run.mcap").write_bytes(b"\x89MCAP0\r\n\x01\x10\x00")  # the magic, then a cut header record
    with pytest.raises(MissingMetadataError, match="no complete message to recover"):
        load(bag)


@pytest.mark.parametrize("name", ["run.mcap", "run.db3", "metadata.yaml"])
def test_a_fifo_in_a_bag_is_refused_naming_it(tmp_path: Path, name: str, capsys: pytest.CaptureFixture) -> None:
    bag = tmp_path / "run"
    assert main(["simulate", "--config", str(PRESET), "--steps", "1", "--bag", str(bag)]) == 0
    capsys.readouterr()
    target = bag / name
    if target.exists():
        shutil.move(target, tmp_path / "moved")
    os.mkfifo(target)
    with pytest.raises(NotABagError, match="not a regular file"):
        load(bag)
    assert main(["analyze", str(bag)]) == 2  # does not block on the FIFO
    assert capsys.readouterr().err.startswith(f"compass-walker: error: {target}: is not a regular file")
