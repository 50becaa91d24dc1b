"""Synthetic scenes with exact ground truth, their degradations and their files.

Flat shapes (:mod:`synthetic.shapes`) and urban obstacles seen by a chest-height camera
(:mod:`synthetic.street`, built from :mod:`synthetic.obstacles`, :mod:`synthetic.pinhole`,
:mod:`synthetic.raycast` and :mod:`synthetic.materials`) come from one function,
:func:`make_scene`; :mod:`synthetic.walk` makes walking sequences of the obstacles.
Image degradations (:mod:`synthetic.degrade`, body-camera ones in :mod:`synthetic.sensor`)
leave the ground truth unchanged.

Knows no detector and writes no file: :func:`scene_files` returns bytes for the
caller (the ``csm-bench generate`` command) to write.
"""

from .dataset import FORMAT_VERSION, degrade_scene, read_scene, scene_files
from .degrade import (
    DEGRADATIONS,
    Degradation,
    DegradationOption,
    apply_degradations,
    check_level,
    check_options,
    check_steps,
    degrade,
)
from .describe import describe_scenes
from .raster import CONTOURS
from .scene import MIN_SIZE, SCENES, Scene, check_scene_params, make_scene, one_sided_contour
from .shapes import SHAPES, ShapeSpec

__all__ = [
    "CONTOURS",
    "DEGRADATIONS",
    "FORMAT_VERSION",
    "MIN_SIZE",
    "SCENES",
    "SHAPES",
    "Degradation",
    "DegradationOption",
    "Scene",
    "ShapeSpec",
    "apply_degradations",
    "check_level",
    "check_options",
    "check_scene_params",
    "check_steps",
    "degrade",
    "degrade_scene",
    "describe_scenes",
    "make_scene",
    "one_sided_contour",
    "read_scene",
    "scene_files",
]
