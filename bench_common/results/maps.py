"""The saved maps of a results directory (``maps/<case>/image.png``, ``truth.png`` and one
``<label>.png`` per method): where the runner writes them (:data:`MAPS_DIR`,
:func:`map_folder`), read back for the report's figures (:func:`read_map`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["MAPS_DIR", "map_folder", "read_map"]

#: The maps' directory in a results directory.
MAPS_DIR = "maps"


def map_folder(
    maps_dir, *, group: str, shape: str, sweep: str, sweep_value, degradation: str, level
) -> Path:
    """The folder of a case's maps under ``maps_dir`` (a results directory's
    :data:`MAPS_DIR`): ``<group>/<shape>_<sweep><sweep_value:g>_<degradation><level:g>``."""
    return Path(maps_dir) / group / f"{shape}_{sweep}{sweep_value:g}_{degradation}{level:g}"


def read_map(path) -> np.ndarray | None:
    """A map PNG as gray uint8, None when it is missing (a grey tile); a damaged one is
    an error naming it, not a grey tile.

    Read through bytes: OpenCV crashes on a file name that is not valid UTF-8.

    Raises
    ------
    ValueError
        If the file is empty, truncated or not an image.
    """
    import cv2

    path = Path(path)
    if not path.is_file():
        return None
    data = np.fromfile(path, dtype=np.uint8)
    try:
        image = cv2.imdecode(data, cv2.IMREAD_UNCHANGED) if data.size else None
    except cv2.error:  # OpenCV's own checks of the header
        image = None
    if image is None or image.size == 0 or image.dtype != np.uint8 or image.ndim not in (2, 3):
        raise ValueError(
            f"Cannot read {str(path)!r} as a map (not an 8-bit image, truncated or empty); "
            "`csm-bench run` with the same --profile and --out rewrites it"
        )
    if image.ndim == 3:  # colour in OpenCV's order, alpha dropped
        image = cv2.cvtColor(np.ascontiguousarray(image[:, :, :3]), cv2.COLOR_BGR2GRAY)
    return image
