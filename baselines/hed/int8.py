"""The int8 HED model: its quantisation recipe, its self-check and calibration images.

:func:`quantize` makes the int8 model from the fp32 one and measures it against fp32
on :func:`calibration_images` before it is cached; :func:`int8_self_check` reads that
measurement back from a model's record.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from bench_common.atomic import atomic_path
from bench_common.cpu import isa_class

from ..model_cache import read_record, write_record
from ..onnx_model.session import open_session, require
from .graph import HED_MEAN_BGR

__all__ = ["INT8_TOLERANCE", "calibration_images", "int8_self_check", "quantize"]

#: The int8 model's self-check: the largest mean |int8 - fp32| of the fused probability
#: over :func:`calibration_images` a build accepts. The recipe of :func:`quantize`
#: measures 0.0023 (AMD EPYC, AVX2); 8-bit weights on that CPU, whose u8 x s8 kernels
#: saturate, measured 0.049 and lost every contour.
INT8_TOLERANCE = 0.01


def quantize(fp32: Path, target: Path, *, builder: str) -> None:
    """Static int8 quantisation of ``fp32`` into ``target``, checked before it is cached.

    QDQ format, uint8 activations, per-channel int8 weights in 7 bits (``reduce_range``:
    |w| <= 64), MinMax ranges calibrated on :func:`calibration_images`.

    Why 7-bit weights: on x86 CPUs without VNNI (AVX2, AVX-512 without VNNI)
    onnxruntime multiplies uint8 activations by int8 weights with ``vpmaddubsw``, which
    adds each pair of products into an int16 and saturates. With 8-bit weights a pair
    reaches 2 x 255 x 127 = 64770 and is clipped: on an AMD EPYC (AVX2) that model lost
    every contour (mean |int8 - fp32| 0.049 on the calibration images, tolerance F1 0 on
    the quick profile), while CPUs with VNNI, which add in 32 bits, were fine. With
    |w| <= 64 a pair is at most 2 x 255 x 64 = 32640 <= 32767, so the integer sums are
    exact on every instruction set (AVX2, AVX-512, VNNI, AMX, ARM): the int8 model
    computes the same sums on every CPU, and on the EPYC its output is bit for bit that
    of onnxruntime's exact u8 x u8 kernels. Those kernels (session option
    ``session.x64quantprecision``) rescue 8-bit weights too, but only in sessions that
    set it, and ran 1.3x as fast as fp32 at 640x480 on one core, against 2x here.

    Why QDQ: onnxruntime fuses it into the same integer convolutions as the QOperator
    format, keeps the bilinear resizes in float, and measured closer to fp32 (0.0023
    against 0.0032 with QOperator and 7-bit weights).

    Dynamic quantisation (``quantize_dynamic``) was measured 5x slower than fp32 on
    this network (ConvInteger kernels), so the activations' ranges are calibrated.

    Parameters
    ----------
    fp32, target : Path
        The fp32 model (with its record) and the int8 model to write.
    builder : str
        The recipe's version, recorded with the model
        (:func:`baselines.hed.build.builder_version`).

    Raises
    ------
    ValueError
        When the mean |int8 - fp32| over :func:`calibration_images` exceeds
        :data:`INT8_TOLERANCE`; ``target`` is then left as it was.
    """
    with atomic_path(target) as tmp:
        _quantize_static(fp32, tmp)
        error = _int8_error(fp32, tmp)
        if not error <= INT8_TOLERANCE:
            ort = require("onnxruntime")
            raise ValueError(
                f"The int8 HED model failed its self-check: mean |int8 - fp32| over the "
                f"{len(calibration_images())} calibration images is {error:.4f}, above the "
                f"limit {INT8_TOLERANCE} (onnxruntime {ort.__version__}, CPU class "
                f"{isa_class()}). It was not cached; use the fp32 method 'hed'."
            )
    write_record(
        target,
        source=fp32.name,
        source_sha256=read_record(fp32)["sha256"],
        quantization="onnxruntime quantize_static QDQ, per-channel int8 weights in 7 bits "
        "(reduce_range), uint8 activations, MinMax calibration on calibration_images()",
        self_check={
            "mean_abs_diff": error,
            "limit": INT8_TOLERANCE,
            "images": len(calibration_images()),
            "cpu": isa_class(),
        },
        builder=builder,
    )


def _quantize_static(fp32: Path, out: Path) -> None:
    """onnxruntime's ``quantize_static`` with the recipe of :func:`quantize`."""
    require("onnxruntime")
    import logging

    from onnxruntime.quantization import (
        CalibrationDataReader,
        CalibrationMethod,
        QuantFormat,
        QuantType,
        quantize_static,
    )

    class Reader(CalibrationDataReader):
        def __init__(self):
            self._batches = iter(calibration_images())

        def get_next(self):
            gray = next(self._batches, None)
            return None if gray is None else {"image": _hed_input(gray)}

    # onnxruntime logs a generic "consider pre-processing" warning on every call.
    previous = logging.root.manager.disable
    logging.disable(logging.WARNING)
    try:
        quantize_static(
            str(fp32),
            str(out),
            Reader(),
            quant_format=QuantFormat.QDQ,
            activation_type=QuantType.QUInt8,
            weight_type=QuantType.QInt8,
            per_channel=True,
            reduce_range=True,
            calibrate_method=CalibrationMethod.MinMax,
        )
    finally:
        logging.disable(previous)


