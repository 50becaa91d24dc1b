"""A walking sequence as files: a lossless video plus every frame's ground truth, and back.

:func:`write_sequence` writes, into one folder (``csm-bench generate --sequence``):

* ``sequence.mkv``: the frames, FFV1 in Matroska (lossless: reading it back with
  OpenCV gives every frame's pixels exactly; a gray frame is stored in the three
  channels, and ``cv2.COLOR_BGR2GRAY`` gives it back);
* ``frame_<k>.png``, ``frame_<k>_contour.png``, ``frame_<k>_mask.png``,
  ``frame_<k>_ground.png`` and ``frame_<k>.json`` per frame: the scene files of
  :func:`synthetic.scene_files` (the sidecar lists the critical parts' pixels);
* ``motion.npz``: for each frame ``k >= 1``, the array ``"<k>"`` of float64, shape
  (H, W, 2): where each pixel of frame ``k - 1`` is in frame ``k``
  (:func:`synthetic.walk.motion`, NaN for the sky), which flicker needs;
* ``sequence.json``: the manifest (:data:`FORMAT`): obstacle, size, fps, seed, the
  scene's parameters, the degradations, the video's name and codec, and per frame its
  time, camera (height, pitch, hfov, x, y, roll), distance to the obstacle and files.

:func:`read_sequence` gives back the truth of every frame
(:class:`benchmarks.running.sequences.FrameTruth`, read frame by frame,
:class:`SequenceTruth`) and the manifest.
"""

from __future__ import annotations

import json
import math
import shutil
import zipfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from bench_common.atomic import atomic_path, atomic_write_bytes, atomic_write_json
from benchmarks.running.sequences import FrameTruth, iter_truth

__all__ = [
    "CODEC",
    "FORMAT",
    "MANIFEST",
    "SequenceTruth",
    "VIDEO",
    "check_video",
    "read_sequence",
    "write_sequence",
]

FORMAT = "csm-bench-sequence"
FORMAT_VERSION = 1
#: File names of the manifest and the video, and the video's FourCC (lossless).
MANIFEST = "sequence.json"
VIDEO = "sequence.mkv"
CODEC = "FFV1"
MOTION = "motion.npz"


def _stem(k: int) -> str:
    return f"frame_{k:04d}"


def write_sequence(frames, out, *, fps=30.0, seed=0, progress=None) -> Path:
    """Write a walking sequence and its truth into the folder ``out`` (every file atomically,
    the manifest last: its presence marks a complete folder).

    The frames are written as they come: a frame's image goes into the video, its files
    are written and its motion field goes into ``motion.npz`` before the next frame is
    taken, and only the frame before it is kept (for the motion). Frames from an iterator
    (:func:`synthetic.walk.iter_sequence`, :func:`benchmarks.running.sequences.degrade_frames`)
    are therefore held a few at a time, whatever their number. The video and the motion
    file are renamed into place once every frame is written, the manifest after them; a
    failure or a Ctrl-C before then leaves no video, no motion file and no manifest (in a
    folder that was there before, the frames' files already written stay, and
    :func:`read_sequence` refuses the folder; a folder it created is removed).

    Parameters
    ----------
    frames : iterable of synthetic.street.StreetScene
        :func:`synthetic.walk.make_sequence`'s frames, clean or degraded (a list or an
        iterator).
    out : str or Path
        The folder (created if needed).
    fps : float, optional
        Frames per second (the video's rate).
    seed : int, optional
        The seed the frames were made with, recorded in the manifest.
    progress : callable, optional
        Called once per frame written (e.g. a progress bar's ``update``).

    Returns
    -------
    Path
        The manifest's path.

    Raises
    ------
    ValueError
        Frames that are not a walking sequence (no frame, or a frame at fault: raised when
        it is reached), or a video OpenCV cannot write.
    """
    from synthetic import scene_files

    out = Path(out)
    # The topmost folder of ``out`` this call creates, removed on a failure: an error
    # leaves no empty or partial folder that was not there before.
    created = next((f for f in reversed((out, *out.parents)) if not f.exists()), None)
    try:
        records = []
        with (
            atomic_path(out / VIDEO) as video_tmp,
            atomic_path(out / MOTION) as motion_tmp,
            zipfile.ZipFile(
                motion_tmp, mode="w", compression=zipfile.ZIP_DEFLATED, allowZip64=True
            ) as motions,
            _VideoWriter(video_tmp, out / VIDEO, fps=fps) as video,
        ):
            for k, (frame, frame_truth) in enumerate(iter_truth(frames, fps=fps)):
                video.write(frame.image)
                stem = _stem(k)
                files = scene_files(frame, stem)
                if k == 0:
                    first = {
                        "obstacle": frame.shape,
                        "size": list(frame.image.shape[:2]),
                        "params": {key: v for key, v in frame.params.items() if key != "camera"},
                        # As the frame's sidecar records them (a step's options when given).
                        "degradations": json.loads(files[f"{stem}.json"])["degradations"],
                    }
                    # An older sequence's manifest goes before the first frame's files: a
                    # write cut short then leaves a folder that read_sequence refuses, not
                    # one that mixes two walks under the old manifest.
                    (out / MANIFEST).unlink(missing_ok=True)
                for file, data in files.items():
                    atomic_write_bytes(out / file, data)
                if frame_truth.motion is not None:
                    _write_member(motions, str(k), frame_truth.motion)
                records.append(
                    {
                        "frame": k,
                        "time_s": frame_truth.time_s,
                        "distance_m": frame_truth.distance_m,
                        "camera": dict(frame.params["camera"]),
                        "stem": stem,
                    }
                )
                if progress is not None:
                    progress()
            if not records:  # before the video and the motion file are renamed into place
                raise ValueError(
                    f"Invalid frames. Should be a non-empty list of scenes. Got: {frames!r}"
                )
        manifest = {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "obstacle": first["obstacle"],
            "size": first["size"],
            "fps": float(fps),
            "seed": int(seed),
            "params": first["params"],
            "degradations": first["degradations"],
            "video": VIDEO,
            "codec": CODEC,
            "lossless": True,
            "motion": MOTION,
            "frames": records,
        }
        return atomic_write_json(out / MANIFEST, manifest)
    except BaseException:
        if created is not None:
            shutil.rmtree(created, ignore_errors=True)
        raise


