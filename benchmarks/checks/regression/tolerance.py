"""The tolerance rule of the metrics regression check: how far a metric may move.

Development and CI machines are not always the same CPU model, so a tolerance must
cover what changes from one x86-64 CPU to another, and nothing more:

- methods that are exact across CPUs (the detector class says so with
  ``deterministic_across_cpus``: CSM, Sobel and Canny, integer or float64
  arithmetic) get :data:`EXACT_TOLERANCE`, 1e-9, for every metric: nothing but float
  formatting;
- the others (ONNX models, whose kernels onnxruntime's MLAS picks by instruction set)
  get ``max(MODEL_FLOOR, SAFETY_FACTOR * spread)`` per metric, where ``spread`` is the
  largest |change| of that metric over every case of the profile when the model runs
  again under each of :data:`SPREAD_VARIANTS`. Each variant changes the order in which
  float sums are taken, as another CPU's kernels do;
  :func:`~benchmarks.checks.regression.spread.measure_spread` runs them (``csm-bench
  bench --update-baseline --measure-spread``) and records the result in the baseline
  with the model's fingerprint. An update without ``--measure-spread`` keeps a spread
  measured on the same model file and drops it otherwise.

:func:`tolerance_rule` is the rule as a baseline records it, :func:`label_tolerances`
the tolerances it gives one method label.
"""

from __future__ import annotations

import dataclasses

from baselines.onnx_model import OPTIMIZATION_VARIABLE
from baselines.registry import detector_class

__all__ = [
    "EXACT_TOLERANCE",
    "MODEL_FLOOR",
    "SAFETY_FACTOR",
    "SPREAD_VARIANTS",
    "Variant",
    "is_exact",
    "label_tolerances",
    "tolerance_rule",
]

#: Tolerance of every metric of a method that is exact across CPUs: float formatting only.
EXACT_TOLERANCE = 1e-9
#: Smallest tolerance of a method that is not (float32 arithmetic in its model).
MODEL_FLOOR = 1e-6
#: Tolerance = this many times the measured spread (a few variants sample the orders
#: another CPU may sum in; another CPU's order may move a metric somewhat further).
SAFETY_FACTOR = 2.0


@dataclasses.dataclass(frozen=True)
class Variant:
    """A rerun of the CPU-dependent methods that changes how their float sums are taken.

    Attributes
    ----------
    description : str
        What it changes and why that is what another CPU changes.
    environment : dict
        Environment variables set while it runs.
    params : dict
        Detector parameters it overrides.
    """

    description: str
    environment: dict = dataclasses.field(default_factory=dict)
    params: dict = dataclasses.field(default_factory=dict)


#: The variants :func:`~benchmarks.checks.regression.spread.measure_spread` runs. onnxruntime cannot be made to pick another
#: CPU's kernels, but what those kernels change is the order of float sums: MLAS's NCHWc
#: convolutions block the input channels by a size it picks by instruction set (8 with
#: AVX2, 16 with AVX512), and its thread partition could cut the sums elsewhere.
SPREAD_VARIANTS = {
    "optimization=extended": Variant(
        "onnxruntime graph optimisation 'extended': every fusion of the default 'all' "
        "(the quantised operators' too) but the NCHWc layout, so the float convolutions "
        "run as im2col and GEMM and sum in another order",
        environment={OPTIMIZATION_VARIABLE: "extended"},
    ),
    "threads=2": Variant(
        "2 intra-op threads instead of 1: MLAS partitions each operator's work in two",
        params={"threads": 2},
    ),
}

_RULE = (
    "per (method label, metric): EXACT_TOLERANCE for methods whose detector is "
    "deterministic_across_cpus, else max(floor, safety_factor x spread), spread = the "
    "largest |change| of the metric over every case of the profile between the normal "
    "run and each variant (a spread of 0 when none was measured)"
)


def is_exact(method: str) -> bool:
    """Whether the registered ``method`` gives the same maps on every x86-64 CPU."""
    return bool(detector_class(method).deterministic_across_cpus)


def tolerance_rule() -> dict:
    """The rule as a baseline records it (its ``"tolerance_rule"``): text, constants, variants."""
    return {
        "rule": _RULE,
        "exact_tolerance": EXACT_TOLERANCE,
        "floor": MODEL_FLOOR,
        "safety_factor": SAFETY_FACTOR,
        "variants": {name: v.description for name, v in SPREAD_VARIANTS.items()},
        "command": "csm-bench bench --profile PROFILE --update-baseline --measure-spread",
    }


def label_tolerances(exact: bool, metrics, record: dict | None) -> dict[str, float]:
    """The tolerances of the rule (module docstring) for one method label.

    Parameters
    ----------
    exact : bool
        Whether the label's method is exact across CPUs (:func:`is_exact`).
    metrics : iterable of str
        The metrics of the table.
    record : dict or None
        The spread recorded for the label (its ``"variants"``), None when none was measured.

    Returns
    -------
    dict
        ``{metric: tolerance}``.
    """
    if exact:
        return {m: EXACT_TOLERANCE for m in metrics}
    runs = list((record or {}).get("variants", {}).values())
    return {
        m: max(MODEL_FLOOR, SAFETY_FACTOR * max((r.get(m, 0.0) for r in runs), default=0.0))
        for m in metrics
    }
