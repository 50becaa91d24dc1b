"""CSM and SM behind the common detector interface.

``csm`` is the combined submatrix method with several configurations (by default the
``paper-ga`` preset, chosen without ground truth by the paper's GA and fitness in
``benchmarks/studies/tune_defaults.py``, see ``baselines/presets/README.md``); ``sm`` is the
plain submatrix method, one block size and one threshold.
"""

from __future__ import annotations

import functools
import json
from importlib import resources
from pathlib import Path

import numpy as np

import csm
from bench_common.naming import unknown_name_error
from csm.configs import check_block, check_threshold, float32_threshold
from csm.options import DEFAULT_BOUNDS

from .base import Detector, canonical, hammersley
from .params import Param

__all__ = [
    "DEFAULT_PRESET",
    "CombinedSubmatrix",
    "Submatrix",
    "load_preset",
    "preset_ground_truth",
    "preset_names",
]

#: The ``csm`` detector's preset: chosen without ground truth (baselines/presets/README.md).
DEFAULT_PRESET = "paper-ga"
#: Names no longer shipped, and what to use instead: an error rather than a silent swap.
RETIRED_PRESETS = {
    "rational": "'truth-f1' (the same settings, tuned on ground truth: for the tuned "
    "protocol only) or 'paper-ga' (the default, chosen without ground truth)",
}


def preset_names() -> list[str]:
    """Names of the CSM presets shipped in ``baselines/presets``."""
    folder = resources.files("baselines") / "presets"
    return sorted(p.name[: -len(".json")] for p in folder.iterdir() if p.name.endswith(".json"))


def _preset_text(preset) -> str:
    """The JSON text of a preset: a shipped name or the path of a JSON file."""
    if isinstance(preset, (str, Path)) and str(preset).endswith(".json"):
        path = Path(preset)
        if not path.is_file():
            raise ValueError(f"Invalid preset: no such file. Got: {str(preset)!r}")
        return path.read_text(encoding="utf-8")
    if isinstance(preset, str) and preset in RETIRED_PRESETS:
        raise ValueError(
            f"Invalid preset {preset!r}: no longer shipped. Use {RETIRED_PRESETS[preset]}."
        )
    names = preset_names()
    if preset not in names:
        raise unknown_name_error("CSM preset", preset, names)
    return (resources.files("baselines") / "presets" / f"{preset}.json").read_text("utf-8")


def load_preset(preset) -> dict:
    """A CSM preset: a shipped name or the path of a JSON file.

    The JSON is what ``csm-bench optimize`` writes, parsed by :func:`csm.load_configs`
    (its ``configs``, ``threshold_mode`` and ``seams``); this finds the file.

    Returns
    -------
    dict
        ``{"configs": [csm.Config, ...], "threshold_mode": str, "seams": bool}``.
    """
    text = _preset_text(preset)
    try:
        return csm.load_configs(json.loads(text))
    except ValueError as exc:  # json.JSONDecodeError included
        raise ValueError(f"Invalid preset {str(preset)!r}: {exc}") from None


def _check_configs(configs) -> tuple[csm.Config, ...]:
    """``configs`` as the :class:`csm.Config` values ``csm.combined_edges`` takes: the one
    conversion of a profile's or a caller's configurations."""
    if not isinstance(configs, (list, tuple)):
        raise ValueError(
            f"Invalid configs. Should be a list of (m, n, threshold). Got: {configs!r}"
        )
    if not configs:
        raise ValueError(f"Invalid configs. Should hold at least one. Got: {configs!r}")
    try:
        return tuple(csm.Config.coerce(c) for c in configs)
    except ValueError as exc:
        raise ValueError(f"Invalid configs {configs!r}: {exc}") from None