def _write_member(archive: zipfile.ZipFile, name: str, array: np.ndarray) -> None:
    """``array`` as the member ``name`` of an open ``.npz`` archive, written as
    :func:`numpy.savez_compressed` writes it (``<name>.npy``, zip64, the archive's
    compression), so that :func:`numpy.load` reads it back."""
    with archive.open(f"{name}.npy", mode="w", force_zip64=True) as member:
        np.lib.format.write_array(member, np.asanyarray(array), allow_pickle=False)


class _VideoWriter:
    """``with _VideoWriter(tmp, path, fps=fps) as video``: ``video.write(image)`` appends a
    frame (gray or RGB) to the lossless video at ``tmp``, opened at the first frame's size;
    the writer is released when the block ends. ``path`` (the video's final name) names
    it in errors."""

    def __init__(self, tmp, path, *, fps):
        self.tmp, self.path, self.fps = Path(tmp), Path(path), fps
        self._writer = None

    def __enter__(self):
        return self

    def write(self, image: np.ndarray) -> None:
        import cv2

        from benchmarks.files.imageio import opencv_path

        if self._writer is None:
            height, width = image.shape[:2]
            with opencv_path(self.tmp) as name:
                self._writer = cv2.VideoWriter(
                    name, cv2.VideoWriter_fourcc(*CODEC), self.fps, (width, height)
                )
            if not self._writer.isOpened():
                raise ValueError(f"Could not write the video {str(self.path)!r} ({CODEC})")
        code = cv2.COLOR_GRAY2BGR if image.ndim == 2 else cv2.COLOR_RGB2BGR
        self._writer.write(cv2.cvtColor(image, code))

    def __exit__(self, *exc):
        if self._writer is not None:
            self._writer.release()
        return False


def _fail(path: Path, message: str) -> ValueError:
    return ValueError(f"Invalid sequence folder {str(path)!r}: {message}")


def _check_record(k: int, record) -> None:
    """A manifest's frame ``k``: its number, its files' stem (in the folder) and finite
    time and distance."""
    if not isinstance(record, dict):
        raise ValueError(f"frames[{k}] should be an object. Got: {record!r}")
    if record.get("frame") != k or record.get("stem") != _stem(k):
        raise ValueError(
            f"frames[{k}] should be frame {k} with stem {_stem(k)!r}. "
            f"Got: frame {record.get('frame')!r}, stem {record.get('stem')!r}"
        )
    for key in ("time_s", "distance_m"):
        value = record.get(key)
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"frames[{k}].{key} should be a finite number. Got: {value!r}")


