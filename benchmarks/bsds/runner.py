"""Evaluating a method or a folder of prediction maps on a BSDS split, with a cache.

Each image is one task (run by a :mod:`benchmarks.executor`); its counts are stored as
JSON under ``cache_dir`` keyed by :func:`benchmarks.cache_key.cache_key` of everything
that determines them: the code (:func:`~benchmarks.cache_key.code_hash`), the protocol
(version, thresholds, tolerance, thinning, NMS), the method's name and every parameter,
its model's fingerprint, the CPU class for methods whose maps depend on it, and the
digests of the ground-truth file and of the image file (or of the prediction file). A
rerun reads them back instead of recomputing; ``force=True`` recomputes.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from baselines.model_cache import sha256_file
from bench_common.atomic import atomic_write_json
from bench_common.checks import check_int
from benchmarks.cache_key import cache_key, check_worker, code_hash, cpu_class
from benchmarks.executor import make_executor
from benchmarks.imageio import decode_image

from .evaluate import (
    PROTOCOL_VERSION,
    ImageCounts,
    evaluate_image,
    normalise_strength,
    summarize,
)
from .loader import BsdsItem, list_bsds, read_boundaries, read_image

__all__ = ["NMS_PARAMS", "BsdsRun", "evaluate_split", "read_prediction"]

#: Parameters of :func:`baselines.thinning.edge_nms` under ``nms=True``: those of HED's
#: ``nms_process.m`` (``edgesNmsMex(E, O, 1, 5, 1.01)``).
NMS_PARAMS = {"radius": 1, "border": 5, "multiplier": 1.01}


@dataclass(frozen=True)
class _Task:
    item: BsdsItem
    method: dict | None  # {"method": name, "params": {...}} or None
    prediction: Path | None
    protocol: dict
    cache_file: Path | None
    force: bool
    code: str  # benchmarks.cache_key.code_hash
    model: str = ""  # the detector's fingerprint
    cpu: str = ""  # benchmarks.cache_key.cpu_class of the detector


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


def _cache_key(task: _Task) -> str:
    files = {"gt_sha256": sha256_file(task.item.gt_path)}
    if task.method is not None:
        files["image_sha256"] = sha256_file(task.item.image_path)
    else:
        files["prediction_sha256"] = sha256_file(task.prediction)
    return cache_key(
        code=task.code,
        params={"protocol": task.protocol, "method": task.method},
        model=task.model,
        inputs={"image_id": task.item.image_id, **files},
        cpu=task.cpu,
    )


def _run_task(task: _Task) -> dict:
    # Module-level so that process pools can pickle it.
    key = cache_file = None
    if task.cache_file is not None:
        key = _cache_key(task)
        cache_file = task.cache_file.with_name(f"{task.cache_file.name}-{key[:20]}.json")
        if not task.force and cache_file.is_file():
            try:
                data = json.loads(cache_file.read_text(encoding="utf-8"))
                if data.get("key") == key:
                    return {
                        "image_id": task.item.image_id,
                        "counts": data["counts"],
                        "seconds": data["seconds"],
                        "cached": True,
                    }
            except (OSError, ValueError, KeyError):
                pass  # a damaged cache entry is recomputed
    start = time.process_time()
    boundaries = read_boundaries(task.item.gt_path)
    if task.method is not None:
        import baselines

        detector = baselines.get(task.method["method"], **task.method["params"])
        check_worker(detector, model=task.model, cpu=task.cpu)
        image = read_image(task.item.image_path)
        pb = normalise_strength(
            detector.strength(image), strength_range=getattr(detector, "strength_range", None)
        )
    else:
        pb = read_prediction(task.prediction, boundaries[0].shape)
    if task.protocol.get("nms"):
        from baselines.thinning import edge_nms

        # The suppression of the HED/RCF/BDCN evaluation scripts (nms_process.m),
        # applied to method maps and prediction PNGs alike.
        pb = edge_nms(pb, **NMS_PARAMS)
    counts = evaluate_image(
        pb,
        boundaries,
        n_thresholds=task.protocol["n_thresholds"],
        max_dist=task.protocol["max_dist"],
        thin=task.protocol["thin"],
    )
    seconds = time.process_time() - start
    result = {
        "image_id": task.item.image_id,
        "counts": counts.to_dict(),
        "seconds": seconds,
        "cached": False,
    }
    # The files are hashed again: counts of a file that changed while it was read are
    # not stored under its former digest.
    if cache_file is not None and _cache_key(task) == key:
        atomic_write_json(cache_file, {"key": key, **result})
    return result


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
        Where images run, see :func:`benchmarks.executor.make_executor`.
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
        import baselines

        detector = baselines.get(method, **(params or {}))  # validates name and params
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
    cache = Path(cache_dir) if cache_dir is not None else None
    code = code_hash() if cache is not None else ""
    tasks = [
        _Task(
            item=item,
            method=spec,
            prediction=None if prediction_dir is None else prediction_dir / f"{item.image_id}.png",
            protocol=protocol,
            cache_file=None if cache is None else cache / item.image_id,
            force=force,
            code=code,
            model=model,
            cpu=cpu,
        )
        for item in items
    ]
    results: list[dict | None] = [None] * len(tasks)
    with make_executor(executor, workers=workers, scheduler=scheduler) as pool:
        bar = tqdm(total=len(tasks), desc="BSDS images", unit="img", disable=not progress)
        with bar:
            for index, result in pool.imap_unordered(_run_task, tasks):
                results[index] = result
                bar.update(1)
    for r in results:
        r["counts"] = ImageCounts.from_dict(r["counts"])
    summary = summarize([r["counts"] for r in results])
    return BsdsRun(per_image=results, summary=summary, protocol=protocol, source=source)