def preset_ground_truth(preset) -> str:
    """How a preset was tuned on ground truth, from what its JSON records; "" if it was not.

    The fitness is ``procedure.fitness`` (``benchmarks/studies/tune_defaults.py``: ``"truth: ..."``
    or ``"paper: ..."``) or ``fitness_name`` (``csm-bench optimize``); ``truth`` (its
    first word) scores against true contours.

    Examples
    --------
    >>> preset_ground_truth("paper-ga")
    ''
    >>> preset_ground_truth("truth-f1").startswith("preset truth-f1, fitness 'truth: ")
    True
    """
    data = json.loads(_preset_text(preset))
    procedure = data.get("procedure")
    fitness = (procedure if isinstance(procedure, dict) else data).get(
        "fitness" if isinstance(procedure, dict) else "fitness_name", ""
    )
    if not isinstance(fitness, str) or fitness.split(":")[0].strip() != "truth":
        return ""
    scenes = data.get("tuning_scenes")
    if isinstance(scenes, dict) and "count" in scenes:
        where = f" on {scenes['count']} synthetic scenes ({', '.join(scenes.get('shapes', []))})"
    else:
        where = f" on {data['image']}" if "image" in data else ""
    return f"preset {preset}, fitness {fitness!r}{where}"


class CombinedSubmatrix(Detector):
    """The combined submatrix method: the union of several submatrix configurations.

    Parameters
    ----------
    configs : list of (m, n, threshold), dict or csm.Config, optional
        The configurations; default those of ``preset``.
    preset : str, optional
        A shipped preset name or a JSON path (see :func:`load_preset`); used when
        ``configs`` is not given. Default :data:`DEFAULT_PRESET` (``"paper-ga"``).
    threshold_mode : {"raw", "rms"}, optional
        Default: the preset's ("raw" with ``configs``).
    seams : bool, optional
        Default: the preset's (False with ``configs``).
    threshold_scale : float, optional
        Factor applied to every configuration's threshold (default 1).
    backend : {"auto", "numba", "numpy"}, optional
        The implementation (see :func:`csm.combined_edges`). Not one of :attr:`params`:
        every backend gives the same maps.

    Notes
    -----
    ``configs`` is converted once, to the :class:`csm.Config` values that
    :func:`csm.combined_edges` takes; :attr:`params` records them as
    ``{"m", "n", "threshold"}`` dicts (JSON). :meth:`strength` is
    :func:`csm.combined_strength`, the largest ratio of a line's distance to its
    configuration's threshold, so ``strength > 1`` is :meth:`detect`.

    The tuned protocol (:meth:`tune_space`) spends its budget on block sizes and
    thresholds together.
    """

    name = "csm"
    description = "Combined submatrix method (Poliarus & Poliakov 2026)"
    defaults_chosen = (
        "the paper's own procedure: its GA and fitness (0.7 cosine + 0.3 F1 against Canny) "
        "on 15 clean synthetic scenes that no profile evaluates (preset paper-ga)"
    )
    PARAMS = (
        Param("configs", "configs", coerce=_check_configs),
        Param("preset", "path", rule="a preset name or the path of a JSON file"),
        Param("threshold_mode", "choice", choices=csm.THRESHOLD_MODES),
        Param("seams", "bool"),
        Param("threshold_scale", "number", minimum=0, open_minimum=True),
        Param("backend", "choice", choices=csm.BACKENDS),
    )

    #: The tuning space's contrast range: a pair's threshold, in gray levels per pixel
    #: of the block's longer side (geometric between the two).
    TUNE_CONTRAST = (10.0, 160.0)

    def __init__(
        self,
        *,
        configs=None,
        preset=DEFAULT_PRESET,
        threshold_mode=None,
        seams=None,
        threshold_scale=1.0,
        backend="auto",
    ):
        values = self._values(
            {
                "configs": configs,
                "preset": preset,
                "threshold_mode": threshold_mode,
                "seams": seams,
                "threshold_scale": threshold_scale,
                "backend": backend,
            }
        )
        self._backend = values["backend"]
        # The preset the configurations come from (None: given as configs).
        self._preset = values["preset"] if configs is None else None
        super().__init__(**self._record(values))
        # Every threshold multiplied by threshold_scale: the tuned protocol's knob.
        scale = values["threshold_scale"]
        self._configs = [csm.Config(c.m, c.n, c.threshold * scale) for c in values["configs"]]

    @classmethod
    def _resolve(cls, values):
        # Without configs, the preset gives them, and the defaults of threshold_mode and seams.
        if values["configs"] is None:
            base = load_preset(values["preset"])
        else:
            base = {"configs": values["configs"], "threshold_mode": "raw", "seams": False}
        return {
            **values,
            **{key: base[key] if values[key] is None else values[key] for key in base},
        }

    @classmethod
    def _record(cls, values):
        return {
            "configs": [c.to_dict() for c in values["configs"]],
            "threshold_mode": values["threshold_mode"],
            "seams": values["seams"],
            "threshold_scale": values["threshold_scale"],
        }

    @classmethod
    def check_params(cls, params) -> dict:
        # A caller's parameters (a profile's table) give configs or a preset, not both
        # (configs would win silently), and each configuration once. The constructor
        # always passes a preset and checks neither.
        if isinstance(params, dict) and params.get("configs") is not None:
            if "preset" in params:
                raise ValueError(
                    f"Invalid parameters for method {cls.name!r}: give 'configs' or "
                    f"'preset', not both. Got: preset={params['preset']!r}"
                )
        checked = super().check_params(params)
        seen = [tuple(sorted(c.items())) for c in checked["configs"]]
        if len(set(seen)) < len(seen):
            raise ValueError(
                f"Invalid configs. Should not repeat a configuration. Got: {checked['configs']!r}"
            )
        return checked

    @classmethod
    def default_params(cls) -> dict:
        # configs, threshold_mode and seams default to the preset's.
        return cls.check_params({})

    def overrides(self) -> dict:
        # Another preset: named, and what is set otherwise than that preset's own.
        if self._preset is None or self._preset == DEFAULT_PRESET:
            return super().overrides()
        own = self.check_params({"preset": self._preset})
        return {"preset": str(self._preset)} | {
            key: canonical(value)
            for key, value in self.params.items()
            if canonical(value) != canonical(own[key])
        }

    def ground_truth_note(self) -> str:
        return "" if self._preset is None else preset_ground_truth(self._preset)

    def detect(self, image):
        return csm.combined_edges(
            image,
            self._configs,
            threshold_mode=self.params["threshold_mode"],
            seams=self.params["seams"],
            backend=self._backend,
        )

    @classmethod
    def _tune_grid(cls, params):
        """Block sizes and thresholds together: ``budget`` settings, the detector's first.

        The other ``budget - 1`` are one joint low-discrepancy sample of ``(m, n,
        threshold)``, the 3-D Hammersley set (:func:`baselines.base.hammersley`):
        each a symmetric pair ``m x n + n x m`` (one configuration when ``m == n``)
        sharing one threshold; ``m`` and ``n`` integers uniform over the GA's bounds
        (:data:`csm.options.DEFAULT_BOUNDS`, 2 to 32 for either mode); the threshold
        geometric over :attr:`TUNE_CONTRAST` (10 to 160 gray levels per pixel), times
        ``sqrt(max(m, n))`` in raw mode. ``threshold_mode`` and ``seams`` stay this
        detector's. The same budget gives the same settings.
        """
        own = {"configs": params["configs"], "threshold_scale": params["threshold_scale"]}
        mode = params["threshold_mode"]
        bounds = DEFAULT_BOUNDS[mode]
        low, high = cls.TUNE_CONTRAST

        def side(u, key):
            lo, hi = bounds[key]
            return min(hi, lo + int(u * (hi - lo + 1)))

        def grid(count):
            settings = []
            for u, v, w in hammersley(count, dims=3):
                m, n = side(u, "m"), side(v, "n")
                unit = 1.0 if mode == "rms" else np.sqrt(max(m, n))
                t = float(np.round(low * (high / low) ** w * unit, 3))
                blocks = [(m, n)] if m == n else [(m, n), (n, m)]
                configs = [{"m": a, "n": b, "threshold": t} for a, b in blocks]
                settings.append({"configs": configs, "threshold_scale": 1.0})
            return settings

        return own, grid

    def _sweep(self, image, settings):
        # Each setting's map is the union of its configurations' lines, and a
        # configuration's lines are its block's strength above its threshold
        # (csm.submatrix_edges): one strength map per block size serves every setting.
        differences = csm.PairDifferences(image)
        strengths = {}
        maps = []
        for setting in settings:
            twin = self.with_params(setting)
            edges = np.zeros(differences.shape, dtype=bool)
            for config in twin._configs:
                if config.block not in strengths:
                    strengths[config.block] = differences.strength(
                        config.block,
                        threshold_mode=twin.params["threshold_mode"],
                        seams=twin.params["seams"],
                    )
                edges |= strengths[config.block] > float32_threshold(config.threshold)
            maps.append(edges)
        return maps

    def strength(self, image):
        return csm.combined_strength(
            image,
            self._configs,
            threshold_mode=self.params["threshold_mode"],
            seams=self.params["seams"],
            backend=self._backend,
        )


