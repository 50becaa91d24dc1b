"""Interrupted sweeps: kill -9, Ctrl-C and SIGTERM leave no half-written file and no
worker behind, a rerun resumes, and a second run into the same directory is refused.

Each test starts ``csm-bench run`` in its own session (process group), waits until the
cache holds some finished tasks, signals the whole group or the parent alone, and
checks what is on disk and which processes are left.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from cli_helpers import console_status_when_interrupted

import synthetic
from bench_common.lock import LOCK_NAME
from benchmarks.running import engine
from benchmarks.running.engine import RunInterrupted
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import load_profile
from benchmarks.running.runner import run_profile

# 3 shapes x 4 levels x 3 seeds x 3 methods + tuning: 156 tasks, several seconds on
# two workers, so a signal lands mid-sweep.
PROFILE = textwrap.dedent(
    """
    name = "resume"
    size = [128, 128]
    seeds = [0, 1, 2]
    tuning_seeds = [100]

    [[methods]]
    name = "csm"
    tune = true

    [[methods]]
    name = "sobel"
    params = { threshold = "matlab", thinning = true }

    [[methods]]
    name = "canny"
    params = { thresholds = "matlab" }

    [[scenes]]
    group = "shapes"
    shapes = ["rectangle", "triangle", "circle"]
    degradations = { gaussian_noise = [0, 10, 20, 40] }
    tune = true
    """
)
TOTAL_TASKS = 3 * 4 * 3 * 3 + 3 * 4 * 3 * 1 + 3 * 4 * 1 * 1  # default + tuned + sweeps
SUMMARY = re.compile(r"(\d+) tasks: (\d+) computed, (\d+) cached")
INTERRUPTED = re.compile(
    r"csm-bench run: interrupted: (\d+)/(\d+) tasks finished and cached in (.+); "
    r"run the same command again to resume\."
)
CACHE_NAME = re.compile(r"^[0-9a-f]{64}\.json$")


def _csm_bench() -> str:
    exe = shutil.which("csm-bench")
    if exe is None:
        pytest.fail("csm-bench is not on PATH: pip install -e .")
    return exe


def _command(profile: Path, out: Path, *extra: str) -> list[str]:
    return [
        _csm_bench(),
        "run",
        "--profile",
        str(profile),
        "--out",
        str(out),
        "--no-report",
        "--no-progress",
        "--workers",
        "2",
        *extra,
    ]


def _finished(out: Path) -> list[Path]:
    cache = out / "cache"
    return [p for p in cache.iterdir() if CACHE_NAME.match(p.name)] if cache.is_dir() else []


def _start_and_wait(command: list[str], out: Path, *, entries: int = 15):
    """Start ``command`` in a new session; return it once ``entries`` tasks are cached."""
    proc = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    deadline = time.monotonic() + 60
    while len(_finished(out)) < entries:
        if proc.poll() is not None:
            pytest.fail(f"the run ended before it could be interrupted: {proc.communicate()}")
        if time.monotonic() > deadline:
            os.killpg(proc.pid, signal.SIGKILL)
            pytest.fail("no cache entries after 60 s")
        time.sleep(0.02)
    return proc


def _assert_clean(out: Path) -> int:
    """Every cache entry parses; no result table without metadata; returns the entries."""
    entries = _finished(out)
    for path in entries:
        data = json.loads(path.read_text())
        assert data["rows"], path
        assert set(data["columns"]) == set(data["rows"][0])
    others = [p.name for p in (out / "cache").iterdir() if not CACHE_NAME.match(p.name)]
    # A SIGKILL mid-write can only leave a hidden temporary, never a readable entry.
    assert all(name.startswith(".") for name in others), others
    assert not (out / "results.csv").exists()
    assert not (out / "metadata.json").exists()
    return len(entries)


def _temporaries(out: Path) -> list[str]:
    """Hidden files left in ``out``: temporaries, or a lock file a run failed to remove."""
    return [p.name for p in out.rglob(".*") if p.is_file()]


def _alive(pid: int) -> bool:
    """Whether ``pid`` runs; a zombie (exited, not yet reaped by its new parent) does not."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def _children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (the pool workers of a run)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:  # ended meanwhile
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:  # ended meanwhile
        return ""


def _workers(pid: int) -> list[int]:
    """The pool workers of a run: its children, or the fork server's (not the server
    itself, nor multiprocessing's resource tracker)."""
    workers = []
    for child in _children(pid):
        command = _cmdline(child)
        if "multiprocessing.forkserver" in command:
            workers += _children(child)
        elif "multiprocessing.resource_tracker" not in command:
            workers.append(child)
    return workers


def _wait_gone(pids: list[int], seconds: float) -> list[int]:
    """The processes of ``pids`` still alive after up to ``seconds``."""
    deadline = time.monotonic() + seconds
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    return [p for p in pids if _alive(p)]


