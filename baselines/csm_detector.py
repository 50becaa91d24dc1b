"""CSM and SM behind the common detector interface.

``csm`` is the combined submatrix method with several configurations (by default the
``rational`` preset chosen by ``benchmarks/tune_defaults.py``, see
``baselines/presets/README.md``); ``sm`` is the plain submatrix method, one block size
and one threshold.
"""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np

import csm
from bench_common.checks import check_number
from bench_common.naming import unknown_name_error
from csm.submatrix import check_block, check_threshold, float32_threshold

from .registry import Detector, register

__all__ = ["CombinedSubmatrix", "Submatrix", "load_preset", "preset_names"]


def preset_names() -> list[str]:
    """Names of the CSM presets shipped in ``baselines/presets``."""
    folder = resources.files("baselines") / "presets"
    return sorted(p.name[: -len(".json")] for p in folder.iterdir() if p.name.endswith(".json"))


def load_preset(preset) -> dict:
    """A CSM preset: a shipped name or the path of a JSON file.

    The JSON holds ``configs`` (a list of ``{"m", "n", "threshold"}``) and optionally
    ``threshold_mode`` and ``seams``, as written by ``csm-bench optimize``.
    """
    if isinstance(preset, (str, Path)) and str(preset).endswith(".json"):
        path = Path(preset)
        if not path.is_file():
            raise ValueError(f"Invalid preset: no such file. Got: {str(preset)!r}")
        text = path.read_text(encoding="utf-8")
    else:
        names = preset_names()
        if preset not in names:
            raise unknown_name_error("CSM preset", preset, names)
        text = (resources.files("baselines") / "presets" / f"{preset}.json").read_text("utf-8")
    try:
        data = json.loads(text)
        configs = [csm.Config.coerce(c) for c in data["configs"]]
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ValueError(f"Invalid preset {str(preset)!r}: {exc}") from None
    return {
        "configs": configs,
        "threshold_mode": data.get("threshold_mode", "raw"),
        "seams": bool(data.get("seams", False)),
    }


@register("csm", description="Combined submatrix method (Poliarus & Poliakov 2026)")
class CombinedSubmatrix(Detector):
    """The combined submatrix method: the union of several submatrix configurations.

    Parameters
    ----------
    configs : list of (m, n, threshold) or csm.Config, optional
        The configurations; default those of ``preset``.
    preset : str, optional
        A shipped preset name or a JSON path (see :func:`load_preset`); used when
        ``configs`` is not given. Default ``"rational"``.
    threshold_mode : {"raw", "rms"}, optional
        Default: the preset's.
    seams : bool, optional
        Default: the preset's.
    threshold_scale : float, optional
        Factor applied to every configuration's threshold (default 1), the
        parameter the tuned protocol sweeps.
    backend : {"auto", "numba", "numpy"}, optional
        The implementation (see :func:`csm.combined_edges`). Not one of :attr:`params`:
        every backend gives the same maps.

    Notes
    -----
    :meth:`strength` is :func:`csm.combined_strength`, the largest ratio of a line's
    distance to its configuration's threshold, so ``strength > 1`` is :meth:`detect`
    and sweeping a threshold over it scales every configuration's threshold at once.
    """

    tune_param = "threshold_scale"
    tune_grid = tuple(float(v) for v in np.round(np.geomspace(0.125, 8.0, 25), 4))

    def __init__(
        self,
        *,
        configs=None,
        preset="rational",
        threshold_mode=None,
        seams=None,
        threshold_scale=1.0,
        backend="auto",
    ):
        if backend not in csm.BACKENDS:
            raise ValueError(f"Invalid backend. Should be one of {csm.BACKENDS}. Got: {backend!r}")
        self._backend = backend
        base = load_preset(preset) if configs is None else {"configs": None}
        if configs is not None and not isinstance(configs, (list, tuple)):
            raise ValueError(
                f"Invalid configs. Should be a list of (m, n, threshold). Got: {configs!r}"
            )
        if configs is None:
            configs = base["configs"]
        else:
            try:
                configs = [csm.Config.coerce(c) for c in configs]
            except ValueError as exc:
                raise ValueError(f"Invalid configs {configs!r}: {exc}") from None
        if not configs:
            raise ValueError(f"Invalid configs. Should hold at least one. Got: {configs!r}")
        threshold_mode = (
            base.get("threshold_mode", "raw") if threshold_mode is None else threshold_mode
        )
        if threshold_mode not in csm.THRESHOLD_MODES:
            raise ValueError(
                f"Invalid threshold_mode. Should be one of {csm.THRESHOLD_MODES}. Got: {threshold_mode!r}"
            )
        seams = base.get("seams", False) if seams is None else seams
        if not isinstance(seams, bool):
            raise ValueError(f"Invalid seams. Should be True or False. Got: {seams!r}")
        threshold_scale = check_number(threshold_scale, name="threshold_scale", positive=True)
        super().__init__(
            configs=[c.to_dict() for c in configs],
            threshold_mode=threshold_mode,
            seams=seams,
            threshold_scale=threshold_scale,
        )
        # Every threshold multiplied by threshold_scale: the tuned protocol's knob.
        self._configs = [csm.Config(c.m, c.n, c.threshold * threshold_scale) for c in configs]

    def detect(self, image):
        return csm.combined_edges(
            image,
            self._configs,
            threshold_mode=self.params["threshold_mode"],
            seams=self.params["seams"],
            backend=self._backend,
        )

    def detect_sweep(self, image, values):
        # strength = max(distance / (threshold * scale)), so setting the scale to v is
        # strength > v / scale: one strength map serves the whole sweep.
        strength = self.strength(image)
        scale = self.params["threshold_scale"]
        return [strength > float32_threshold(check_threshold(v) / scale) for v in values]

    def strength(self, image):
        return csm.combined_strength(
            image,
            self._configs,
            threshold_mode=self.params["threshold_mode"],
            seams=self.params["seams"],
            backend=self._backend,
        )


@register("sm", description="Submatrix method: one block size and one threshold")
class Submatrix(Detector):
    """The plain submatrix method (SM) with one ``block=(m, n)`` and one ``threshold``.

    :meth:`strength` is :func:`csm.submatrix_strength` (the distance itself), so
    ``strength > threshold`` is :meth:`detect`.
    """

    # The tuned protocol sweeps the distance threshold (gray levels, raw mode's scale).
    tune_param = "threshold"
    tune_grid = tuple(float(v) for v in np.round(np.geomspace(4.0, 512.0, 29), 3))

    def __init__(self, *, block=(8, 8), threshold=50.0, threshold_mode="raw", seams=False):
        block = check_block(block)
        threshold = check_threshold(threshold)
        if threshold_mode not in csm.THRESHOLD_MODES:
            raise ValueError(
                f"Invalid threshold_mode. Should be one of {csm.THRESHOLD_MODES}. Got: {threshold_mode!r}"
            )
        if not isinstance(seams, bool):
            raise ValueError(f"Invalid seams. Should be True or False. Got: {seams!r}")
        super().__init__(
            block=list(block), threshold=threshold, threshold_mode=threshold_mode, seams=seams
        )

    def detect(self, image):
        return self.strength(image) > float32_threshold(self.params["threshold"])

    def detect_sweep(self, image, values):
        # One strength map serves every threshold of the sweep.
        strength = self.strength(image)
        return [strength > float32_threshold(check_threshold(v)) for v in values]

    def strength(self, image):
        return csm.submatrix_strength(
            image,
            block=tuple(self.params["block"]),
            threshold_mode=self.params["threshold_mode"],
            seams=self.params["seams"],
        )
