"""Run any ONNX edge model (HED, PiDiNet, TEED, DexiNed, your own) with onnxruntime.

An :class:`OnnxEdgeModel` turns an image into the model's input tensor, runs one
shared onnxruntime session and returns the edge map at the image's size. The
``onnx`` detector wraps it for the registry: ``baselines.get("onnx",
model="path/to/model.toml")``.

Model description (TOML)
------------------------
A small TOML file says how to feed the model. Every key but ``path`` is optional::

    path = "pidinet.onnx"        # the model, relative to this TOML file (or absolute)
    channel_order = "RGB"        # "RGB" or "BGR": the order of the input's 3 channels
    scale = 0.00392156862745098  # pixel values in [0, 255] are multiplied by this first
    mean = [0.485, 0.456, 0.406] # then the per-channel mean (in channel_order) is subtracted
    std = [0.229, 0.224, 0.225]  # and the result divided by the per-channel std
    size_multiple = 16           # pad height and width up to a multiple of this
    pad_mode = "reflect"         # "reflect" (mirror without repeating the edge) or "edge"
    output = 0                   # output index, or its name, e.g. output = "fused"
    activation = "sigmoid"       # "sigmoid" when the output is logits, else "none"

Defaults: ``channel_order = "RGB"``, ``scale = 1.0``, ``mean = [0, 0, 0]``,
``std = [1, 1, 1]``, ``size_multiple = 1``, ``pad_mode = "reflect"``, ``output = 0``,
``activation = "none"``. A key not listed above is an error naming the key and the
file.

Model contract: one float32 input of shape (N, 3, H, W), N = 1 is used; the selected
output has shape (1, 1, H, W), (1, H, W) or (H, W) at the (padded) input size.
"""

from __future__ import annotations

import copy
import os
import sys
from pathlib import Path

import numpy as np

from bench_common.checks import check_int, check_number
from csm.image import as_rgb

from .base import Detector
from .model_cache import sha256_file
from .params import Param
from .thinning import thin_edges, thin_edges_sweep

__all__ = [
    "INSTALL_HINT",
    "OPTIMIZATION_LEVELS",
    "OPTIMIZATION_VARIABLE",
    "MissingDependencyError",
    "OnnxDetector",
    "OnnxEdgeModel",
    "get_session",
    "open_session",
    "read_description",
    "require",
    "session_optimization",
]

#: What to run when an optional dependency of ONNX models is missing.
INSTALL_HINT = "pip install 'csm-bench[onnx]'"

_CHANNEL_ORDERS = ("RGB", "BGR")
_ACTIVATIONS = ("none", "sigmoid")
_PAD_MODES = ("reflect", "edge")
_TOML_KEYS = (
    "path",
    "channel_order",
    "scale",
    "mean",
    "std",
    "size_multiple",
    "pad_mode",
    "output",
    "activation",
)

#: More intra-op threads than this is a typo, not a machine: onnxruntime would try to
#: start them all.
MAX_THREADS = 256

#: onnxruntime's graph optimisation levels by the names :func:`session_optimization` takes.
#: Below "all" there is no NCHWc layout (whose block size MLAS picks by CPU), so float
#: convolutions sum in another order: what benchmarks.checks.regression measures the spread with.
OPTIMIZATION_LEVELS = {
    "all": "ORT_ENABLE_ALL",
    "extended": "ORT_ENABLE_EXTENDED",
    "basic": "ORT_ENABLE_BASIC",
    "disable_all": "ORT_DISABLE_ALL",
}
#: Environment variable that sets the level of every session built after it is set.
OPTIMIZATION_VARIABLE = "CSM_BENCH_ORT_OPTIMIZATION"

# One onnxruntime session per (model file, thread count, optimisation level) per
# process: creating one costs far more than running a small image. The file's size and
# mtime are part of the key so that a rebuilt model is not served from a stale session.
_SESSIONS: dict[tuple[str, int, int, int, str], object] = {}


class MissingDependencyError(ImportError, ValueError):
    """An optional dependency is missing.

    Both an ``ImportError`` (what it is) and a ``ValueError`` (so that runners and the
    CLI, which report ``ValueError`` as a one-line user error, show the install hint).
    """


