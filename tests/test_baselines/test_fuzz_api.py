"""Bad input through the public API: a correct result or a clear ValueError, nothing else.

Hypothesis draws images of every dtype and awkward shape (1x1, 1xN, Nx1, 1x2000,
sizes below the block size, 0-size, 1-D, 4-D, 2 to 4 channels) and memory layout
(Fortran order, reversed and strided views, big-endian), with NaN, inf and extreme
values, and parameters of every range and type, for CSM, every registered detector (but
the generic "onnx", which needs a model file), every metric and the synthetic scenes.
Each call must return a result of the right shape and dtype, finite, or raise
``ValueError`` whose message names what was wrong; any other exception, a
RuntimeWarning (overflow, 0/0) or a NaN in the output fails. Where the rules are simple
(images, CSM's parameters and configurations, ``differences``), the outcome is predicted
from them: valid input must be accepted, invalid input refused.
"""

from __future__ import annotations

import math
import numbers
import re
import warnings
from collections import Counter
from collections.abc import Iterable, Sequence
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st

import baselines
import csm
import synthetic
from benchmarks import metrics

DETECTORS = [name for name in baselines.available() if name != "onnx"]
SLOW = {"hed", "hed-int8"}  # a CNN: keep its images small

DTYPES = [
    np.bool_,
    np.uint8,
    np.uint16,
    np.int8,
    np.int16,
    np.int32,
    np.int64,
    np.uint32,
    np.float16,
    np.float32,
    np.float64,
    np.complex128,
    object,
]
SPECIAL_SHAPES = [
    (1, 1),
    (1, 7),
    (7, 1),
    (1, 2000),
    (2000, 1),
    (2, 3),
    (0, 5),
    (5, 0),
    (0, 0),
    (9,),
    (),
    (2, 3, 4, 5),
    (6, 7, 1),
    (6, 7, 2),
    (6, 7, 3),
    (6, 7, 4),
    (6, 7, 5),
]
FILLS = ["random", "zeros", "max", "nan", "inf", "-inf", "huge", "negative", "step"]

settings.register_profile(
    "fuzz", deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True
)
settings.load_profile("fuzz")


