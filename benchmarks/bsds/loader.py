"""Reading the BSDS500 release layout: images and human boundary annotations.

``ROOT/images/<split>/<id>.jpg`` and ``ROOT/groundTruth/<split>/<id>.mat``; each .mat
holds a 1xN cell array ``groundTruth`` whose cells are structs with ``Segmentation``
and ``Boundaries`` (one per annotator).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.io

from benchmarks.files import imageio

__all__ = ["BsdsItem", "list_bsds", "load_bsds", "read_boundaries", "read_image"]

SPLITS = ("train", "val", "test")


@dataclass(frozen=True)
class BsdsItem:
    """The files of one BSDS image: its id, the JPEG and the ground-truth .mat."""

    image_id: str
    image_path: Path
    gt_path: Path


def list_bsds(root, split: str) -> list[BsdsItem]:
    """The images of a split, sorted by id, after checking the layout.

    Parameters
    ----------
    root : str or Path
        Folder holding ``images/`` and ``groundTruth/``.
    split : str
        A folder name under both, usually ``"train"``, ``"val"`` or ``"test"``.

    Returns
    -------
    list of BsdsItem

    Raises
    ------
    ValueError
        For a missing root or split, an empty split, or images and annotations that do
        not pair up (the ids missing on either side are named).
    """
    root = Path(root)
    if not root.is_dir():
        raise ValueError(f"Invalid root. Should be a BSDS500 folder. No such folder: {str(root)!r}")
    if not isinstance(split, str) or not split or "/" in split or split in (".", ".."):
        raise ValueError(f"Invalid split. Should be a folder name like 'val'. Got: {split!r}")
    image_dir = root / "images" / split
    gt_dir = root / "groundTruth" / split
    for folder in (image_dir, gt_dir):
        if not folder.is_dir():
            present = sorted(p.name for p in (folder.parent).glob("*") if p.is_dir())
            raise ValueError(
                f"Invalid split {split!r}: no folder {str(folder)!r} "
                f"(splits present: {', '.join(present) or 'none'})"
            )
    images = {p.stem: p for p in image_dir.glob("*.jpg")}
    gts = {p.stem: p for p in gt_dir.glob("*.mat")}
    if not images:
        raise ValueError(f"Invalid split {split!r}: no .jpg images in {str(image_dir)!r}")
    missing_gt = sorted(set(images) - set(gts))
    missing_img = sorted(set(gts) - set(images))
    if missing_gt or missing_img:
        parts = []
        if missing_gt:
            parts.append(f"images without groundTruth: {_some(missing_gt)}")
        if missing_img:
            parts.append(f"groundTruth without images: {_some(missing_img)}")
        raise ValueError(f"Mismatched files in split {split!r}: " + "; ".join(parts))
    return [BsdsItem(i, images[i], gts[i]) for i in sorted(images)]


def _some(ids, limit=5) -> str:
    more = f" and {len(ids) - limit} more" if len(ids) > limit else ""
    return ", ".join(ids[:limit]) + more


def read_image(path) -> np.ndarray:
    """An image file as RGB uint8 of shape (H, W, 3) (gray images are replicated).

    Raises
    ------
    ValueError
        If the file can't be read as an image.
    """
    image = imageio.read_image(path)
    if image.ndim == 2:
        image = np.repeat(image[:, :, None], 3, axis=2)
    if image.dtype != np.uint8:
        image = (image // 257).astype(np.uint8)
    return image


def read_boundaries(path) -> list[np.ndarray]:
    """The annotators' boundary maps of a ground-truth .mat, as bool (H, W) arrays.

    Raises
    ------
    ValueError
        If the file isn't a BSDS ground-truth file (no ``groundTruth`` cell array with
        ``Boundaries``, no annotators, or maps of different shapes).
    """
    try:
        cells = scipy.io.loadmat(str(path))["groundTruth"]
        maps = [
            np.asarray(cells[0, k]["Boundaries"][0, 0]).astype(bool) for k in range(cells.shape[1])
        ]
    except (
        OSError,
        ValueError,
        KeyError,
        IndexError,
        TypeError,
        NotImplementedError,
        scipy.io.matlab.MatReadError,
    ) as exc:
        raise ValueError(f"Invalid ground-truth file {str(path)!r}: {exc}") from None
    if not maps:
        raise ValueError(f"Invalid ground-truth file {str(path)!r}: no annotators")
    if any(m.ndim != 2 or m.shape != maps[0].shape for m in maps):
        raise ValueError(f"Invalid ground-truth file {str(path)!r}: maps of different shapes")
    return maps


def load_bsds(root, split: str) -> Iterator[tuple[str, np.ndarray, list[np.ndarray]]]:
    """Iterate over a BSDS500 split: ``(image_id, image, boundaries)``.

    Parameters
    ----------
    root : str or Path
        Folder holding ``images/<split>/*.jpg`` and ``groundTruth/<split>/*.mat``.
    split : str
        ``"train"``, ``"val"``, ``"test"`` (or any folder laid out the same way).

    Yields
    ------
    image_id : str
        The file stem, e.g. ``"101085"``.
    image : ndarray of uint8, shape (H, W, 3)
        RGB image.
    boundaries : list of ndarray of bool, shape (H, W)
        One boundary map per annotator.

    Raises
    ------
    ValueError
        For a missing root or split and for images and annotations that do not pair up
        (raised on the call, before the first item); for an unreadable file while
        iterating.

    Examples
    --------
    With the data set unpacked in ``BSDS500/data``::

        for image_id, image, boundaries in load_bsds("BSDS500/data", "val"):
            print(image_id, image.shape, len(boundaries))
    """
    items = list_bsds(root, split)
    return _iterate(items)


def _iterate(items):
    for item in items:
        image = read_image(item.image_path)
        boundaries = read_boundaries(item.gt_path)
        if boundaries[0].shape != image.shape[:2]:
            raise ValueError(
                f"Ground truth of {item.image_id} has shape {boundaries[0].shape}, "
                f"the image {image.shape[:2]}"
            )
        yield item.image_id, image, boundaries
