"""bench_common.lock: one writer per directory; a second is refused, a dead owner frees it."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from bench_common.lock import LOCK_NAME, DirectoryInUse, lock_directory

# Holds the lock of a directory until it is killed.
HOLDER = textwrap.dedent(
    """
    import sys, time
    from bench_common.lock import lock_directory
    with lock_directory(sys.argv[1]):
        print("locked", flush=True)
        time.sleep(60)
    """
)


def _refusal(folder, pid) -> str:
    return (
        f"Invalid out: {str(folder)!r} is in use by another csm-bench process (pid {pid}); "
        "wait for it to finish or choose another directory."
    )


class TestLockDirectory:
    def test_held_while_the_block_runs_then_removed(self, tmp_path):
        with lock_directory(tmp_path) as path:
            assert path == tmp_path / LOCK_NAME
            assert path.read_text() == f"{os.getpid()}\n"
            with pytest.raises(DirectoryInUse) as info:
                with lock_directory(tmp_path):
                    pass
            assert str(info.value) == _refusal(tmp_path, os.getpid())
            assert isinstance(info.value, ValueError)
        assert os.listdir(tmp_path) == []
        with lock_directory(tmp_path):  # free again
            pass

    def test_released_on_an_exception(self, tmp_path):
        with pytest.raises(RuntimeError), lock_directory(tmp_path):
            raise RuntimeError
        with lock_directory(tmp_path):
            pass

    def test_name_is_the_parameter_in_the_message(self, tmp_path):
        with lock_directory(tmp_path), pytest.raises(DirectoryInUse, match=r"^Invalid cache_dir: "):
            with lock_directory(tmp_path, name="cache_dir"):
                pass

    def test_a_file_left_by_a_killed_owner_is_not_a_lock(self, tmp_path):
        # The file outlives a kill -9, the lock does not: the next run takes it over.
        (tmp_path / LOCK_NAME).write_text("999999\n")
        with lock_directory(tmp_path) as path:
            assert path.read_text() == f"{os.getpid()}\n"

    def test_another_process_holds_it_until_it_is_killed(self, tmp_path):
        holder = subprocess.Popen(
            [sys.executable, "-c", HOLDER, str(tmp_path)], stdout=subprocess.PIPE, text=True
        )
        try:
            assert holder.stdout.readline() == "locked\n"
            with pytest.raises(DirectoryInUse) as info:
                with lock_directory(tmp_path):
                    pass
            assert str(info.value) == _refusal(tmp_path, holder.pid)
        finally:
            holder.kill()  # SIGKILL: the owner cannot clean up, the kernel drops its lock
            holder.wait(timeout=10)
            holder.stdout.close()
        with lock_directory(tmp_path) as path:
            assert path.read_text() == f"{os.getpid()}\n"
