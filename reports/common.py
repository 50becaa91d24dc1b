"""What several report sections share: the name a reader sees for a method."""

from __future__ import annotations

__all__ = ["display_name"]


def display_name(metadata: dict, label: str) -> str:
    """The name a reader sees: HED is named as such, other methods by their label."""
    method = metadata.get("methods", {}).get(label, {}).get("method", label)
    return "HED (ONNX)" if method == "hed" else label