def _fill(shape, dtype, fill: str, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    base = rng.random(shape)
    if fill == "zeros":
        base = np.zeros(shape)
    elif fill == "step" and len(shape) >= 2 and shape[1] > 1:
        base = np.zeros(shape)
        base[:, shape[1] // 2 :] = 1.0
    dt = np.dtype(dtype)
    if dt.kind == "O":
        return base.astype(object)
    if dt == np.bool_:
        return base > 0.5
    with np.errstate(over="ignore", invalid="ignore"):
        if dt.kind in "iu":
            info = np.iinfo(dt)
            if fill == "max":
                return np.full(shape, info.max, dt)
            if fill == "negative" and dt.kind == "i":
                return np.full(shape, info.min, dt)
            return (base * min(info.max, 255)).astype(dt)
        special = {
            "nan": np.nan,
            "inf": np.inf,
            "-inf": -np.inf,
            "huge": 1e300,
            "negative": -1.0,
            "max": 1.0,
        }
        arr = base.astype(dt)
        if fill in special and arr.size:
            arr.flat[arr.size // 2] = special[fill]
        return arr


@st.composite
def images(draw, *, small: bool = False):
    dtype = draw(st.sampled_from(DTYPES))
    if small:
        shape = draw(
            st.sampled_from([(1, 1), (1, 7), (7, 1), (0, 3), (9,), (6, 7, 2), (6, 7, 4)])
            | st.tuples(st.integers(1, 24), st.integers(1, 24))
        )
    else:
        shape = draw(
            st.sampled_from(SPECIAL_SHAPES)
            | st.tuples(st.integers(1, 40), st.integers(1, 40))
            | st.tuples(st.integers(1, 12), st.integers(1, 12), st.sampled_from([1, 3, 4]))
        )
    fill = draw(st.sampled_from(FILLS))
    return _layout(_fill(shape, dtype, fill, draw(st.integers(0, 2**16))), draw(LAYOUTS))


LAYOUTS = st.sampled_from(["contiguous", "fortran", "reversed", "strided", "big-endian"])


def _layout(arr: np.ndarray, layout: str) -> np.ndarray:
    """``arr`` in another memory layout: a copy, a view (a reversed one, of negative
    strides, shows the image upside down) or a byte-swapped copy."""
    if arr.ndim == 0 or layout == "contiguous":
        return arr
    if layout == "fortran":
        return np.asfortranarray(arr)
    if layout == "reversed":
        return arr[::-1]
    if layout == "strided":
        return np.repeat(arr, 2, axis=0)[::2]
    if arr.dtype.kind in "iufc" and arr.dtype.itemsize > 1:
        return arr.astype(arr.dtype.newbyteorder(">"))
    return arr


# Values of any type and range, for any parameter.
ODD_VALUES = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**12), 10**12),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e-300, 1e300, 2**63, "", "x", "matlab", "raw", "bsds", []]),
    st.text(max_size=4),
    st.lists(st.integers(-5, 300), max_size=4),
    st.lists(st.floats(allow_nan=True), max_size=3).map(tuple),
    st.dictionaries(st.sampled_from(["m", "n", "threshold", "x"]), st.integers(-2, 9)),
    st.just(np.float64("nan")),
    st.just(np.int64(3)),
    st.just(object()),
)
# ... and, for csm and synthetic, ints beyond float (math.isfinite raises OverflowError)
# and a real that numpy's ufuncs don't take.
CSM_ODD_VALUES = ODD_VALUES | st.sampled_from([10**400, -(10**400), Fraction(1, 3)])


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


#: The largest tile side, as documented (OpenCV's largest image side).
MAX_BLOCK = 2**31 - 1


def _block_ok(block) -> bool:
    """The documented rule of a block: a pair of integers in [1, MAX_BLOCK]."""
    try:
        m, n = block
    except (TypeError, ValueError):
        return False
    return all(_is_int(v) and 1 <= v <= MAX_BLOCK for v in (m, n))


def _threshold_ok(value) -> bool:
    real = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    return real and value >= 0  # NaN fails the comparison


def _as_float(value) -> float:
    """A real number as a float: an int beyond any float is above every distance, as inf."""
    try:
        return float(value)
    except OverflowError:
        return math.inf


def _mode_ok(mode) -> bool:
    return isinstance(mode, str) and mode in csm.THRESHOLD_MODES


def _seams_ok(seams) -> bool:
    return isinstance(seams, (bool, np.bool_))


def _read_config(config) -> tuple[tuple | None, set[str]]:
    """``((m, n, threshold), set())`` for a valid configuration (a csm.Config, a
    {"m", "n", "threshold"} mapping or an (m, n, threshold) triple), else ``(None, what is
    wrong)``: "config" (its form), "block", "threshold"."""
    if isinstance(config, csm.Config):
        return (config.m, config.n, config.threshold), set()
    if isinstance(config, dict):
        if set(config) != {"m", "n", "threshold"}:
            return None, {"config"}
        m, n, threshold = config["m"], config["n"], config["threshold"]
    else:
        try:
            m, n, threshold = config
        except (TypeError, ValueError):
            return None, {"config"}
    wrong = {"block"} if not _block_ok((m, n)) else set()
    wrong |= {"threshold"} if not _threshold_ok(threshold) else set()
    return (None if wrong else (m, n, threshold)), wrong