def require(module: str):
    """Import an optional dependency (``onnxruntime``, ``onnx``, ``h5py``) or explain.

    Raises
    ------
    MissingDependencyError
        Naming the missing module and the install command.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f"ONNX edge models need the Python package {module!r}, which is not installed. "
            f"Install it with: {INSTALL_HINT}"
        ) from exc


def session_optimization(optimization: str | None = None) -> str:
    """onnxruntime's graph optimisation level: ``optimization``, else the environment's.

    The environment variable :data:`OPTIMIZATION_VARIABLE` sets the level of every
    session built after it is set (a run's worker processes inherit it); unset, "all".

    Raises
    ------
    ValueError
        When the level (given or from the environment) is not one of
        :data:`OPTIMIZATION_LEVELS`.
    """
    where = "optimization"
    if optimization is None:
        optimization = os.environ.get(OPTIMIZATION_VARIABLE) or "all"
        where = OPTIMIZATION_VARIABLE
    if optimization not in OPTIMIZATION_LEVELS:
        raise ValueError(
            f"Invalid {where}. Should be one of {', '.join(OPTIMIZATION_LEVELS)}. "
            f"Got: {optimization!r}"
        )
    return optimization


def get_session(path, *, threads: int = 1, optimization: str | None = None):
    """The process-wide onnxruntime ``InferenceSession`` for ``path``, ``threads`` and level.

    Built by :func:`open_session` on first use, then shared.

    Parameters
    ----------
    path : path-like
        An ``.onnx`` file.
    threads : int, optional
        Intra-op threads. 1 (the default) gives run-to-run identical results and fair
        single-core timings.
    optimization : str, optional
        Graph optimisation level, see :func:`session_optimization`.

    Returns
    -------
    onnxruntime.InferenceSession

    Raises
    ------
    ValueError
        When the file is missing or onnxruntime cannot load it.
    """
    path, threads, optimization = _session_args(path, threads, optimization)
    st = path.stat()
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns, threads, optimization)
    session = _SESSIONS.get(key)
    if session is None:
        session = _SESSIONS[key] = open_session(path, threads=threads, optimization=optimization)
    return session


def _session_args(path, threads, optimization) -> tuple[Path, int, str]:
    """The checked arguments of :func:`get_session` and :func:`open_session`."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"ONNX model file not found: {path}")
    return path, _check_threads(threads), session_optimization(optimization)


def open_session(path, *, threads: int = 1, optimization: str | None = None):
    """A new onnxruntime ``InferenceSession`` for ``path``, not shared.

    For a file that is about to be renamed or deleted (a model checked before it is
    cached), whose session :func:`get_session` would keep for nothing. The options are
    those of :func:`get_session`: CPU, sequential, ``threads`` intra-op threads.

    Raises
    ------
    ValueError
        When the file is missing or onnxruntime cannot load it, or an argument is invalid.
    """
    path, threads, optimization = _session_args(path, threads, optimization)
    ort = require("onnxruntime")
    options = ort.SessionOptions()
    options.intra_op_num_threads = threads
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    level = OPTIMIZATION_LEVELS[optimization]
    options.graph_optimization_level = getattr(ort.GraphOptimizationLevel, level)
    options.log_severity_level = 3  # errors only: no warnings on stderr per session
    try:
        return ort.InferenceSession(
            str(path), sess_options=options, providers=["CPUExecutionProvider"]
        )
    except Exception as exc:  # onnxruntime raises its own exception types
        raise ValueError(
            f"Cannot load ONNX model {path}: the file is corrupt or not an ONNX model "
            f"({type(exc).__name__}: {str(exc).strip().splitlines()[0][:200]}). "
            "Re-export or rebuild it."
        ) from None


class OnnxEdgeModel:
    """An ONNX edge model with its preprocessing, run on the CPU by onnxruntime.

    Parameters
    ----------
    path : path-like
        The ``.onnx`` file.
    channel_order : {"RGB", "BGR"}, optional
        Order of the model's three input channels.
    mean, std : sequence of 3 floats, optional
        Per-channel normalisation, in ``channel_order``, applied after ``scale``:
        ``x = (pixel * scale - mean) / std`` with pixels in [0, 255].
    scale : float, optional
        Factor applied to pixel values in [0, 255] first (1/255 for models fed [0, 1]).
    size_multiple : int, optional
        Height and width are padded at the bottom and right up to a multiple of this
        (for models whose down- and up-sampling need it); the output is cropped back.
    output : int or str, optional
        Which output to return: index or name.
    activation : {"none", "sigmoid"}, optional
        ``"sigmoid"`` when the selected output is logits.
    pad_mode : {"reflect", "edge"}, optional
        How the padding is filled: mirrored without repeating the border pixel
        (``numpy.pad`` "reflect", no artificial edge at the seam) or by repeating it.
    threads : int, optional
        onnxruntime intra-op threads (1 = deterministic, single core).
    optimization : str, optional
        onnxruntime graph optimisation level, see :func:`session_optimization`.

    Examples
    --------
    With an exported model file at hand (none ships with the package)::

        model = OnnxEdgeModel("pidinet.onnx", scale=1 / 255)
        edges = model(image)  # float32 (H, W)
    """

    def __init__(
        self,
        path,
        *,
        channel_order: str = "RGB",
        mean=(0.0, 0.0, 0.0),
        std=(1.0, 1.0, 1.0),
        scale: float = 1.0,
        size_multiple: int = 1,
        output: int | str = 0,
        activation: str = "none",
        pad_mode: str = "reflect",
        threads: int = 1,
        optimization: str | None = None,
    ):
        if channel_order not in _CHANNEL_ORDERS:
            raise ValueError(
                f"Invalid channel_order. Should be one of {', '.join(_CHANNEL_ORDERS)}. "
                f"Got: {channel_order!r}"
            )
        if activation not in _ACTIVATIONS:
            raise ValueError(
                f"Invalid activation. Should be one of {', '.join(_ACTIVATIONS)}. "
                f"Got: {activation!r}"
            )
        if pad_mode not in _PAD_MODES:
            raise ValueError(
                f"Invalid pad_mode. Should be one of {', '.join(_PAD_MODES)}. Got: {pad_mode!r}"
            )
        check_int(size_multiple, name="size_multiple")
        check_number(scale, name="scale", positive=True)
        if isinstance(output, bool) or not isinstance(output, (int, np.integer, str)):
            raise ValueError(f"Invalid output. Should be an index or a name. Got: {output!r}")
        self.path = Path(path)
        self.channel_order = channel_order
        self.mean = _triple(mean, "mean")
        self.std = _triple(std, "std")
        if np.any(self.std <= 0):
            raise ValueError(f"Invalid std. Should be > 0. Got: {std!r}")
        self.scale = float(scale)
        self.size_multiple = int(size_multiple)
        self.activation = activation
        self.pad_mode = pad_mode
        self.threads = _check_threads(threads)
        self.optimization = session_optimization(optimization)
        self.session = get_session(self.path, threads=self.threads, optimization=self.optimization)
        self._input = self.session.get_inputs()[0].name
        self.output = output
        self._output = self._output_name(output)

    @classmethod
    def from_toml(cls, path, **overrides) -> OnnxEdgeModel:
        """Build a model from a TOML description (see the module docstring).

        Parameters
        ----------
        path : path-like
            The TOML file. A relative ``path`` inside it is relative to the file.
        **overrides
            Constructor arguments that take precedence (e.g. ``threads``).

        Raises
        ------
        ValueError
            Missing or unreadable file, missing ``path`` key, unknown keys (named with
            the file), or invalid values.
        """
        return cls(**read_description(path), **overrides)

    def preprocess(self, image) -> np.ndarray:
        """The (1, 3, H', W') float32 input tensor, H' and W' padded to ``size_multiple``."""
        rgb = as_rgb(image)
        if self.channel_order == "BGR":
            rgb = rgb[:, :, ::-1]
        x = (rgb * np.float32(self.scale) - self.mean) / self.std
        h, w = x.shape[:2]
        pad_h = -h % self.size_multiple
        pad_w = -w % self.size_multiple
        if pad_h or pad_w:
            x = np.pad(x, ((0, pad_h), (0, pad_w), (0, 0)), mode=self.pad_mode)
        return np.ascontiguousarray(x.transpose(2, 0, 1)[None], dtype=np.float32)

    def __call__(self, image) -> np.ndarray:
        """The edge map of ``image``: float32 (H, W), cropped back to the image size."""
        x = self.preprocess(image)
        h, w = np.shape(image)[:2]
        (y,) = self.session.run([self._output], {self._input: x})
        y = np.asarray(y, dtype=np.float32)
        raw_shape = y.shape
        while y.ndim > 2 and y.shape[0] == 1:
            y = y[0]
        if y.shape != x.shape[2:]:
            raise ValueError(
                f"ONNX model {self.path} output {self._output!r} has shape "
                f"{raw_shape} for an input of {x.shape[2:]}: expected (1, 1, H, W), "
                "(1, H, W) or (H, W) at the input size."
            )
        y = y[:h, :w]
        if self.activation == "sigmoid":
            # exp of a large negative logit overflows to inf, which still gives 0.
            with np.errstate(over="ignore"):
                y = 1.0 / (1.0 + np.exp(-y))
        return np.ascontiguousarray(y, dtype=np.float32)

    def _output_name(self, output) -> str:
        names = [o.name for o in self.session.get_outputs()]
        if isinstance(output, str):
            if output not in names:
                raise ValueError(
                    f"Invalid output. The model {self.path} has no output {output!r}. "
                    f"Outputs: {', '.join(names)}"
                )
            return output
        if not -len(names) <= output < len(names):
            raise ValueError(
                f"Invalid output. The model {self.path} has {len(names)} output(s) "
                f"({', '.join(names)}). Got index: {output!r}"
            )
        return names[output]

    def __repr__(self) -> str:
        return (
            f"OnnxEdgeModel({str(self.path)!r}, channel_order={self.channel_order!r}, "
            f"mean={self.mean.tolist()}, std={self.std.tolist()}, scale={self.scale}, "
            f"size_multiple={self.size_multiple}, output={self.output!r}, "
            f"activation={self.activation!r}, pad_mode={self.pad_mode!r}, "
            f"threads={self.threads}, optimization={self.optimization!r})"
        )


def read_description(path) -> dict:
    """Read and check a TOML model description; return constructor arguments.

    The ``path`` key is resolved relative to the TOML file. Values are validated by
    :class:`OnnxEdgeModel` itself.
    """
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - exercised on Python 3.10 only
        import tomli as tomllib

    if not isinstance(path, (str, os.PathLike)):
        raise ValueError(f"Invalid model. Should be the path of a TOML description. Got: {path!r}")
    toml_path = Path(path)
    try:
        with open(toml_path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"Model description not found: {toml_path}") from None
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"Invalid model description {toml_path}: not UTF-8 text (TOML must be): "
            f"{exc.reason} at byte {exc.start}"
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"Invalid TOML in model description {toml_path}: {exc}") from None
    unknown = sorted(set(data) - set(_TOML_KEYS))
    if unknown:
        raise ValueError(
            f"Unknown key(s) {', '.join(repr(k) for k in unknown)} in model description "
            f"{toml_path}. Allowed: {', '.join(_TOML_KEYS)}"
        )
    if "path" not in data:
        raise ValueError(f"Missing key 'path' (the .onnx file) in model description {toml_path}")
    if not isinstance(data["path"], str):
        raise ValueError(
            f"Invalid key 'path' in model description {toml_path}: should be a string. "
            f"Got: {data['path']!r}"
        )
    model_path = Path(data.pop("path")).expanduser()
    if not model_path.is_absolute():
        model_path = toml_path.parent / model_path
    return {"path": model_path, **data}


