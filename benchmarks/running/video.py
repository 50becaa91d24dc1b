"""Contour detection on a video or a camera: per-method speed and an annotated video.

Frames are read with ``cv2.VideoCapture``, optionally resized, converted once to RGB
(``input="rgb"``) or to uint8 gray (``input="gray"``) and that same frame is given to
each detector's :meth:`~baselines.base.Detector.detect`. Only that call is timed
(``time.perf_counter``), with OpenCV limited to one thread so that the numbers are
one-core numbers. Each detector first runs once on the first frame, timed apart
(``first_ms``): one-off start-up (numba loading the compiled CSM kernel, a model's first
run) would otherwise weigh on the frames per second of a short video. The annotated
video shows one panel per method: the frame with the detected contours drawn over it,
the method's name and its running frames per second.
"""

from __future__ import annotations

import contextlib
import re
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import cv2
import numpy as np
from tqdm import tqdm

from bench_common.atomic import atomic_path
from bench_common.checks import check_int
from benchmarks.files.imageio import ascii_text, opencv_path
from benchmarks.files.limits import MAX_FRAME_SIDE, MAX_MODEL_PIXELS

__all__ = ["INPUTS", "MethodStats", "annotate", "open_source", "parse_size", "stream"]

#: Container -> FourCC of the annotated video.
FOURCC = {".mp4": "mp4v", ".avi": "MJPG", ".mkv": "MJPG"}
#: Frames read from a camera when no limit is given.
CAMERA_FRAMES = 300
#: Frame kind -> OpenCV conversion of the BGR frame read, done before the timed call.
INPUTS = {"rgb": cv2.COLOR_BGR2RGB, "gray": cv2.COLOR_BGR2GRAY}


@dataclass
class MethodStats:
    """Speed of one method over a stream; ``first_ms`` is the warm-up call, not a frame."""

    method: str
    frames: int
    fps: float
    mean_ms: float
    p95_ms: float
    first_ms: float

    def to_dict(self) -> dict:
        return asdict(self)


def parse_size(text) -> tuple[int, int]:
    """``"640x480"`` -> ``(640, 480)`` (width, height), each side in [1, MAX_FRAME_SIDE].

    Examples
    --------
    >>> parse_size("640x480")
    (640, 480)
    """
    match = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", str(text))
    if not match or not all(1 <= int(side) <= MAX_FRAME_SIDE for side in match.groups()):
        raise ValueError(
            f"Invalid size. Should be WIDTHxHEIGHT like 640x480, each side in "
            f"[1, {MAX_FRAME_SIDE}]. Got: {text!r}"
        )
    return int(match[1]), int(match[2])


def open_source(source) -> tuple[cv2.VideoCapture, bool]:
    """Open a video file or a camera (an integer index, or a string of digits).

    Returns
    -------
    capture : cv2.VideoCapture
    is_camera : bool

    Raises
    ------
    ValueError
        If the file does not exist or the video or camera can't be opened.
    """
    is_camera = isinstance(source, int) or (isinstance(source, str) and source.isdigit())
    if is_camera:
        capture = cv2.VideoCapture(int(source))
        if not capture.isOpened():
            raise ValueError(f"Could not open camera {int(source)}")
        return capture, True
    path = Path(source)
    if not path.is_file():
        raise ValueError(f"Invalid video. No such file: {str(path)!r}")
    with opencv_path(path) as name:
        capture = cv2.VideoCapture(name)
    if not capture.isOpened():
        raise ValueError(f"Could not open the video {str(path)!r} (unknown format or damaged)")
    return capture, False


