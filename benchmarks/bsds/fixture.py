"""Data sets in the BSDS500 release layout, written from arrays: for benchmarks and tests.

:func:`write_bsds` lays out any images and annotations as the release does;
:func:`write_synthetic_bsds` writes a synthetic split with soft prediction maps, the
fixed input of the evaluation's timing benchmark (``benchmarks/checks/bench_bsds.py``), so
that it needs nothing beside the clone.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import scipy.io

from bench_common.atomic import atomic_write_bytes
from bench_common.checks import check_int
from benchmarks.files.imageio import encode_png

__all__ = ["SYNTHETIC_SHAPE", "write_bsds", "write_synthetic_bsds"]

#: (rows, columns) of the synthetic images: BSDS500's landscape format.
SYNTHETIC_SHAPE = (321, 481)


def write_bsds(root: Path, items: dict, *, split: str = "val") -> Path:
    """Lay out ``items`` under ``root`` as the BSDS500 release does; returns ``root``.

    Parameters
    ----------
    root : Path
        The data set's folder (created).
    items : dict
        Image id -> ``(image, boundaries)``: an RGB uint8 image, written as
        ``images/<split>/<id>.jpg`` (quality 100), and one boolean boundary map per
        annotator, written as ``groundTruth/<split>/<id>.mat``: a 1xN cell array
        ``groundTruth`` of structs with ``Segmentation`` and ``Boundaries`` (uint8).
    split : str, optional
        The split's folder name.
    """
    root = Path(root)
    images, truths = root / "images" / split, root / "groundTruth" / split
    images.mkdir(parents=True)
    truths.mkdir(parents=True)
    for image_id, (image, boundaries) in items.items():
        bgr = np.ascontiguousarray(image[:, :, ::-1])
        # Through bytes, as every file the suite writes: OpenCV never sees a file name.
        _, jpeg = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, 100])
        atomic_write_bytes(images / f"{image_id}.jpg", jpeg.tobytes())
        cells = np.empty((1, len(boundaries)), dtype=object)
        for k, boundary in enumerate(boundaries):
            # Regions numbered from 1, a new one below each boundary pixel (the loader
            # reads Boundaries only).
            segmentation = 1 + np.cumsum(boundary, axis=0, dtype=np.uint16)
            cells[0, k] = {"Segmentation": segmentation, "Boundaries": boundary.astype(np.uint8)}
        scipy.io.savemat(str(truths / f"{image_id}.mat"), {"groundTruth": cells})
    return root


def _annotator(contour, rng) -> np.ndarray:
    """One annotator's tracing of ``contour``: shifted by up to a pixel, with gaps."""
    rows, cols = np.nonzero(contour)
    keep = rng.random(rows.size) < 0.85
    shift = rng.integers(-1, 2, size=2)
    rows = np.clip(rows[keep] + shift[0], 0, contour.shape[0] - 1)
    cols = np.clip(cols[keep] + shift[1], 0, contour.shape[1] - 1)
    out = np.zeros(contour.shape, dtype=bool)
    out[rows, cols] = True
    return out


def write_synthetic_bsds(
    folder, *, n_images: int = 4, n_annotators: int = 5, seed: int = 0
) -> tuple[Path, Path]:
    """A synthetic BSDS500-format split ``val`` with a soft prediction map per image.

    Each image is a :func:`synthetic.make_scene` of :data:`SYNTHETIC_SHAPE` (the
    shapes in turn) with Gaussian noise of level 20; each annotator traces the scene's
    true contour with a shift of up to one pixel and 15 % of its pixels left out; the
    prediction is the naive Canny soft map of the noisy image (gradient magnitude over
    its maximum, as ``eval-bsds --method canny``), saved as an 8-bit PNG. The noise
    makes the low thresholds keep most of the image, as on real photographs.

    Parameters
    ----------
    folder : str or Path
        Where ``bsds/`` (the data set) and ``predictions/`` are written (created).
    n_images, n_annotators : int, optional
        Images in the split, annotators per image.
    seed : int, optional
        Seed of every draw (scenes, noise, annotators).

    Returns
    -------
    (root, predictions) : tuple of Path
        The data set's folder and the folder of ``<id>.png`` predictions.
    """
    import baselines
    import synthetic
    from benchmarks.bsds.evaluate import normalise_strength

    n_images = check_int(n_images, name="n_images")
    n_annotators = check_int(n_annotators, name="n_annotators")
    folder = Path(folder)
    predictions = folder / "predictions"
    predictions.mkdir(parents=True)
    rng = np.random.default_rng(seed)
    shapes = sorted(synthetic.SHAPES)
    canny = baselines.get("canny")
    items = {}
    for i in range(n_images):
        scene = synthetic.make_scene(
            shapes[i % len(shapes)], size=SYNTHETIC_SHAPE, seed=seed + i, antialias=4
        )
        grey = synthetic.degrade(scene.image, "gaussian_noise", 20, seed=seed + i)
        image = np.repeat(grey[:, :, None], 3, axis=2)
        boundaries = [_annotator(scene.contour, rng) for _ in range(n_annotators)]
        image_id = f"{i + 1:03d}"
        items[image_id] = (image, boundaries)
        soft = normalise_strength(canny.strength(image))
        png = encode_png(np.round(soft * 255).astype(np.uint8))
        atomic_write_bytes(predictions / f"{image_id}.png", png)
    return write_bsds(folder / "bsds", items), predictions
