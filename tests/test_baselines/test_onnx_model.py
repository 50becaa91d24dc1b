"""The generic ONNX adapter, on tiny models built here whose outputs are known by hand."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import onnx
import pytest
from onnx import TensorProto, helper, numpy_helper

import baselines
from baselines.onnx_model import INSTALL_HINT, OnnxEdgeModel, get_session, open_session, require


def _save(tmp_path, name, nodes, inits, outputs):
    graph = helper.make_graph(
        nodes,
        name,
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 3, "H", "W"])],
        [helper.make_tensor_value_info(o, TensorProto.FLOAT, [1, 1, "h", "w"]) for o in outputs],
        initializer=[numpy_helper.from_array(v, k) for k, v in inits.items()],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    path = tmp_path / f"{name}.onnx"
    onnx.save(model, path)
    return path


@pytest.fixture
def weighted_sum(tmp_path):
    """out = c0 + 10 c1 + 100 c2 (a 1x1 convolution); second output ``neg`` = -out."""
    w = np.array([1.0, 10.0, 100.0], np.float32).reshape(1, 3, 1, 1)
    nodes = [
        helper.make_node("Conv", ["x", "w"], ["sum"], kernel_shape=[1, 1]),
        helper.make_node("Neg", ["sum"], ["neg"]),
    ]
    return _save(tmp_path, "weighted_sum", nodes, {"w": w}, ["sum", "neg"])


@pytest.fixture
def pixel_below(tmp_path):
    """out[i, j] = channel 0 at (i + 1, j), zero beyond the (padded) input."""
    w = np.zeros((1, 3, 3, 3), np.float32)
    w[0, 0, 2, 1] = 1.0
    nodes = [helper.make_node("Conv", ["x", "w"], ["y"], kernel_shape=[3, 3], pads=[1] * 4)]
    return _save(tmp_path, "pixel_below", nodes, {"w": w}, ["y"])


@pytest.fixture
def half_size(tmp_path):
    """A model whose output is half the input size (not an edge map at input size)."""
    nodes = [helper.make_node("MaxPool", ["x"], ["y"], kernel_shape=[2, 2], strides=[2, 2])]
    return _save(tmp_path, "half_size", nodes, {}, ["y"])


def _image(h=4, w=5):
    rgb = np.zeros((h, w, 3), np.uint8)
    rgb[..., 0], rgb[..., 1], rgb[..., 2] = 1, 2, 3
    return rgb


class TestKnownOutputs:
    def test_smoke_shape_dtype(self, weighted_sum):
        out = OnnxEdgeModel(weighted_sum)(_image())
        assert out.shape == (4, 5) and out.dtype == np.float32

    def test_channel_order(self, weighted_sum):
        rgb = OnnxEdgeModel(weighted_sum, channel_order="RGB")(_image())
        bgr = OnnxEdgeModel(weighted_sum, channel_order="BGR")(_image())
        np.testing.assert_array_equal(rgb, 1 + 10 * 2 + 100 * 3)
        np.testing.assert_array_equal(bgr, 3 + 10 * 2 + 100 * 1)

    def test_gray_is_replicated(self, weighted_sum):
        out = OnnxEdgeModel(weighted_sum)(np.full((3, 3), 2, np.uint8))
        np.testing.assert_array_equal(out, 2 * 111)

    def test_float_image_in_unit_range(self, weighted_sum):
        out = OnnxEdgeModel(weighted_sum)(np.ones((2, 2)))
        np.testing.assert_allclose(out, 255 * 111)

    def test_scale_mean_std(self, weighted_sum):
        model = OnnxEdgeModel(weighted_sum, scale=0.5, mean=(0.5, 1.0, 0.5), std=(1.0, 0.5, 0.25))
        # channels: (1*.5-.5)/1 = 0, (2*.5-1)/.5 = 0, (3*.5-.5)/.25 = 4
        np.testing.assert_allclose(model(_image()), 400.0)

    def test_mean_is_in_channel_order(self, weighted_sum):
        model = OnnxEdgeModel(weighted_sum, channel_order="BGR", mean=(3.0, 0.0, 0.0))
        # BGR input (3, 2, 1) minus (3, 0, 0) -> (0, 2, 1)
        np.testing.assert_allclose(model(_image()), 0 + 20 + 100)

    def test_output_selection(self, weighted_sum):
        by_index = OnnxEdgeModel(weighted_sum, output=1)(_image())
        by_name = OnnxEdgeModel(weighted_sum, output="neg")(_image())
        last = OnnxEdgeModel(weighted_sum, output=-1)(_image())
        np.testing.assert_array_equal(by_index, -321)
        np.testing.assert_array_equal(by_name, by_index)
        np.testing.assert_array_equal(last, by_index)

    def test_sigmoid(self, weighted_sum):
        model = OnnxEdgeModel(weighted_sum, scale=1e-3, activation="sigmoid")
        np.testing.assert_allclose(model(_image()), 1 / (1 + np.exp(-0.321)), rtol=1e-6)
        extreme = OnnxEdgeModel(weighted_sum, output="neg", activation="sigmoid")
        out = extreme(np.full((2, 2), 255, np.uint8))  # logit -28305: exp overflows
        assert np.all(out == 0.0) and np.all(np.isfinite(out))


class TestPadding:
    @pytest.mark.parametrize("shape", [(5, 6), (7, 9), (1, 1), (8, 8), (16, 3)])
    @pytest.mark.parametrize("multiple", [1, 4, 16])
    def test_output_shape_is_input_shape(self, weighted_sum, shape, multiple):
        image = np.random.default_rng(0).integers(0, 256, shape).astype(np.uint8)
        model = OnnxEdgeModel(weighted_sum, size_multiple=multiple)
        x = model.preprocess(image)
        assert x.shape[2] % multiple == 0 and x.shape[3] % multiple == 0
        assert x.shape[2] - shape[0] < multiple and x.shape[3] - shape[1] < multiple
        out = model(image)
        assert out.shape == shape
        np.testing.assert_allclose(out, image * 111.0)

    def _rows(self, h=5, w=3):
        image = np.zeros((h, w, 3), np.float32)
        image[..., 0] = np.arange(h)[:, None]  # red = row index
        return image.astype(np.uint8)

    def test_no_padding_sees_zeros(self, pixel_below):
        out = OnnxEdgeModel(pixel_below)(self._rows())
        np.testing.assert_array_equal(out[:, 0], [1, 2, 3, 4, 0])

    def test_reflect_padding(self, pixel_below):
        out = OnnxEdgeModel(pixel_below, size_multiple=4, pad_mode="reflect")(self._rows())
        # padded rows 5..7 mirror rows 3, 2, 1: the last row sees row 3
        np.testing.assert_array_equal(out[:, 0], [1, 2, 3, 4, 3])

    def test_edge_padding(self, pixel_below):
        out = OnnxEdgeModel(pixel_below, size_multiple=4, pad_mode="edge")(self._rows())
        np.testing.assert_array_equal(out[:, 0], [1, 2, 3, 4, 4])

    def test_output_of_other_size_is_an_error(self, half_size):
        with pytest.raises(ValueError, match=r"output 'y' has shape \(1, 3, 2, 2\)"):
            OnnxEdgeModel(half_size)(np.zeros((4, 4), np.uint8))


class TestErrors:
    @pytest.mark.parametrize(
        ("kwargs", "match"),
        [
            ({"channel_order": "rgb"}, r"Invalid channel_order.*Got: 'rgb'"),
            ({"activation": "relu"}, r"Invalid activation.*Got: 'relu'"),
            ({"pad_mode": "wrap"}, r"Invalid pad_mode.*Got: 'wrap'"),
            ({"size_multiple": 0}, r"Invalid size_multiple.*Got: 0"),
            ({"size_multiple": 2.0}, r"Invalid size_multiple.*Got: 2.0"),
            ({"scale": 0}, r"Invalid scale.*Got: 0"),
            ({"mean": (1, 2)}, r"Invalid mean.*Got: \(1, 2\)"),
            ({"std": (1, 0, 1)}, r"Invalid std. Should be > 0"),
            ({"std": "abc"}, r"Invalid std"),
            ({"output": 2}, r"has 2 output\(s\) \(sum, neg\). Got index: 2"),
            ({"output": "prob"}, r"no output 'prob'. Outputs: sum, neg"),
            ({"output": None}, r"Invalid output"),
            ({"threads": 0}, r"Invalid threads.*Got: 0"),
        ],
    )
    def test_bad_arguments(self, weighted_sum, kwargs, match):
        with pytest.raises(ValueError, match=match):
            OnnxEdgeModel(weighted_sum, **kwargs)

    def test_missing_file(self, tmp_path):
        with pytest.raises(ValueError, match="ONNX model file not found"):
            OnnxEdgeModel(tmp_path / "nope.onnx")

    def test_corrupt_file(self, tmp_path):
        bad = tmp_path / "bad.onnx"
        bad.write_bytes(np.random.default_rng(0).bytes(500))
        with pytest.raises(ValueError, match=r"Cannot load ONNX model .*bad.onnx.*corrupt"):
            OnnxEdgeModel(bad)

    def test_missing_onnxruntime(self, monkeypatch):
        monkeypatch.setitem(sys.modules, "onnxruntime", None)
        with pytest.raises(ImportError, match=r"'onnxruntime'.*pip install 'csm-bench\[onnx\]'"):
            require("onnxruntime")
        with pytest.raises(ValueError, match="csm-bench"):  # reported as a user error
            require("onnxruntime")
        assert "csm-bench[onnx]" in INSTALL_HINT

    def test_importing_baselines_needs_no_onnxruntime(self):
        code = (
            "import sys\n"
            "for m in ('onnxruntime', 'onnx', 'h5py'): sys.modules[m] = None\n"
            "import baselines\n"
            "assert {'hed', 'onnx'} <= set(baselines.available())\n"
            "from baselines.onnx_model import OnnxEdgeModel\n"
            "try:\n"
            "    OnnxEdgeModel(sys.argv[1])\n"
            "except ValueError as e:\n"
            "    print(e)\n"
        )
        out = subprocess.run(
            [sys.executable, "-c", code, __file__], capture_output=True, text=True, check=True
        )
        assert "pip install 'csm-bench[onnx]'" in out.stdout


class TestSession:
    def test_one_session_per_path_and_threads(self, weighted_sum):
        a = OnnxEdgeModel(weighted_sum)
        b = OnnxEdgeModel(weighted_sum, channel_order="BGR")
        c = OnnxEdgeModel(weighted_sum, threads=2)
        assert a.session is b.session
        assert c.session is not a.session
        assert get_session(weighted_sum, threads=2) is c.session
        opts = c.session.get_session_options()
        assert opts.intra_op_num_threads == 2

    def test_open_session_is_not_shared(self, weighted_sum):
        # For a model checked before it is renamed into the cache: nothing keeps it.
        shared = get_session(weighted_sum, threads=2)
        fresh = open_session(weighted_sum, threads=2)
        assert fresh is not shared and open_session(weighted_sum, threads=2) is not fresh
        assert get_session(weighted_sum, threads=2) is shared
        assert fresh.get_session_options().intra_op_num_threads == 2
        x = np.arange(12, dtype=np.float32).reshape(1, 3, 2, 2)
        np.testing.assert_array_equal(fresh.run(None, {"x": x})[0], shared.run(None, {"x": x})[0])

    def test_open_session_errors(self, tmp_path):
        with pytest.raises(ValueError, match="ONNX model file not found"):
            open_session(tmp_path / "nope.onnx")
        (tmp_path / "bad.onnx").write_bytes(b"not onnx")
        with pytest.raises(ValueError, match=r"Cannot load ONNX model .*bad.onnx"):
            open_session(tmp_path / "bad.onnx")


class TestToml:
    def _write(self, tmp_path, text):
        path = tmp_path / "model.toml"
        path.write_text(text)
        return path

    def test_loads_all_keys(self, tmp_path, weighted_sum):
        toml = self._write(
            tmp_path,
            'path = "weighted_sum.onnx"\nchannel_order = "BGR"\nscale = 2.0\n'
            "mean = [0, 0, 0]\nstd = [1, 1, 2]\nsize_multiple = 8\n"
            'pad_mode = "edge"\noutput = "neg"\nactivation = "none"\n',
        )
        model = OnnxEdgeModel.from_toml(toml)
        assert model.path == weighted_sum
        assert (model.channel_order, model.size_multiple, model.pad_mode) == ("BGR", 8, "edge")
        # BGR (3, 2, 1) * 2 / (1, 1, 2) = (6, 4, 1) -> -(6 + 40 + 100)
        np.testing.assert_allclose(model(_image()), -146.0)

    def test_defaults_and_overrides(self, tmp_path, weighted_sum):
        toml = self._write(tmp_path, f'path = "{weighted_sum}"\n')
        model = OnnxEdgeModel.from_toml(toml, threads=2)
        assert model.threads == 2 and model.channel_order == "RGB"
        np.testing.assert_array_equal(model(_image()), 321)

    def test_unknown_key_names_key_and_file(self, tmp_path, weighted_sum):
        toml = self._write(tmp_path, 'path = "weighted_sum.onnx"\nmeans = [1, 2, 3]\n')
        with pytest.raises(
            ValueError, match=r"Unknown key\(s\) 'means' in model description .*model.toml"
        ):
            OnnxEdgeModel.from_toml(toml)

    def test_missing_path_key(self, tmp_path):
        toml = self._write(tmp_path, 'channel_order = "RGB"\n')
        with pytest.raises(ValueError, match=r"Missing key 'path'.*model.toml"):
            OnnxEdgeModel.from_toml(toml)

    def test_bad_value_type(self, tmp_path):
        toml = self._write(tmp_path, "path = 3\n")
        with pytest.raises(ValueError, match=r"Invalid key 'path' in model description"):
            OnnxEdgeModel.from_toml(toml)

    def test_invalid_toml(self, tmp_path):
        toml = self._write(tmp_path, "path = \n")
        with pytest.raises(ValueError, match=r"Invalid TOML in model description .*model.toml"):
            OnnxEdgeModel.from_toml(toml)

    def test_missing_toml(self, tmp_path):
        with pytest.raises(ValueError, match="Model description not found"):
            OnnxEdgeModel.from_toml(tmp_path / "none.toml")

    def test_not_utf8_names_the_file(self, tmp_path):
        # A PNG given as the description used to say only "'utf-8' codec can't decode".
        path = tmp_path / "photo.png"
        path.write_bytes(b"\x89PNG\r\n")
        with pytest.raises(ValueError, match=r"Invalid model description .*photo.png: not UTF-8"):
            OnnxEdgeModel.from_toml(path)

    @pytest.mark.parametrize("model", [None, 5])
    def test_not_a_path(self, model):
        with pytest.raises(ValueError, match=f"Invalid model. Should be the path .* Got: {model}"):
            baselines.get("onnx", model=model)

    def test_missing_model_file(self, tmp_path):
        toml = self._write(tmp_path, 'path = "gone.onnx"\n')
        with pytest.raises(ValueError, match=r"ONNX model file not found: .*gone.onnx"):
            OnnxEdgeModel.from_toml(toml)


class TestOnnxDetector:
    def test_registry(self, tmp_path, weighted_sum):
        toml = tmp_path / "m.toml"
        toml.write_text('path = "weighted_sum.onnx"\nscale = 0.001\nactivation = "sigmoid"\n')
        det = baselines.get("onnx", model=toml, threshold=0.6)
        assert det.name == "onnx" and det.strength_range == (0.0, 1.0)
        image = np.zeros((20, 20), np.uint8)
        image[:, 9:12] = [100, 200, 100]  # a bright line, a ridge of the output
        s = det.strength(image)
        assert s.shape == (20, 20) and s.dtype == np.float32
        edges = det.detect(image)
        assert edges.dtype == bool and edges.shape == (20, 20)
        # sigmoid(0) = 0.5 off the line (not above 0.6), sigmoid(11.1) and sigmoid(22.2)
        # on it: only the crest survives non-maximum suppression
        np.testing.assert_array_equal(np.flatnonzero(edges.any(axis=0)), [10])
        assert det.spec()["params"] == {"model": str(toml), "threshold": 0.6, "threads": 1}

    def test_no_sigmoid_no_range(self, tmp_path, weighted_sum):
        toml = tmp_path / "m.toml"
        toml.write_text('path = "weighted_sum.onnx"\n')
        assert baselines.get("onnx", model=toml).strength_range is None

    def test_requires_model(self):
        with pytest.raises(ValueError, match="Invalid parameters for method 'onnx'"):
            baselines.get("onnx")

    def test_bad_threshold(self, tmp_path, weighted_sum):
        toml = tmp_path / "m.toml"
        toml.write_text('path = "weighted_sum.onnx"\n')
        with pytest.raises(ValueError, match="Invalid threshold"):
            baselines.get("onnx", model=toml, threshold=float("nan"))