def annotate(frame_bgr, edges, *, label: str) -> np.ndarray:
    """The frame with ``edges`` drawn in green and ``label`` written top left.

    Parameters
    ----------
    frame_bgr : ndarray of uint8, shape (H, W, 3)
    edges : ndarray of bool, shape (H, W)
    label : str

    Returns
    -------
    ndarray of uint8, shape (H, W, 3)
    """
    panel = frame_bgr.copy()
    panel[np.asarray(edges, dtype=bool)] = (0, 255, 0)
    scale = max(0.4, frame_bgr.shape[0] / 600)
    thickness = max(1, round(scale * 2))
    origin = (8, int(24 * scale) + 4)
    label = ascii_text(label)  # Hershey fonts draw ASCII only
    # Dark outline under the text keeps it readable on any background.
    cv2.putText(panel, label, origin, cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), thickness + 2)
    cv2.putText(panel, label, origin, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), thickness)
    return panel


def _check_model_frames(capture, detectors: dict, size) -> None:
    """Refuse frames too large for a learned model (its memory grows with the pixels):
    unlike ``csm-bench detect``, which scales a photo down, a stream is timed as given."""
    from baselines.onnx_model import SoftMapDetector

    width, height = size or (
        int(capture.get(cv2.CAP_PROP_FRAME_WIDTH)),
        int(capture.get(cv2.CAP_PROP_FRAME_HEIGHT)),
    )
    for name, detector in detectors.items():
        if isinstance(detector, SoftMapDetector) and width * height > MAX_MODEL_PIXELS:
            raise ValueError(
                f"Invalid size for {name}. Should have at most {MAX_MODEL_PIXELS} pixels "
                f"(a learned model; resize the frames with size, --size at the command "
                f"line). Got: {width}x{height}"
            )


def _check_input(input: str, detectors: dict) -> None:
    """Refuse gray frames for a learned model: it was trained on colour, and a gray frame
    would be replicated to three channels (``csm.image.as_rgb``), an input it never saw.
    Its speed does not depend on the frame kind (the same tensor either way)."""
    from baselines.onnx_model import SoftMapDetector

    if not isinstance(input, str) or input not in INPUTS:
        raise ValueError(f"Invalid input. Should be one of {', '.join(INPUTS)}. Got: {input!r}")
    if input == "gray":
        for name, detector in detectors.items():
            if isinstance(detector, SoftMapDetector):
                raise ValueError(
                    f"Invalid input for {name}. Should be 'rgb': a learned model takes the "
                    f"colour frame. Got: {input!r}"
                )


def _timed(detector, image) -> tuple[np.ndarray, float]:
    """The contour map of ``image`` and the seconds ``detector.detect`` took."""
    start = time.perf_counter()
    edges = detector.detect(image)
    return edges, time.perf_counter() - start


@contextlib.contextmanager
def _one_thread():
    before = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        yield
    finally:
        cv2.setNumThreads(before)