def _without_time(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=["time_s"])


@pytest.fixture(scope="module")
def profile_path(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("profile") / "resume.toml"
    path.write_text(PROFILE)
    return path


@pytest.fixture(scope="module")
def uninterrupted(profile_path, tmp_path_factory) -> pd.DataFrame:
    out = tmp_path_factory.mktemp("uninterrupted")
    with LocalExecutor(workers=1) as executor:
        result = run_profile(load_profile(profile_path), out, executor=executor, progress=False)
    assert result.metadata["tasks"]["total"] == TOTAL_TASKS
    # The report labels degradation axes from the metadata alone (it imports no synthetic).
    unit = synthetic.DEGRADATIONS["gaussian_noise"].unit
    assert unit and result.metadata["degradations"] == {
        "gaussian_noise": {
            "unit": unit,
            "range": [0, synthetic.DEGRADATIONS["gaussian_noise"].maximum],
            "description": synthetic.DEGRADATIONS["gaussian_noise"].description,
            "moves_geometry": False,
        }
    }
    return pd.read_csv(out / "results.csv")


class TestKill:
    def test_sigkill_then_resume(self, profile_path, uninterrupted, tmp_path):
        out = tmp_path / "out"
        proc = _start_and_wait(_command(profile_path, out), out)
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate(timeout=30)
        assert proc.returncode == -signal.SIGKILL
        done = _assert_clean(out)
        assert 0 < done < TOTAL_TASKS

        rerun = subprocess.run(
            _command(profile_path, out), capture_output=True, text=True, timeout=120
        )
        assert rerun.returncode == 0, rerun.stderr
        total, computed, cached = map(int, SUMMARY.search(rerun.stdout).groups())
        assert (total, computed, cached) == (TOTAL_TASKS, TOTAL_TASKS - done, done)
        resumed = pd.read_csv(out / "results.csv")
        pd.testing.assert_frame_equal(_without_time(resumed), _without_time(uninterrupted))
        assert _temporaries(out) == []
        assert len(_finished(out)) == TOTAL_TASKS

        # --force recomputes everything, and the table stays the same.
        forced = subprocess.run(
            _command(profile_path, out, "--force"), capture_output=True, text=True, timeout=120
        )
        assert forced.returncode == 0, forced.stderr
        assert SUMMARY.search(forced.stdout).groups() == (str(TOTAL_TASKS), str(TOTAL_TASKS), "0")
        again = pd.read_csv(out / "results.csv")
        pd.testing.assert_frame_equal(_without_time(again), _without_time(uninterrupted))


class TestCtrlC:
    def test_sigint_stops_with_one_line(self, profile_path, uninterrupted, tmp_path):
        out = tmp_path / "out"
        proc = _start_and_wait(_command(profile_path, out), out)
        # Ctrl-C in a terminal signals the whole foreground group: parent and workers.
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
        assert proc.returncode == 130, stderr
        assert "Traceback" not in stderr
        lines = stderr.strip().splitlines()
        assert len(lines) == 1, stderr
        match = INTERRUPTED.fullmatch(lines[0])
        assert match, lines[0]
        done, total = int(match[1]), int(match[2])
        assert Path(match[3]) == out / "cache"
        assert 0 < done < TOTAL_TASKS
        # The first stage holds the default and sweep tasks; its count is what is cached.
        assert total == TOTAL_TASKS - 3 * 4 * 3
        assert _assert_clean(out) == done
        assert _temporaries(out) == []  # Ctrl-C lets every write finish or clean up

        rerun = subprocess.run(
            _command(profile_path, out), capture_output=True, text=True, timeout=120
        )
        assert rerun.returncode == 0, rerun.stderr
        assert SUMMARY.search(rerun.stdout).groups() == (
            str(TOTAL_TASKS),
            str(TOTAL_TASKS - done),
            str(done),
        )
        resumed = pd.read_csv(out / "results.csv")
        pd.testing.assert_frame_equal(_without_time(resumed), _without_time(uninterrupted))

    def test_a_second_ctrl_c_stops_at_once(self, profile_path, tmp_path):
        # The second Ctrl-C comes while the first waits for the running tasks: the run
        # must still end, with one line, its workers killed, not hang in exit handlers.
        out = tmp_path / "out"
        proc = _start_and_wait(_command(profile_path, out), out)
        workers = _workers(proc.pid)
        assert len(workers) == 2
        os.killpg(proc.pid, signal.SIGINT)
        time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
        assert proc.returncode == 130, stderr
        assert "Traceback" not in stderr and len(stderr.strip().splitlines()) == 1, stderr
        assert _wait_gone(workers, 5) == []
        _assert_clean(out)


class TestSigterm:
    def test_sigterm_to_the_parent_stops_like_ctrl_c(self, profile_path, tmp_path):
        # kill PID, timeout, systemd: the parent alone gets SIGTERM. It must take Ctrl-C's
        # path (one line, cached work kept, workers shut down), not die and orphan them.
        out = tmp_path / "out"
        proc = _start_and_wait(_command(profile_path, out), out)
        workers = _workers(proc.pid)
        assert len(workers) == 2
        os.kill(proc.pid, signal.SIGTERM)
        stdout, stderr = proc.communicate(timeout=60)
        assert proc.returncode == 143, stderr
        lines = stderr.strip().splitlines()
        assert len(lines) == 1, stderr
        match = INTERRUPTED.fullmatch(lines[0])
        assert match, lines[0]
        assert 0 < int(match[1]) < TOTAL_TASKS
        assert _assert_clean(out) == int(match[1])
        assert _wait_gone(workers, 5) == []
        assert _temporaries(out) == []  # the lock file too


class TestOrphans:
    def test_sigkill_of_the_parent_ends_its_workers(self, profile_path, tmp_path):
        # kill -9 of the parent alone cannot be handled: the workers (hundreds of MiB
        # each) must notice and exit by themselves.
        out = tmp_path / "out"
        proc = _start_and_wait(_command(profile_path, out), out)
        workers = _workers(proc.pid)
        assert len(workers) == 2
        try:
            os.kill(proc.pid, signal.SIGKILL)
            proc.communicate(timeout=30)
            assert _wait_gone(workers, 5) == []
        finally:
            for pid in workers:  # do not leave them to the rest of the suite
                if _alive(pid):
                    os.kill(pid, signal.SIGKILL)

    def test_the_fallback_watch_ends_an_orphan(self):
        # Where PR_SET_PDEATHSIG is missing (macOS, BSD), a thread polls the parent:
        # run it alone in a forked child, then kill the parent.
        script = textwrap.dedent(
            """
            import os, sys, threading, time
            from benchmarks.running import executor
            pid = os.fork()
            if pid == 0:
                parent = os.getppid()
                threading.Thread(
                    target=executor._exit_when_orphaned,
                    args=(parent,),
                    kwargs={"interval": 0.05},
                    daemon=True,
                ).start()
                time.sleep(60)
                os._exit(0)
            print(pid, flush=True)
            time.sleep(60)
            """
        )
        parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
        child = int(parent.stdout.readline())
        try:
            time.sleep(0.2)  # the child's watch thread is polling
            assert _alive(child)
            parent.kill()
            parent.wait(timeout=10)
            assert _wait_gone([child], 3) == []
        finally:
            if _alive(child):
                os.kill(child, signal.SIGKILL)
            parent.stdout.close()

    def test_a_worker_whose_parent_is_already_gone_exits(self):
        # A parent killed between the fork and the worker's initialiser: nothing would
        # tell the worker later, so the initialiser itself exits.
        code = "import os; from benchmarks import executor; " + (
            "executor._init_worker(os.getppid() + 100000, 'fork'); print('survived')"
        )
        proc = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=30
        )
        assert (proc.returncode, proc.stdout) == (1, ""), proc