def _int8_error(fp32: Path, int8: Path) -> float:
    """Mean |int8 - fp32| of the fused probability over :func:`calibration_images`."""
    # More threads only to be quick: they change no integer sum.
    threads = min(os.cpu_count() or 1, 4)
    sessions = [open_session(path, threads=threads) for path in (fp32, int8)]
    errors = []
    for gray in calibration_images():
        feed = {"image": _hed_input(gray)}
        want, got = (session.run(None, feed)[0] for session in sessions)
        errors.append(np.abs(got - want).mean())
    return float(np.mean(errors))


def _hed_input(gray: np.ndarray) -> np.ndarray:
    """The (1, 3, H, W) input tensor of a uint8 gray image: BGR minus the mean."""
    bgr = np.repeat(gray[:, :, None].astype(np.float32), 3, axis=2)
    bgr -= np.asarray(HED_MEAN_BGR, dtype=np.float32)
    return np.ascontiguousarray(bgr.transpose(2, 0, 1)[None])


def int8_self_check(record: dict) -> dict | None:
    """The self-check an int8 model's record holds, None when it holds none.

    Parameters
    ----------
    record : dict
        A model record (:func:`baselines.model_cache.read_record`).

    Returns
    -------
    dict or None
        ``mean_abs_diff`` (mean |int8 - fp32| over :func:`calibration_images` when it
        was built), ``limit``, ``cpu`` (the instruction-set class it was measured on)
        and ``passed``; None for a record without one (an fp32 model, or an int8 model
        of an older recipe) or with a malformed one.
    """
    check = record.get("self_check")
    try:
        error, limit = float(check["mean_abs_diff"]), float(check["limit"])
    except (TypeError, KeyError, ValueError):
        return None
    cpu = str(check.get("cpu", "unknown CPU class"))
    return {"mean_abs_diff": error, "limit": limit, "cpu": cpu, "passed": error <= limit}


def calibration_images(*, seed: int = 0) -> list[np.ndarray]:
    """Nine 256x256 uint8 gray images for int8 calibration, drawn from ``seed``.

    Piecewise-constant scenes, a rectangle and a disk of random place, size and
    contrast for each noise sigma 0, 15, 30, and three smooth random textures
    covering [0, 255]: sharp straight and curved edges on flat areas, noise and graded
    shading all set the activation ranges.
    """
    from scipy import ndimage

    rng = np.random.default_rng(seed)
    rows, cols = np.mgrid[:256, :256]
    images = []
    for sigma in (0.0, 15.0, 30.0):
        r0, c0 = rng.integers(30, 90, size=2)
        rectangle = (rows >= r0) & (rows < r0 + 120) & (cols >= c0) & (cols < c0 + 130)
        centre, radius = rng.uniform(100, 156, size=2), rng.uniform(40, 90)
        disk = (rows - centre[0]) ** 2 + (cols - centre[1]) ** 2 <= radius**2
        for mask in (rectangle, disk):
            inside, outside = rng.uniform(0, 255, size=2)
            scene = np.where(mask, inside, outside)
            images.append(scene + rng.normal(0.0, sigma, scene.shape))
    for _ in range(3):
        texture = ndimage.gaussian_filter(rng.normal(size=(256, 256)), 4.0)
        images.append((texture - texture.min()) / np.ptp(texture) * 255.0)
    return [np.clip(np.round(im), 0, 255).astype(np.uint8) for im in images]