def check_video(video, folder, truth: Sequence) -> None:
    """Check that ``video`` holds the frames of the sequence in ``folder``: as many, of
    the truth's size, and its first frame the same pixels as the folder's first image
    (the video is lossless), so that a video is not scored against another's truth.

    Raises
    ------
    ValueError
        Naming the video and the folder, before any method has run.
    """
    import cv2

    import synthetic
    from benchmarks.files.imageio import opencv_path

    video, folder = Path(video), Path(folder)

    def fail(message: str) -> ValueError:
        return ValueError(
            f"Invalid --truth {str(folder)!r} for the video {str(video)!r}: {message}"
        )

    with opencv_path(video) as name:
        capture = cv2.VideoCapture(name)
    try:
        count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
        ok, first = capture.read()
    finally:
        capture.release()
    if not ok:
        raise fail("the video has no readable frame")
    if count != len(truth):
        raise fail(f"the video should have {len(truth)} frames, as the truth. Got: {count}")
    expected = synthetic.read_scene(folder / _stem(0)).image
    code = cv2.COLOR_BGR2GRAY if expected.ndim == 2 else cv2.COLOR_BGR2RGB
    frame = cv2.cvtColor(first, code)
    if frame.shape != expected.shape:
        raise fail(
            f"its frames should be {expected.shape[1]}x{expected.shape[0]}, as the truth. "
            f"Got: {frame.shape[1]}x{frame.shape[0]}"
        )
    if not np.array_equal(frame, expected):
        raise fail("its first frame is not the truth's first image (another sequence's?)")


class SequenceTruth(Sequence):
    """The truth of the frames of a sequence folder, read one frame at a time.

    ``truth[k]`` reads frame ``k``'s files and its motion field
    (:class:`~benchmarks.running.sequences.FrameTruth`) each time it is asked for, and
    keeps nothing: scoring a long walk frame by frame
    (:func:`benchmarks.running.sequences.score_maps`) holds one frame's truth, not the
    walk's. A slice is the truth of those frames, read the same way.
    :func:`read_sequence` makes one, having read every frame once.
    """

    def __init__(self, folder: Path, manifest: dict, frames: range):
        self._folder, self._manifest, self._frames = folder, manifest, frames

    def __len__(self) -> int:
        return len(self._frames)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return SequenceTruth(self._folder, self._manifest, self._frames[index])
        k = self._frames[index]  # an IndexError ends an iteration
        try:
            return _read_frame(self._folder, self._manifest, k)
        except (OSError, KeyError, TypeError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise _fail(self._folder, f"a file is missing or malformed ({exc})") from None


def _read_frame(folder: Path, manifest: dict, k: int) -> FrameTruth:
    import synthetic

    record = manifest["frames"][k]
    scene = synthetic.read_scene(folder / record["stem"])
    motion = None
    if k:
        with np.load(folder / manifest["motion"], allow_pickle=False) as data:
            motion = data[str(k)]
        if motion.shape != (*scene.contour.shape, 2):
            raise ValueError(f"motion {k} has shape {motion.shape}")
    return FrameTruth(
        obstacle=manifest["obstacle"],
        contour=scene.contour,
        ground=scene.ground,
        parts=scene.parts,
        time_s=float(record["time_s"]),
        distance_m=float(record["distance_m"]),
        motion=motion,
    )


def read_sequence(folder) -> tuple[SequenceTruth, dict]:
    """The truth of every frame of a folder :func:`write_sequence` wrote, and its manifest.

    Every frame's files and motion field are read once here, so that a folder at fault
    is refused at once; the truth returned reads them again frame by frame as it is used
    (:class:`SequenceTruth`), so that a long walk is never held whole. The cost is I/O:
    the folder is read once to check it, then once more per method that scores the walk
    (and ``motion.npz`` is opened once per frame read).

    Parameters
    ----------
    folder : str or Path

    Returns
    -------
    truth : SequenceTruth
        A sequence of :class:`~benchmarks.running.sequences.FrameTruth`, one per frame.
    manifest : dict
        ``sequence.json`` (the video is ``folder / manifest["video"]``).

    Raises
    ------
    ValueError
        No manifest, or a manifest, scene file or motion field that is missing or is not
        what the manifest describes (the message names the folder and the file).
    """
    folder = Path(folder)
    path = folder / MANIFEST
    if not path.is_file():
        raise _fail(folder, f"no {MANIFEST} (write one with csm-bench generate --sequence)")
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _fail(folder, f"{MANIFEST} is not JSON: {exc}") from None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise _fail(folder, f"{MANIFEST} should have format {FORMAT!r}")
    if manifest.get("version") != FORMAT_VERSION:
        raise _fail(
            folder,
            f"unsupported version. Should be {FORMAT_VERSION}. Got: {manifest.get('version')!r}",
        )
    fps = manifest.get("fps")
    if not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
        raise _fail(folder, f"fps should be a positive number. Got: {fps!r}")
    try:
        records = manifest["frames"]
        for k, record in enumerate(records):
            _check_record(k, record)
        truth = SequenceTruth(folder, manifest, range(len(records)))
    except (KeyError, TypeError, ValueError) as exc:
        raise _fail(folder, f"a file is missing or malformed ({exc})") from None
    if not truth:
        raise _fail(folder, "the manifest lists no frames")
    for _ in truth:  # every file read once, none kept
        pass
    return truth, manifest
