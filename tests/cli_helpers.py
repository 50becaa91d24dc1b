"""Helpers of the command-line tests: ``csm-bench`` in-process, its one-line errors, and
the inputs the tests write (a profile, a video) and what they read back (a video)."""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from benchmarks.cli import main

#: A valid profile of two small cases (one method), for tests to run or to break.
TINY_PROFILE = """
name = "tiny"
size = [32, 32]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "sobel"

[[scenes]]
group = "shapes"
shapes = ["circle"]
degradations = { gaussian_noise = [0, 10] }
"""


def run_cli(argv, capsys) -> tuple[int, str, str]:
    """Exit code, stdout, stderr of ``csm-bench ARGV`` (argparse errors included)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(code, err, *needles) -> str:
    """Assert exit code 2 and one line of ``err`` (str or bytes) holding every needle."""
    assert code == 2, err
    err = err.decode() if isinstance(err, bytes) else err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def files(folder: Path) -> list[str]:
    """The names of everything below ``folder`` (none when it does not exist)."""
    return sorted(p.name for p in folder.rglob("*")) if folder.exists() else []


def write_video(path: Path, frames: int = 6, size=(96, 64)) -> Path:
    """A small MJPG video of a bright rectangle moving right on a dark background.

    Written at an ASCII name beside ``path``, then renamed: ``path`` may be a name OpenCV
    cannot open.
    """
    ascii_name = path.with_name("ascii_video.avi")
    writer = cv2.VideoWriter(str(ascii_name), cv2.VideoWriter_fourcc(*"MJPG"), 10.0, size)
    assert writer.isOpened()
    for k in range(frames):
        frame = np.full((size[1], size[0], 3), 30, np.uint8)
        cv2.rectangle(frame, (10 + 2 * k, 16), (40 + 2 * k, 48), (220, 200, 180), -1)
        writer.write(frame)
    writer.release()
    os.replace(ascii_name, path)
    return path


def assert_video_holds(path: Path, images) -> None:
    """Assert that the video at ``path`` holds exactly ``images`` (gray), frame by frame."""
    capture = cv2.VideoCapture(str(path))
    try:
        for k, image in enumerate(images):
            ok, bgr = capture.read()
            assert ok, f"frame {k} missing"
            assert np.array_equal(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY), image), f"frame {k}"
        assert not capture.read()[0], "more frames than images"
    finally:
        capture.release()


def console_status_when_interrupted() -> int:
    """Run ``benchmarks.cli.console()`` (the program, patched by the caller to be
    interrupted); assert that it leaves Ctrl-C ignored; return its exit status. The
    test process's handlers are put back."""
    import signal

    import pytest

    import benchmarks.cli as cli

    previous = signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)
    try:
        with pytest.raises(SystemExit) as info:
            cli.console()
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous[0])
        signal.signal(signal.SIGTERM, previous[1])
    return info.value.code