class TestLock:
    def test_a_second_run_into_the_same_out_is_refused(self, tmp_path):
        # Two runs into one --out: the second must not compute every task a second time,
        # nor delete the first's in-flight temporary files as stale. The first is stopped
        # (SIGSTOP) while the second tries, so it cannot finish and free the directory.
        profile = tmp_path / "small.toml"
        small = PROFILE.replace("seeds = [0, 1, 2]", "seeds = [0]")
        profile.write_text(small.replace("[0, 10, 20, 40]", "[0, 10]"))
        out = tmp_path / "out"
        first = _start_and_wait(_command(profile, out), out, entries=3)
        os.killpg(first.pid, signal.SIGSTOP)
        try:
            second = subprocess.run(
                _command(profile, out), capture_output=True, text=True, timeout=120
            )
        finally:
            os.killpg(first.pid, signal.SIGCONT)
        assert second.returncode == 2, second.stderr
        assert second.stdout == ""
        assert second.stderr.strip() == (
            f"csm-bench run: error: Invalid out: {str(out)!r} is in use by another csm-bench "
            f"process (pid {first.pid}); wait for it to finish or choose another directory."
        )
        stdout, stderr = first.communicate(timeout=120)
        assert first.returncode == 0, stderr
        total = 3 * 2 * 3 + 3 * 2 + 3 * 2  # default + tuned + sweeps: each computed once
        assert SUMMARY.search(stdout).groups() == (str(total), str(total), "0")
        assert len(pd.read_csv(out / "results.csv")) == 3 * 2 * 3 + 3 * 2
        assert _temporaries(out) == []
        assert not (out / LOCK_NAME).exists()