def _read_configs(configs) -> tuple[list | None, set[str]]:
    """One configuration (a Config, a mapping, a triple of numbers) or a non-empty
    iterable of them, read by the documented rules: ``([(m, n, threshold), ...], set())``,
    else ``(None, the names a refusal may give)``: "configs" or those of each wrong one."""
    single = isinstance(configs, (csm.Config, dict)) or (
        isinstance(configs, Sequence)
        and len(configs) == 3
        and all(isinstance(v, numbers.Number) for v in configs)
    )
    if not single and not isinstance(configs, Iterable):
        return None, {"configs"}
    read = [_read_config(c) for c in ([configs] if single else list(configs))]
    if not read:
        return None, {"configs"}
    wrong = set().union(*(w for _, w in read))
    return (None if wrong else [t for t, _ in read]), wrong


# Valid values of the CSM parameters, numpy scalars and extremes included.
SIZES = st.integers(1, 40) | st.integers(1, 40).map(np.int64) | st.just(MAX_BLOCK)
VALID_BLOCKS = st.tuples(SIZES, SIZES) | st.lists(SIZES, min_size=2, max_size=2)
VALID_THRESHOLDS = (
    st.floats(0, 1e300) | st.integers(0, 10**12) | st.just(math.inf) | st.just(np.float32(7))
)
VALID_MODES = st.sampled_from(csm.THRESHOLD_MODES)
VALID_SEAMS = st.booleans() | st.just(np.True_)
VALID_CONFIG = (
    st.tuples(SIZES, SIZES, VALID_THRESHOLDS)
    | st.builds(csm.Config, SIZES, SIZES, VALID_THRESHOLDS)
    | st.fixed_dictionaries({"m": SIZES, "n": SIZES, "threshold": VALID_THRESHOLDS})
)
VALID_CONFIGS = VALID_CONFIG | st.lists(VALID_CONFIG, min_size=1, max_size=3)


def _mostly(valid):
    """``valid`` three times in four, else any value: with four parameters drawn so, all
    are valid in a third of the examples or more."""
    return st.integers(0, 3).flatmap(lambda k: CSM_ODD_VALUES if k == 3 else valid)


# Configurations, mostly valid, some of a wrong value, some of a wrong form.
ANY_CONFIG = (
    _mostly(VALID_CONFIG)
    | st.tuples(_mostly(SIZES), _mostly(SIZES), _mostly(VALID_THRESHOLDS))
    | st.fixed_dictionaries(
        {"m": _mostly(SIZES), "n": _mostly(SIZES), "threshold": _mostly(VALID_THRESHOLDS)}
    )
)


def _outcome(bad) -> str:
    """The outcome the rules predict, "valid" or "invalid <names>": a hypothesis event,
    and the key to count the examples by."""
    outcome = f"invalid {' '.join(sorted(bad))}" if bad else "valid"
    event(outcome)
    return outcome


def _check_refusal(result, bad):
    """``result`` is a ValueError whose message names one of the parameters in ``bad``."""
    assert isinstance(result, ValueError), (sorted(bad), result)
    named = [name for name in bad if re.search(rf"\bInvalid {name}\b", str(result))]
    assert named, (sorted(bad), str(result))


def _check_enough_valid(outcomes, at_least=0.2):
    """At least ``at_least`` of the examples were valid input: a test that hardly ever drew
    any would pass even if every call were refused."""
    total = sum(outcomes.values())
    assert outcomes["valid"] >= at_least * total, f"valid in too few examples: {outcomes}"


