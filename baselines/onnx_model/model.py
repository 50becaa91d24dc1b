"""An ONNX edge model with its preprocessing, and the TOML file that describes one.

An :class:`OnnxEdgeModel` turns an image into the model's input tensor, runs one
shared onnxruntime session (:mod:`baselines.onnx_model.session`) and returns the edge
map at the image's size; :func:`read_description` reads the TOML file below into its
constructor's arguments.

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

import os
import sys
from pathlib import Path

import numpy as np

from bench_common.checks import check_int, check_number
from csm.image import as_rgb

from .session import check_threads, get_session, session_optimization

__all__ = ["OnnxEdgeModel", "read_description"]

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
        self.threads = check_threads(threads)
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


def _triple(value, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float32)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"Invalid {name}. Should be 3 finite numbers. Got: {value!r}")
    return arr