class SoftMapDetector(Detector):
    """Base of the detectors whose maps come from one soft edge map of a model.

    ``strength`` is the model's map; ``detect`` keeps its thinned crests above
    ``threshold`` (:func:`baselines.thinning.thin_edges`). Subclasses set
    ``self.model`` (an :class:`OnnxEdgeModel`) and ``self._sha256`` (the model file's
    digest, part of every cache key of the runner).
    """

    deterministic_across_cpus = False  # MLAS picks float and int8 kernels by CPU
    model: OnnxEdgeModel
    _sha256 = ""

    def strength(self, image) -> np.ndarray:
        return self.model(image)

    def detect(self, image) -> np.ndarray:
        return thin_edges(self.strength(image), threshold=self.params["threshold"])

    @classmethod
    def _tune_grid(cls, params):
        """The detector's threshold, then thresholds evenly spaced in [0.05, 0.95]."""

        def grid(count):
            return [{"threshold": float(t)} for t in np.round(np.linspace(0.05, 0.95, count), 3)]

        return {"threshold": params["threshold"]}, grid

    def with_params(self, setting: dict) -> Detector:
        """A twin sharing this detector's model session, when only the threshold changes."""
        if set(self.check_setting(setting)) != {"threshold"}:
            return super().with_params(setting)
        threshold = check_number(setting["threshold"], name="threshold")
        low, high = self.strength_range or (-np.inf, np.inf)
        if not low <= threshold <= high:
            raise ValueError(f"Invalid threshold. Should be in [{low}, {high}]. Got: {threshold!r}")
        twin = copy.copy(self)
        twin.params = {**self.params, "threshold": threshold}
        return twin

    def _sweep(self, image, settings) -> list[np.ndarray]:
        # One forward pass and one non-maximum suppression for the whole sweep.
        twins = [self.with_params(setting) for setting in settings]
        if any(twin.model is not self.model for twin in twins):
            return [twin.detect(image) for twin in twins]
        return thin_edges_sweep(self.strength(image), [t.params["threshold"] for t in twins])

    def fingerprint(self) -> str:
        # Another optimisation level sums in another order: results must not share a key.
        level = self.model.optimization
        return self._sha256 if level == "all" else f"{self._sha256};ort-optimization={level}"