@functools.lru_cache(maxsize=1)
def _sm_default() -> dict:
    """SM's defaults: the best one-configuration variant of the search that chose
    :data:`DEFAULT_PRESET` (the same images, GA, fitness and budget, no ground truth)."""
    candidates = json.loads(_preset_text(DEFAULT_PRESET))["candidates"]
    singles = [c for c in candidates if len(c["configs"]) == 1]
    best = csm.load_configs(max(singles, key=lambda c: c["fitness"]))  # ties: the first recorded
    (config,) = best["configs"]
    return {"block": (config.m, config.n), "threshold": config.threshold, "seams": best["seams"]}


class Submatrix(Detector):
    """The plain submatrix method (SM) with one ``block=(m, n)`` and one ``threshold``.

    Parameters
    ----------
    block : (int, int), optional
    threshold : float, optional
    threshold_mode : {"raw", "rms"}, optional
    seams : bool, optional
        Each default (``block``, ``threshold``, ``seams``) is that of the best
        one-configuration variant of the search that chose the ``csm`` preset
        (``baselines/presets/README.md``): SM's defaults come from the same procedure,
        without ground truth.

    Notes
    -----
    :meth:`strength` is :func:`csm.submatrix_strength` (the distance itself), so
    ``strength > threshold`` is :meth:`detect`.
    """

    name = "sm"
    description = "Submatrix method: one block size and one threshold"
    defaults_chosen = (
        "the best one-configuration candidate of the same search as csm's preset "
        "(paper-ga): same images, GA, fitness and budget"
    )
    PARAMS = (
        Param("block", "block", coerce=check_block),
        Param("threshold", "threshold", coerce=check_threshold),
        Param("threshold_mode", "choice", choices=csm.THRESHOLD_MODES),
        Param("seams", "bool"),
    )

    def __init__(self, *, block=None, threshold=None, threshold_mode="raw", seams=None):
        super().__init__(
            **self.check_params(
                {
                    "block": block,
                    "threshold": threshold,
                    "threshold_mode": threshold_mode,
                    "seams": seams,
                }
            )
        )

    @classmethod
    def _resolve(cls, values):
        # block, threshold and seams default to the preset search's best single one.
        default = _sm_default()
        checks = {"block": check_block, "threshold": check_threshold, "seams": bool}
        return {
            **values,
            **{key: check(default[key]) for key, check in checks.items() if values[key] is None},
        }

    @classmethod
    def _record(cls, values):
        return {**values, "block": list(values["block"])}

    @classmethod
    def default_params(cls) -> dict:
        return cls.check_params({})

    def detect(self, image):
        return self.strength(image) > float32_threshold(self.params["threshold"])

    @classmethod
    def _tune_grid(cls, params):
        """The detector's threshold, then thresholds geometric in [4, 512] (its block
        and mode kept)."""

        def grid(count):
            return [{"threshold": float(t)} for t in np.round(np.geomspace(4.0, 512.0, count), 3)]

        return {"threshold": params["threshold"]}, grid

    def _sweep(self, image, settings):
        # One strength map serves every threshold; another block or mode is computed anew.
        strength = self.strength(image)
        maps = []
        for setting in settings:
            twin = self.with_params(setting)
            if twin.params == {**self.params, "threshold": twin.params["threshold"]}:
                maps.append(strength > float32_threshold(twin.params["threshold"]))
            else:
                maps.append(twin.detect(image))
        return maps

    def strength(self, image):
        return csm.submatrix_strength(
            image,
            block=tuple(self.params["block"]),
            threshold_mode=self.params["threshold_mode"],
            seams=self.params["seams"],
        )