def _call(fn, *args, **kwargs):
    """``fn(*args, **kwargs)``, or the ValueError it raised; any warning is an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        try:
            return fn(*args, **kwargs)
        except ValueError as exc:
            message = str(exc)
            assert message and "\n" not in message.strip(), f"unclear message: {message!r}"
            return exc


def _image_ok(image) -> bool:
    """Whether ``image`` is valid input by the documented rules (csm.check_image)."""
    arr = np.asarray(image)
    if not arr.dtype.isnative:  # the byte order does not matter
        arr = arr.astype(arr.dtype.newbyteorder("="))
    if arr.dtype == object or arr.ndim not in (2, 3) or 0 in arr.shape[:2]:
        return False
    if arr.ndim == 3 and arr.shape[2] not in (1, 3, 4):
        return False
    if arr.dtype in (np.bool_, np.uint8, np.uint16):
        return True
    if arr.dtype.kind != "f":
        return False
    return bool(np.isfinite(arr).all() and arr.min() >= 0 and arr.max() <= 1)


def _check_map(result, image, dtype):
    assert isinstance(result, np.ndarray), type(result)
    assert result.shape == np.asarray(image).shape[:2]
    assert result.dtype == dtype
    if dtype != np.bool_:
        assert np.isfinite(result).all()


def _check_scores(result):
    values = result.values() if isinstance(result, dict) else [result]
    for value in values:
        assert isinstance(value, float), (type(value), result)
        assert math.isfinite(value), result


def _check_score_all(result):
    """score_all without critical parts: finite image metrics, NaN obstacle ones (they do
    not apply)."""
    obstacle = {k for k, m in metrics.METRICS.items() if m.family == "obstacle"}
    _check_scores({k: v for k, v in result.items() if k not in obstacle})
    assert all(isinstance(result[k], float) and math.isnan(result[k]) for k in obstacle), result


class TestImageValidation:
    @given(image=images())
    @settings(max_examples=150)
    def test_as_gray_as_rgb(self, image):
        for fn, dims in ((csm.as_gray, 2), (csm.as_rgb, 3)):
            result = _call(fn, image)
            if _image_ok(image):
                assert isinstance(result, np.ndarray), result
                assert result.ndim == dims and result.shape[:2] == image.shape[:2]
                assert np.isfinite(result).all()
                assert 0 <= result.min() and result.max() <= 255
            else:
                assert isinstance(result, ValueError)
                assert "Invalid image" in str(result)


class TestSubmatrix:
    @given(
        image=images(),
        m=st.integers(1, 50),
        n=st.integers(1, 50),
        threshold=st.floats(0, 1e300) | st.just(math.inf),
        mode=st.sampled_from(csm.THRESHOLD_MODES),
        seams=st.booleans(),
    )
    @settings(max_examples=150)
    def test_valid_parameters(self, image, m, n, threshold, mode, seams):
        strength = _call(
            csm.submatrix_strength, image, block=(m, n), threshold_mode=mode, seams=seams
        )
        edges = _call(
            csm.submatrix_edges,
            image,
            block=(m, n),
            threshold=threshold,
            threshold_mode=mode,
            seams=seams,
        )
        configs = [csm.Config(m, n, threshold), csm.Config(n, m, 0.0)]
        combined = _call(csm.combined_edges, image, configs, threshold_mode=mode, seams=seams)
        cstrength = _call(csm.combined_strength, image, configs, threshold_mode=mode, seams=seams)
        if not _image_ok(image):
            for result in (strength, edges, combined, cstrength):
                assert isinstance(result, ValueError)
            return
        _check_map(strength, image, np.float32)
        _check_map(edges, image, np.bool_)
        _check_map(combined, image, np.bool_)
        _check_map(cstrength, image, np.float32)
        np.testing.assert_array_equal(edges, strength > np.float32(min(threshold, 3.4e38)))
        np.testing.assert_array_equal(combined, cstrength > 1)

    def test_any_parameters(self):
        # Valid parameters, by the documented rules, must give the map of the same values in
        # plain Python types; invalid ones a ValueError naming one of them.
        image = _fill((9, 11), np.uint8, "random", 0)
        outcomes = Counter()

        @given(
            block=_mostly(VALID_BLOCKS),
            threshold=_mostly(VALID_THRESHOLDS),
            mode=_mostly(VALID_MODES),
            seams=_mostly(VALID_SEAMS),
        )
        @settings(max_examples=300)
        def check(block, threshold, mode, seams):
            result = _call(
                csm.submatrix_edges,
                image,
                block=block,
                threshold=threshold,
                threshold_mode=mode,
                seams=seams,
            )
            bad = [
                name
                for name, ok in (
                    ("block", _block_ok(block)),
                    ("threshold", _threshold_ok(threshold)),
                    ("threshold_mode", _mode_ok(mode)),
                    ("seams", _seams_ok(seams)),
                )
                if not ok
            ]
            outcomes[_outcome(bad)] += 1
            if not bad:
                _check_map(result, image, np.bool_)
                plain = csm.submatrix_edges(
                    image,
                    block=(int(block[0]), int(block[1])),
                    threshold=_as_float(threshold),
                    threshold_mode=str(mode),
                    seams=bool(seams),
                )
                np.testing.assert_array_equal(result, plain)
            else:
                _check_refusal(result, bad)

        check()
        _check_enough_valid(outcomes)

    def test_any_configs(self):
        # Valid configurations, by the documented rules, must give the union (logical OR)
        # of their submatrix maps; invalid ones a ValueError naming what is wrong.
        image = _fill((9, 11), np.uint8, "random", 0)
        outcomes = Counter()

        @given(configs=_mostly(VALID_CONFIGS) | ANY_CONFIG | st.lists(ANY_CONFIG, max_size=3))
        @settings(max_examples=300)
        def check(configs):
            result = _call(csm.combined_edges, image, configs)
            triples, bad = _read_configs(configs)
            outcomes[_outcome(bad)] += 1
            if triples is not None:
                _check_map(result, image, np.bool_)
                want = np.zeros(image.shape, bool)
                for m, n, threshold in triples:
                    want |= csm.submatrix_edges(image, block=(m, n), threshold=threshold)
                np.testing.assert_array_equal(result, want)
            else:
                _check_refusal(result, bad)

        check()
        _check_enough_valid(outcomes)

    @given(
        which=st.sampled_from(["none", "same", "copy", "shape", "dtype", "rgb"]) | CSM_ODD_VALUES,
        shape=st.tuples(st.integers(1, 20), st.integers(1, 20)),
    )
    @settings(max_examples=150)
    def test_any_differences(self, which, shape):
        image = _fill(shape, np.uint8, "random", 1)
        others = {
            "none": None,
            "same": csm.PairDifferences(image),
            "copy": csm.PairDifferences(image.copy()),
            "shape": csm.PairDifferences(np.zeros((shape[0] + 1, shape[1]), np.uint8)),
            "dtype": csm.PairDifferences(image / 255.0),
            "rgb": csm.PairDifferences(np.repeat(image[:, :, None], 3, axis=2)),
        }
        differences = others[which] if isinstance(which, str) and which in others else which
        for fn in (csm.combined_edges, csm.combined_strength):
            result = _call(fn, image, [(3, 2, 40.0)], differences=differences)
            if which is None or (isinstance(which, str) and which in ("none", "same", "copy")):
                assert isinstance(result, np.ndarray)
                assert result.shape == shape
            else:
                assert isinstance(result, ValueError), (which, result)
                assert str(result).startswith("Invalid differences."), str(result)


OPTIMIZE_OPTIONS = [
    "configs",
    "population",
    "generations",
    "crossover",
    "mutation",
    "elite",
    "tournament",
    "fitness",
    "optimizer",
    "symmetric",
    "seed",
    "workers",
    "threshold_mode",
    "seams",
    "bounds",
    "reference",
    "truth",
    "constraint",
    "callback",
    "executor",
]
#: Options whose valid values above these cost time (a budget, worker processes).
_SLOW_ABOVE = {"configs": 4, "population": 8, "generations": 4, "tournament": 50, "workers": 1}


class TestOptimize:
    @given(
        name=st.sampled_from(OPTIMIZE_OPTIONS),
        value=CSM_ODD_VALUES | st.integers(-3, 8) | st.floats(-1, 2) | st.just(2**63),
    )
    @settings(max_examples=250)
    def test_any_option(self, name, value):
        assume(not (name in _SLOW_ABOVE and _is_int(value) and value > _SLOW_ABOVE[name]))
        image = _fill((12, 14), np.uint8, "step", 0)
        kwargs = {"configs": 1, "population": 4, "generations": 2, "elite": 1, name: value}
        result = _call(csm.optimize, image, **kwargs)
        if isinstance(result, ValueError):
            assert str(result).startswith(f"Invalid {name}"), str(result)
        else:
            assert isinstance(result, csm.OptimizeResult)
            assert math.isfinite(result.fitness)
            assert result.evaluations == kwargs["population"] * kwargs["generations"]
            assert all(isinstance(c, csm.Config) for c in result.configs)

    @given(source=CSM_ODD_VALUES | st.fixed_dictionaries({"configs": CSM_ODD_VALUES}))
    @settings(max_examples=150)
    def test_load_configs(self, source):
        try:
            result = _call(csm.load_configs, source)
        except OSError:  # a text is a path: one that is no readable file
            assert isinstance(source, str)
            return
        if not isinstance(result, ValueError):
            assert result["configs"] and result["threshold_mode"] in csm.THRESHOLD_MODES

    @given(
        m=CSM_ODD_VALUES | SIZES,
        n=CSM_ODD_VALUES | SIZES,
        threshold=CSM_ODD_VALUES | VALID_THRESHOLDS,
    )
    @settings(max_examples=150)
    def test_config(self, m, n, threshold):
        result = _call(csm.Config, m, n, threshold)
        if _block_ok((m, n)) and _threshold_ok(threshold):
            assert isinstance(result, csm.Config) and result.block == (m, n)
        else:
            assert isinstance(result, ValueError)
            assert "Invalid block" in str(result) or "Invalid threshold" in str(result)


@pytest.mark.parametrize("name", DETECTORS)
class TestDetectors:
    @given(data=st.data())
    @settings(max_examples=60)
    def test_any_image(self, name, data):
        image = data.draw(images(small=name in SLOW))
        detector = baselines.get(name)
        edges = _call(detector.detect, image)
        strength = _call(detector.strength, image)
        if _image_ok(image):
            _check_map(edges, image, np.bool_)
            _check_map(strength, image, np.float32)
        else:
            assert isinstance(edges, ValueError) and isinstance(strength, ValueError)
            assert "image" in str(edges)

    @given(data=st.data())
    @settings(max_examples=80)
    def test_any_parameter(self, name, data):
        import inspect

        cls = type(baselines.get(name))
        names = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
        param = data.draw(st.sampled_from(names))
        value = data.draw(ODD_VALUES)
        # Valid but slow: dozens of onnxruntime threads for a 12x14 image. Above
        # MAX_THREADS (256) the value must be rejected, and is drawn.
        assume(not (param == "threads" and isinstance(value, int) and 64 < value <= 256))
        detector = _call(baselines.get, name, **{param: value})
        if isinstance(detector, ValueError):
            assert param in str(detector) or "Unknown" in str(detector), str(detector)
            return
        image = _fill((12, 14), np.uint8, "step", 0)
        _check_map(_call(detector.detect, image), image, np.bool_)
        _check_map(_call(detector.strength, image), image, np.float32)
        if detector.tunable:
            maps = _call(detector.detect_sweep, image, detector.tune_space(2))
            assert len(maps) == 2
            for edges in maps:
                _check_map(edges, image, np.bool_)

    def test_unknown_parameter(self, name):
        with pytest.raises((ValueError, TypeError)):
            baselines.get(name, no_such_parameter=1)


class TestUnknownDetector:
    @given(name=st.text(max_size=8) | ODD_VALUES)
    @settings(max_examples=60)
    def test_get(self, name):
        if isinstance(name, str) and name in baselines.available():
            return
        result = _call(baselines.get, name)
        assert isinstance(result, ValueError)
        assert "Unknown method" in str(result)


EDGE_MAPS = st.builds(
    _fill,
    st.sampled_from(
        [(1, 1), (1, 9), (9, 1), (1, 300), (5, 6), (0, 3), (3,), (5, 6, 3), (2, 2, 2, 2), ()]
    ),
    st.sampled_from([np.bool_, np.uint8, np.int64, np.float64, np.float32, object, np.complex128]),
    st.sampled_from(["random", "zeros", "nan", "inf", "max", "step", "negative"]),
    st.integers(0, 100),
)


def _edge_ok(arr) -> bool:
    arr = np.asarray(arr)
    if arr.ndim != 2 or arr.dtype == object or arr.dtype.kind == "c":
        return False
    if arr.dtype == np.bool_:
        return True
    return bool(np.isin(arr, (0, 1)).all())


class TestMetrics:
    @given(pred=EDGE_MAPS, gt=EDGE_MAPS, max_dist=ODD_VALUES | st.floats(0.1, 20))
    @settings(max_examples=200)
    def test_pair_metrics(self, pred, gt, max_dist):
        for fn in (metrics.pixel_scores, metrics.jaccard, metrics.pratt_fom):
            result = _call(fn, pred, gt)
            if not isinstance(result, ValueError):
                assert _edge_ok(pred) and _edge_ok(gt) and pred.shape == gt.shape
                _check_scores(result)
        result = _call(metrics.boundary_scores, pred, gt, max_dist=max_dist)
        if not isinstance(result, ValueError):
            assert _edge_ok(pred) and _edge_ok(gt) and pred.shape == gt.shape
            _check_scores(result)

    @given(pred=EDGE_MAPS, image=images(), max_dist=st.floats(0.5, 5) | st.just("bsds"))
    @settings(max_examples=150)
    def test_score_all(self, pred, image, max_dist):
        gt = np.zeros(np.shape(pred), bool) if np.ndim(pred) == 2 else pred
        result = _call(metrics.score_all, pred, gt, image=image, max_dist=max_dist)
        if not isinstance(result, ValueError):
            assert _edge_ok(pred)
            _check_score_all(result)
        cosine = _call(metrics.cosine_similarity, pred, image)
        angle = _call(metrics.angle_degrees, pred, image)
        if not isinstance(cosine, ValueError):
            _check_scores(cosine)
            _check_scores(angle)
            assert 0 <= cosine <= 1 and 0 <= angle <= 90

    @given(
        pred=EDGE_MAPS,
        geometry=ODD_VALUES
        | st.fixed_dictionaries({"kind": st.sampled_from(["polygon", "circle", "x"])})
        | st.fixed_dictionaries(
            {
                "kind": st.just("polygon"),
                "polygons": st.lists(
                    st.lists(st.tuples(st.floats(), st.floats()), max_size=4), max_size=2
                ),
            }
        ),
    )
    @settings(max_examples=150)
    def test_distances(self, pred, geometry):
        for fn in (metrics.mean_distance, metrics.hausdorff_distance):
            result = _call(fn, pred, geometry)
            if not isinstance(result, ValueError):
                _check_scores(result)
                assert result >= 0

    def test_distances_to_real_geometry(self):
        for shape in synthetic.SHAPES:
            for size in ((8, 2000), (2000, 8)):
                scene = synthetic.make_scene(shape, size=size)
                for pred in (scene.contour, np.zeros(size, bool), np.ones(size, bool)):
                    _check_scores(_call(metrics.mean_distance, pred, scene.geometry))
                    _check_scores(_call(metrics.hausdorff_distance, pred, scene.geometry))
                    scores = _call(
                        metrics.score_all, pred, scene.contour, image=scene.image, max_dist="bsds"
                    )
                    _check_score_all(scores)

    @given(
        shape=ODD_VALUES | st.tuples(st.integers(-3, 3000), st.integers(-3, 3000)),
        cosine=ODD_VALUES,
        alpha=ODD_VALUES,
    )
    @settings(max_examples=150)
    def test_scalar_helpers(self, shape, cosine, alpha):
        pred = _fill((5, 6), np.bool_, "step", 0)
        for result in (
            _call(metrics.bsds_max_dist, shape),
            _call(metrics.angle_from_cosine, cosine),
            _call(metrics.pratt_fom, pred, pred, alpha=alpha),
        ):
            if not isinstance(result, ValueError):
                _check_scores(result)

    @given(name=ODD_VALUES | st.text(max_size=6))
    @settings(max_examples=50)
    def test_get_metric(self, name):
        if isinstance(name, str) and name in metrics.METRICS:
            return
        result = _call(metrics.get_metric, name)
        assert isinstance(result, ValueError), result


class TestSynthetic:
    @given(
        shape=st.sampled_from(list(synthetic.SHAPES)) | CSM_ODD_VALUES,
        size=CSM_ODD_VALUES
        | st.tuples(st.integers(-2, 300), st.integers(-2, 300))
        | st.sampled_from([(1, 2000), (2000, 1), (1, 1), (2, 2)]),
        seed=CSM_ODD_VALUES | st.integers(0, 2**32),
    )
    @settings(max_examples=150)
    def test_make_scene(self, shape, size, seed):
        scene = _call(synthetic.make_scene, shape, size=size, seed=seed)
        if isinstance(scene, ValueError):
            return
        assert scene.image.dtype == np.uint8 and scene.image.shape == tuple(size)
        assert scene.mask.dtype == np.bool_ and scene.mask.shape == tuple(size)
        assert scene.contour.dtype == np.bool_ and scene.contour.shape == tuple(size)

    @given(data=st.data(), shape=st.sampled_from(list(synthetic.SHAPES)), value=CSM_ODD_VALUES)
    @settings(max_examples=150)
    def test_scene_parameters(self, data, shape, value):
        names = sorted(synthetic.SHAPES[shape].params)
        param = data.draw(st.sampled_from([*names, "antialias", "no_such_parameter"]))
        scene = _call(synthetic.make_scene, shape, size=(24, 32), **{param: value})
        if not isinstance(scene, ValueError):
            assert scene.image.shape == (24, 32)
            assert scene.contour.any()  # never an empty contour (a blank detector's F1 = 1)

    @given(
        steps=CSM_ODD_VALUES | st.lists(CSM_ODD_VALUES, max_size=2),
        seed=CSM_ODD_VALUES,
        stem=CSM_ODD_VALUES,
    )
    @settings(max_examples=150)
    def test_scene_files_and_degrade_scene(self, steps, seed, stem):
        scene = synthetic.make_scene("circle", size=(16, 16))
        degraded = _call(synthetic.degrade_scene, scene, steps, seed=seed)
        if not isinstance(degraded, ValueError):
            assert degraded.image.shape == (16, 16) and degraded.degradation_seed == seed
        files = _call(synthetic.scene_files, scene, stem)
        if not isinstance(files, ValueError):
            assert sorted(files) == sorted(
                f"{stem}{s}" for s in (".json", ".png", "_contour.png", "_mask.png")
            )

    @given(
        image=images(),
        kind=st.sampled_from(list(synthetic.DEGRADATIONS)) | CSM_ODD_VALUES,
        level=CSM_ODD_VALUES | st.floats(0, 1e6),
        seed=CSM_ODD_VALUES | st.integers(0, 2**32),
    )
    @settings(max_examples=200)
    def test_degrade(self, image, kind, level, seed):
        result = _call(synthetic.degrade, image, kind, level, seed=seed)
        if isinstance(result, ValueError):
            return
        assert result.dtype == np.uint8
        assert result.shape == image.shape
