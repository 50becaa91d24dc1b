"""Benchmark profiles: the grid of a run, read from a TOML file.

A profile names the methods, the scenes, the degradations and the seeds. The shipped
profiles are ``quick`` (CI, a few minutes), ``full`` (the numbers worth quoting) and
``wearable`` (the street obstacles under body-camera conditions, and walks);
``csm-bench run --profile PATH.toml`` takes any file of the same form. Every key is
checked: an unknown or mistyped key is an error naming the key and the file, and so is
a NaN or an infinity anywhere (the profile is recorded in metadata.json), a list that
repeats a value, or a value given twice (in ``params`` and ``sweep``).

Format::

    name = "quick"
    description = "..."
    size = [128, 128]              # rows, columns of every scene
    seeds = [0, 1, 2]              # evaluation seeds
    tuning_seeds = [100, 101]      # seeds for the tuned protocol (never evaluated)
    max_dist = 1.0                 # tolerance of the boundary metrics, pixels
    tune_budget = 24               # parameter settings the tuned protocol scores per method
                                   # (1 to 1000, and at most each tuned method's
                                   # Detector.max_tune_budget(): 951 for canny "median")

    [[methods]]                    # one table per method
    name = "canny"                 # registry name
    label = "canny"                # optional, default the name; unique, a file name
                                   # ([A-Za-z0-9][A-Za-z0-9._+-]*: it names plots and maps)
    params = { thresholds = "matlab" }
    tune = true                    # optional: also run the tuned protocol

    [[scenes]]                     # one table per scene group
    group = "shapes"               # unique, a file name as a label is
    shapes = ["rectangle", "triangle", "circle"]
    params = {}                    # fixed scene parameters
    sweep = { rotation = [0, 15] } # optional: one scene parameter swept
    degradations = { gaussian_noise = [0, 10, 20], blur = [1, 2] }  # synthetic.DEGRADATIONS;
                                   # or rolling_shutter = [0, 20] on obstacle scenes, which
                                   # moves the geometry (benchmarks.running.cases.SCENE_DEGRADATIONS)
    degradation_options = { motion_blur = { angle = 30 } }  # optional: options of the
                                   # degradations swept here (synthetic.check_options)
    before = [{ kind = "low_light", level = 4 }]  # optional chains: every case of the
    after = [{ kind = "motion_blur", level = 5, options = { angle = 30 } }]  # group goes
                                   # scene -> before, in order -> its own degradation at
                                   # its level (none at level 0) -> after, in order; a step
                                   # is a kind, a level > 0 and, optionally, the kind's
                                   # options as a table (as in degradation_options); a
                                   # scene degradation in a chain is a parameter of every
                                   # case's scene (not also swept or in params); each step
                                   # draws its own noise
    tune = true                    # optional: the tuned protocol tunes on this group
                                   # (a profile tunes methods and groups, or neither)
    contour = "inner4"             # optional: the ground-truth definition (synthetic.CONTOURS)

    [optimizers]                   # optional: GA vs DE vs random search (optimizers.json)
    optimizers = ["ga", "de", "random"]   # default all of csm.optimize's optimizers
    fitnesses = ["paper", "truth"]        # default both
    population = 50                # budget: population x generations evaluations per run
    generations = 50
    configs = 3                    # CSM configurations optimised together
    seed = 0
    shapes = ["rectangle", "triangle", "circle"]  # the scenes, at the profile's size
    scene_seeds = [100]            # default the tuning seeds; never evaluation seeds

    [[sequences]]                  # optional, one table per walking sequence
    obstacle = "stairs_up"         # a street obstacle (synthetic.obstacles.OBSTACLES)
    frames = 30                    # frames of the walk (synthetic.walk.make_sequence)
    fps = 30.0                     # optional, frames per second (default 30)
    seeds = [0]                    # optional, default the profile's seeds
    degradations = { low_light = [0, 8] }  # optional, as for scenes (default none = [0])
    params = { size = [240, 320], texture = 1.0 }  # optional: make_street's parameters
                                   # (size default the profile's; not camera nor seed)

Every method of the profile runs, with its profile parameters, on every sequence x
degradation level x seed (:mod:`benchmarks.running.sequence_runner`); the runner writes
``sequences.csv`` and ``sequence_parts.csv`` (:mod:`benchmarks.running.sequences`).

The package, one module per job: :mod:`.types` (the dataclasses), :mod:`.reading`
(:func:`load_profile`, the file and its top-level keys), :mod:`.methods`, :mod:`.scenes`
(scene groups and degradations), :mod:`.sequences`, :mod:`.optimizers`, and
:mod:`.fields` (the checks every table shares). The shipped TOML files are not here but
in ``benchmarks/profiles/`` (package data of :mod:`benchmarks`).
"""

from __future__ import annotations

from benchmarks.running.profiles.reading import load_profile, profile_names
from benchmarks.running.profiles.types import (
    MethodSpec,
    OptimizerSpec,
    Profile,
    SceneGroup,
    SequenceSpec,
)

__all__ = [
    "MethodSpec",
    "OptimizerSpec",
    "Profile",
    "SceneGroup",
    "SequenceSpec",
    "load_profile",
    "profile_names",
]
