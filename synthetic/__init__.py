"""Synthetic scenes with exact ground truth, their degradations and their files.

Knows no detector and writes no file: :func:`scene_files` returns bytes for the
caller (the ``csm-bench generate`` command) to write.
"""

from .dataset import FORMAT_VERSION, degrade_scene, read_scene, scene_files
from .degrade import DEGRADATIONS, Degradation, apply_degradations, degrade
from .scene import MIN_SIZE, Scene, make_scene
from .shapes import SHAPES, ShapeSpec

__all__ = [
    "DEGRADATIONS",
    "FORMAT_VERSION",
    "MIN_SIZE",
    "SHAPES",
    "Degradation",
    "Scene",
    "ShapeSpec",
    "apply_degradations",
    "degrade",
    "degrade_scene",
    "make_scene",
    "read_scene",
    "scene_files",
]
