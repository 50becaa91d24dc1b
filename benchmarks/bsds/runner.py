"""Evaluating a method or a folder of prediction maps on a BSDS split, with a cache.

Each image is one task (:class:`BsdsTask`) of the task engine
(:func:`benchmarks.running.engine.run_cached`, on a :mod:`benchmarks.running.executor`): its counts are
stored under ``cache_dir`` keyed by :func:`benchmarks.running.cache_key.cache_key` of
everything that determines them: the code (:func:`~benchmarks.running.cache_key.code_hash`,
a hash of the sources), the protocol (version, thresholds, tolerance, thinning, NMS),
the method's name and every parameter, its model's fingerprint, the CPU class for
methods whose maps depend on it, and the digests of the ground-truth file and of the
image file (or of the prediction file). A rerun reads them back instead of
recomputing; ``force=True`` recomputes. A worker builds the method's detector once
(:func:`benchmarks.running.engine.detector_for`) and reuses it for every image.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from baselines.model_cache import sha256_file
from bench_common.checks import check_int
from benchmarks.bsds.evaluate import (
    PROTOCOL_VERSION,
    ImageCounts,
    evaluate_image,
    normalise_strength,
    summarize,
)
from benchmarks.bsds.loader import BsdsItem, list_bsds, read_boundaries, read_image
from benchmarks.files.imageio import decode_image
from benchmarks.running.cache_key import cache_key, check_worker, code_hash, cpu_class
from benchmarks.running.engine import CachedTask, detector_for, forget_detectors, run_cached
from benchmarks.running.executor import make_executor

__all__ = ["NMS_PARAMS", "BsdsRun", "BsdsTask", "evaluate_split", "read_prediction"]

#: Parameters of :func:`baselines.thinning.edge_nms` under ``nms=True``: those of HED's
#: ``nms_process.m`` (``edgesNmsMex(E, O, 1, 5, 1.01)``).
NMS_PARAMS = {"radius": 1, "border": 5, "multiplier": 1.01}


def _digests(item: BsdsItem, prediction: Path | None) -> dict:
    """The SHA-256 of an image's input files: its ground truth and its image (for a
    method) or its prediction file."""
    files = {"gt_sha256": sha256_file(item.gt_path)}
    if prediction is None:
        files["image_sha256"] = sha256_file(item.image_path)
    else:
        files["prediction_sha256"] = sha256_file(prediction)
    return files


@dataclass(frozen=True)
class BsdsTask(CachedTask):
    """One image of a split, evaluated with a method or a prediction file.

    Its one row: ``image_id``, ``counts`` (:meth:`ImageCounts.to_dict`) and ``seconds``
    (the CPU time of the map and the counts).
    """

    item: BsdsItem
    method: dict | None  # the detector's spec: {"method": name, "params": every one}, or None
    params: dict  # the parameters it is built with, as given
    prediction: Path | None
    protocol: dict
    code: str  # benchmarks.running.cache_key.code_hash
    digests: dict  # _digests of the input files
    model: str = ""  # the detector's fingerprint
    cpu: str = ""  # benchmarks.running.cache_key.cpu_class of the detector

    def key(self) -> str:
        """The cache key: :func:`benchmarks.running.cache_key.cache_key` of this task."""
        return cache_key(
            code=self.code,
            params={"protocol": self.protocol, "method": self.method},
            model=self.model,
            inputs={"image_id": self.item.image_id, **self.digests},
            cpu=self.cpu,
        )

    def compute(self) -> list[dict]:
        """The image's counts.

        Raises
        ------
        ValueError
            When an input file changed since the task was keyed: its counts are not
            those of the digests in the key.
        """
        start = time.process_time()
        boundaries = read_boundaries(self.item.gt_path)
        if self.method is not None:
            detector = detector_for(self.method["method"], self.params, fingerprint=self.model)
            check_worker(detector, model=self.model, cpu=self.cpu)
            image = read_image(self.item.image_path)
            pb = normalise_strength(
                detector.strength(image), strength_range=getattr(detector, "strength_range", None)
            )
        else:
            pb = read_prediction(self.prediction, boundaries[0].shape)
        if self.protocol.get("nms"):
            from baselines.thinning import edge_nms

            # The suppression of the HED/RCF/BDCN evaluation scripts (nms_process.m),
            # applied to method maps and prediction PNGs alike.
            pb = edge_nms(pb, **NMS_PARAMS)
        counts = evaluate_image(
            pb,
            boundaries,
            n_thresholds=self.protocol["n_thresholds"],
            max_dist=self.protocol["max_dist"],
            thin=self.protocol["thin"],
        )
        seconds = time.process_time() - start
        # The files are hashed again: counts of a file that changed while it was read
        # are not stored under its former digest.
        if _digests(self.item, self.prediction) != self.digests:
            raise ValueError(
                f"Invalid BSDS image {self.item.image_id!r}: its files changed during the "
                "evaluation; evaluate again once they no longer change"
            )
        return [{"image_id": self.item.image_id, "counts": counts.to_dict(), "seconds": seconds}]


@dataclass
class BsdsRun:
    """Result of :func:`evaluate_split`."""

    per_image: list[dict]  # image_id, counts (ImageCounts), seconds, cached
    summary: object  # benchmarks.bsds.evaluate.Summary
    protocol: dict
    source: dict


def read_prediction(path, shape) -> np.ndarray:
    """A prediction PNG as a soft map in [0, 1]: 8-bit values / 255 (16-bit / 65535).

    Grey images are used as they are; colour images only if all channels are equal.

    Raises
    ------
    ValueError
        For an unreadable file, unequal colour channels or a size other than ``shape``.
    """
    raw = decode_image(path)  # through bytes: OpenCV crashes on undecodable file names
    if raw.ndim == 3:
        if not all(np.array_equal(raw[..., 0], raw[..., c]) for c in range(1, raw.shape[2])):
            raise ValueError(
                f"Invalid prediction {str(path)!r}: should be a grey image (0-255); "
                "its colour channels differ"
            )
        raw = raw[..., 0]
    if raw.shape != tuple(shape):
        raise ValueError(
            f"Invalid prediction {str(path)!r}: size {raw.shape[1]}x{raw.shape[0]}, "
            f"the image is {shape[1]}x{shape[0]}"
        )
    scale = 65535.0 if raw.dtype == np.uint16 else 255.0
    if raw.dtype not in (np.uint8, np.uint16):
        raise ValueError(f"Invalid prediction {str(path)!r}: 8- or 16-bit PNG expected")
    return raw.astype(np.float64) / scale


def evaluate_split(
    root,
    split: str,
    *,
    method: str | None = None,
    params: dict | None = None,
    predictions=None,
    cache_dir=None,
    workers: int | None = 1,
    executor: str | None = None,
    scheduler: str | None = None,
    limit: int | None = None,
    force: bool = False,
    n_thresholds: int = 99,
    max_dist: float = 0.0075,
    thin: bool = True,
    nms: bool = False,
    progress: bool = True,
) -> BsdsRun:
    """Evaluate a registered method or a folder of PNG maps on a BSDS split.

    Parameters
    ----------
    root, split
        The data set, see :func:`benchmarks.bsds.loader.list_bsds`.
    method : str, optional
        A registered detector (``baselines.get(method, **params)``); its
        ``strength`` is scaled to [0, 1] by
        :func:`~benchmarks.bsds.evaluate.normalise_strength`.
    params : dict, optional
        The detector's parameters.
    predictions : str or Path, optional
        Instead of ``method``: a folder of ``<image_id>.png`` maps, 0-255.
    cache_dir : str or Path, optional
        Where per-image counts are cached; None disables the cache.
    workers : int, optional
        Processes (1: in this process; None: all cores).
    executor, scheduler : str, optional
        Where images run, see :func:`benchmarks.running.executor.make_executor`.
    limit : int, optional
        Evaluate only the first ``limit`` images (sorted by id).
    force : bool, optional
        Recompute even when a cached result exists.
    n_thresholds, max_dist, thin
        The protocol, see :func:`~benchmarks.bsds.evaluate.evaluate_image`.
    nms : bool, optional
        First apply the standard non-maximum suppression of learned edge maps
        (:func:`baselines.thinning.edge_nms` with :data:`NMS_PARAMS`, Dollar's
        ``edgesNms`` as HED, RCF and BDCN are evaluated), to method maps and
        prediction PNGs alike; off by default.
    progress : bool, optional
        Show a tqdm progress bar on stderr.

    Returns
    -------
    BsdsRun
    """
    if (method is None) == (predictions is None):
        raise ValueError("Give exactly one of method or predictions.")
    if limit is not None:
        check_int(limit, name="limit")
    items = list_bsds(root, split)
    if limit is not None:
        items = items[:limit]
    protocol = {
        "version": PROTOCOL_VERSION,
        "n_thresholds": int(n_thresholds),
        "max_dist": float(max_dist),
        "thin": bool(thin),
        "nms": bool(nms),
    }
    if nms:
        # Names the suppression in every cache key: counts cached under the former
        # structure-tensor suppression are not reused.
        protocol["nms_method"] = {"function": "baselines.thinning.edge_nms", **NMS_PARAMS}
    spec = None
    model = cpu = ""
    prediction_dir = None
    if method is not None:
        # Built once in this process, fresh (its model file may have changed since an
        # earlier evaluation): it validates the name and parameters, gives the keys its
        # spec, fingerprint and CPU class, and a worker in this process reuses it.
        forget_detectors()
        detector = detector_for(method, params or {})
        spec = detector.spec()
        model = detector.fingerprint()
        cpu = cpu_class(detector)
        source = {"kind": "method", **spec}
    else:
        prediction_dir = Path(predictions)
        if not prediction_dir.is_dir():
            raise ValueError(
                f"Invalid predictions. Should be a folder of PNG maps. No such folder: "
                f"{str(prediction_dir)!r}"
            )
        missing = [
            i.image_id for i in items if not (prediction_dir / f"{i.image_id}.png").is_file()
        ]
        if missing:
            raise ValueError(
                f"Missing predictions in {str(prediction_dir)!r} for {len(missing)} "
                f"image(s): {', '.join(missing[:5])}{' ...' if len(missing) > 5 else ''}"
            )
        source = {"kind": "predictions", "folder": str(prediction_dir)}
    code = code_hash()
    tasks = []
    for item in items:
        prediction = None if prediction_dir is None else prediction_dir / f"{item.image_id}.png"
        tasks.append(
            BsdsTask(
                item=item,
                method=spec,
                params=dict(params or {}),
                prediction=prediction,
                protocol=protocol,
                code=code,
                digests=_digests(item, prediction),
                model=model,
                cpu=cpu,
            )
        )
    with make_executor(executor, workers=workers, scheduler=scheduler) as pool:
        done = run_cached(
            tasks,
            executor=pool,
            cache_dir=cache_dir,
            force=force,
            progress=progress,
            desc="BSDS images",
            unit="img",
        )
    results = [
        {**row, "counts": ImageCounts.from_dict(row["counts"]), "cached": cached}
        for (row,), cached in zip(done.per_task, done.cached, strict=True)
    ]
    summary = summarize([r["counts"] for r in results])
    return BsdsRun(per_image=results, summary=summary, protocol=protocol, source=source)
