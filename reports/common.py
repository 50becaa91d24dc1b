"""Helpers that several report sections share: the name a reader sees, and the saved maps."""

from __future__ import annotations

from pathlib import Path

__all__ = ["display_name", "read_map"]


def display_name(metadata: dict, label: str) -> str:
    """The name a reader sees: HED is named as such, other methods by their label."""
    method = metadata.get("methods", {}).get(label, {}).get("method", label)
    return "HED (ONNX)" if method == "hed" else label


def read_map(path: Path):
    """A map PNG as gray uint8, None when it is missing (a grey tile); a damaged one is
    an error naming it, not a grey tile."""
    if not path.is_file():
        return None
    import cv2

    from benchmarks.imageio import read_image

    try:
        image = read_image(path)  # through bytes: OpenCV crashes on undecodable names
    except ValueError as exc:
        raise ValueError(
            f"{exc}; `csm-bench run` with the same --profile and --out rewrites it"
        ) from None
    return image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