def stream(
    source,
    detectors: dict,
    *,
    out=None,
    max_frames: int | None = None,
    size: tuple[int, int] | None = None,
    input: str = "rgb",
    progress: bool = True,
    on_frame=None,
) -> list[MethodStats]:
    """Run detectors on every frame of a video or camera and time them.

    Parameters
    ----------
    source : str, Path or int
        Video file, or camera index.
    detectors : dict
        Name -> :class:`~baselines.base.Detector`.
    out : str or Path, optional
        Annotated video to write (``.mp4``, ``.avi`` or ``.mkv``), atomically.
    max_frames : int, optional
        Stop after this many frames (default: the whole video; 300 for a camera).
    size : (int, int), optional
        Resize frames to (width, height) before detection. A learned model
        (``hed``, ``hed-int8``, ``onnx``) takes frames of at most
        :data:`~benchmarks.files.limits.MAX_MODEL_PIXELS` pixels (2**21: 1920 x 1080 fits).
    input : {"rgb", "gray"}, optional
        The frame every detector is given. ``"rgb"`` (default): the (H, W, 3) uint8 RGB
        frame, which each detector turns into what it needs inside its timed call (``csm``,
        ``sobel`` and ``canny`` into float64 gray, :func:`csm.image.as_gray`). ``"gray"``:
        the (H, W) uint8 luma of ``cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)``, converted once
        per frame outside the timed calls, so that no method pays for it; ``csm`` then runs
        its compiled uint8 kernel. A learned model (``hed``, ``hed-int8``, ``onnx``) needs
        colour and is refused with ``"gray"``. The annotated video is drawn on the colour
        frame either way.
    progress : bool, optional
        Show a tqdm progress bar on stderr.
    on_frame : callable, optional
        Called as ``on_frame(name, edges)`` with each method's contour map of each frame,
        in frame order (not with the warm-up call's), e.g. to score the maps against the
        truth of a generated sequence (``csm-bench stream --truth``).

    Returns
    -------
    list of MethodStats
        One per detector, in the order given: frames, frames per second
        (``frames / total detection time``), mean and 95th-percentile latency in ms,
        and the latency in ms of the warm-up call on the first frame, which the other
        figures leave out.

    Raises
    ------
    ValueError
        For a source that can't be opened, a video without frames, frames too large
        for a learned model, gray frames for a learned model, bad options.
    """
    if not detectors:
        raise ValueError("Invalid detectors. Should name at least one method. Got: {}")
    _check_input(input, detectors)
    if max_frames is not None:
        check_int(max_frames, name="max_frames")
    out = None if out is None else Path(out)
    if out is not None and out.suffix.lower() not in FOURCC:
        raise ValueError(f"Invalid out. Should end in {', '.join(FOURCC)}. Got: {str(out)!r}")
    capture, is_camera = open_source(source)
    if max_frames is None and is_camera:
        max_frames = CAMERA_FRAMES
    latencies = {name: [] for name in detectors}
    first = {}
    try:
        _check_model_frames(capture, detectors, size)
        total = max_frames
        if total is None:
            count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
            total = count if count > 0 else None
        fps_in = capture.get(cv2.CAP_PROP_FPS)
        fps_in = fps_in if fps_in and np.isfinite(fps_in) and fps_in > 0 else 25.0
        with contextlib.ExitStack() as stack:
            stack.enter_context(_one_thread())
            bar = stack.enter_context(
                tqdm(total=total, desc="frames", unit="frame", disable=not progress)
            )
            tmp = stack.enter_context(atomic_path(out)) if out is not None else None
            writer = None
            frames = 0
            while max_frames is None or frames < max_frames:
                ok, frame = capture.read()
                if not ok:
                    break
                if size is not None:
                    frame = cv2.resize(frame, size, interpolation=cv2.INTER_AREA)
                image = cv2.cvtColor(frame, INPUTS[input])
                if not first:
                    first = {name: _timed(d, image)[1] for name, d in detectors.items()}
                panels = []
                for name, detector in detectors.items():
                    edges, seconds = _timed(detector, image)
                    latencies[name].append(seconds)
                    if on_frame is not None:
                        on_frame(name, edges)
                    if tmp is not None:
                        fps = len(latencies[name]) / sum(latencies[name])
                        panels.append(annotate(frame, edges, label=f"{name} {fps:.1f} fps"))
                if tmp is not None:
                    canvas = np.hstack(panels)
                    if writer is None:
                        fourcc = cv2.VideoWriter_fourcc(*FOURCC[out.suffix.lower()])
                        height, width = canvas.shape[:2]
                        with opencv_path(tmp) as name:
                            writer = cv2.VideoWriter(name, fourcc, fps_in, (width, height))
                        if not writer.isOpened():
                            raise ValueError(f"Could not write the video {str(out)!r}")
                    writer.write(canvas)
                frames += 1
                bar.update(1)
            if writer is not None:
                writer.release()
            if frames == 0:
                raise ValueError(f"No frames could be read from {source!r}")
    finally:
        capture.release()
    stats = []
    for name, lat in latencies.items():
        ms = np.asarray(lat) * 1000.0
        stats.append(
            MethodStats(
                method=name,
                frames=int(ms.size),
                fps=float(ms.size / max(ms.sum() / 1000.0, 1e-9)),
                mean_ms=float(ms.mean()),
                p95_ms=float(np.percentile(ms, 95)),
                first_ms=first[name] * 1000.0,
            )
        )
    return stats