class TestTiming:
    def test_first_call_of_a_detector_is_not_timed(self, monkeypatch):
        # A detector whose first call is slow (imports, caches): the timed call must be
        # a later one, in every task, including the first of the process.
        import time as time_module

        import baselines
        from benchmarks.running import tasks
        from benchmarks.running.cases import Case

        class SlowStart(baselines.Detector):
            calls = 0

            def detect(self, image):
                SlowStart.calls += 1
                if SlowStart.calls == 1:
                    time_module.sleep(0.2)
                return np.zeros(image.shape, bool)

            def strength(self, image):
                return np.zeros(image.shape, np.float32)

        detector = SlowStart()
        monkeypatch.setattr(tasks, "detector_for", lambda method, params, **_: detector)
        monkeypatch.setattr(engine, "_WARMED", set())
        case = Case(group="shapes", shape="rectangle", seed=0, size=(32, 32))
        task = tasks.Task("score", case, "slow", "slow", {}, "default", 1.0, "test")
        first = tasks.execute_task(task)[0]["time_s"]
        second = tasks.execute_task(task)[0]["time_s"]
        assert SlowStart.calls == 3  # one untimed warm-up, then one timed call per task
        assert first < 0.1 and second < 0.1


class TestInterruptCount:
    def test_an_entry_written_just_before_ctrl_c_is_counted(
        self, profile_path, tmp_path, monkeypatch
    ):
        # A Ctrl-C held during an entry's rename is raised just after it: the entry is
        # on disk, so the message must count it (it is what a rerun will reuse).
        out = tmp_path / "out"
        written = []
        real = engine._write_entry

        def write_then_ctrl_c(path, key, rows):
            real(path, key, rows)
            written.append(path)
            if len(written) == 3:
                raise KeyboardInterrupt

        monkeypatch.setattr(engine, "_write_entry", write_then_ctrl_c)
        with LocalExecutor(workers=1) as executor, pytest.raises(RunInterrupted) as info:
            run_profile(load_profile(profile_path), out, executor=executor, progress=False)
        assert info.value.done == len(_finished(out)) == 3
        assert info.value.total == TOTAL_TASKS - 3 * 4 * 3


class TestInterruptRule:
    """The program's Ctrl-C rule: the first raises, later ones only run the registered
    actions, and the program leaves Ctrl-C ignored once interrupted."""

    def test_only_the_first_ctrl_c_raises(self):
        import benchmarks.cli as cli

        calls = []
        previous = signal.getsignal(signal.SIGINT)
        with cli._interrupt_handling(final=False):
            with pytest.raises(KeyboardInterrupt):
                signal.raise_signal(signal.SIGINT)
            signal.raise_signal(signal.SIGINT)  # ignored: nothing registered
            with cli.on_repeated_interrupt(lambda: calls.append("kill")):
                signal.raise_signal(signal.SIGINT)
                signal.raise_signal(signal.SIGINT)
            signal.raise_signal(signal.SIGINT)  # the action is no longer registered
            assert cli.interrupted_status() == 130
        assert calls == ["kill", "kill"]
        assert signal.getsignal(signal.SIGINT) is previous

    def test_sigterm_takes_the_same_path_with_its_own_status(self):
        import benchmarks.cli as cli

        with cli._interrupt_handling(final=False):
            with pytest.raises(KeyboardInterrupt):
                signal.raise_signal(signal.SIGTERM)
            signal.raise_signal(signal.SIGINT)  # a later Ctrl-C does not raise either
            assert cli.interrupted_status() == 143

    def test_the_program_leaves_ctrl_c_ignored_once_interrupted(self):
        # An interrupted run has stopped its workers and said so: no moment may remain,
        # up to the interpreter's exit, in which a further Ctrl-C raises.
        import benchmarks.cli as cli

        previous = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
        try:
            with cli._interrupt_handling(final=True):
                with pytest.raises(KeyboardInterrupt):
                    signal.raise_signal(signal.SIGINT)
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
            assert signal.getsignal(signal.SIGTERM) is signal.SIG_IGN
        finally:
            signal.signal(signal.SIGINT, previous[0])
            signal.signal(signal.SIGTERM, previous[1])
        with cli._interrupt_handling(final=True):
            pass  # not interrupted: the handlers come back
        assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == previous

    def test_an_interrupted_command_exits_130_through_console(self, monkeypatch, capsys):
        import argparse

        import benchmarks.cli as cli

        def interrupted(args):
            raise KeyboardInterrupt

        parser = argparse.ArgumentParser()
        parser.set_defaults(func=interrupted, command="x")
        monkeypatch.setattr(cli, "build_parser", lambda: parser)
        monkeypatch.setattr(sys, "argv", ["csm-bench"])
        assert console_status_when_interrupted() == 130
        assert capsys.readouterr().err == "csm-bench: interrupted.\n"