class OnnxDetector(SoftMapDetector):
    """Any ONNX edge model described by a TOML file, thinned.

    Parameters
    ----------
    model : path-like
        The TOML model description (see :mod:`baselines.onnx_model`).
    threshold : float, optional
        ``detect`` keeps thinned pixels whose strength is above this.
    threads : int, optional
        onnxruntime intra-op threads.
    """

    name = "onnx"
    description = "Any ONNX edge model described by a TOML file, thinned"
    defaults_chosen = "the model's TOML file (its threshold) as given; nothing tuned"
    PARAMS = (
        Param("model", "path", rule="the path of a TOML description"),
        Param("threshold", "number"),
        Param("threads", "integer", minimum=1, maximum=MAX_THREADS),
    )

    def __init__(self, *, model, threshold: float = 0.5, threads: int = 1):
        super().__init__(
            **self._values({"model": model, "threshold": threshold, "threads": threads})
        )
        self.model = OnnxEdgeModel.from_toml(self.params["model"], threads=self.params["threads"])
        self._sha256 = sha256_file(self.model.path)
        self._description_sha256 = sha256_file(self.params["model"])
        if self.model.activation == "sigmoid":
            self.strength_range = (0.0, 1.0)

    @classmethod
    def _resolve(cls, values):
        read_description(values["model"])  # the description's keys (no model is loaded)
        return values

    def fingerprint(self) -> str:
        # The description's preprocessing decides the maps as much as the weights do.
        return f"{super().fingerprint()};description={self._description_sha256}"


def _check_threads(threads) -> int:
    if (
        isinstance(threads, bool)
        or not isinstance(threads, (int, np.integer))
        or not 1 <= threads <= MAX_THREADS
    ):
        raise ValueError(
            f"Invalid threads. Should be an integer in [1, {MAX_THREADS}]. Got: {threads!r}"
        )
    return int(threads)


def _triple(value, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float32)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"Invalid {name}. Should be 3 finite numbers. Got: {value!r}")
    return arr
