"""Declared detector parameters (baselines.params), checked from the class alone, and the
registry's table: one mechanism for constructors and profiles, no import cycle."""

from __future__ import annotations

import ast
import inspect
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import baselines
import csm
from baselines import Detector, Param, registry
from baselines.params import REQUIRED

BASELINES = Path(baselines.__file__).parent
# Each shipped method with parameters in another mode, for the class-only checks.
VARIANTS = [
    ("sobel", {}),
    ("sobel", {"threshold": "fraction", "fraction": 0.3}),
    ("canny", {}),
    ("canny", {"thresholds": "median"}),
    ("canny", {"thresholds": [20, 60]}),
    ("csm", {}),
    ("csm", {"configs": [[2, 3, 40.0]], "threshold_mode": "rms"}),
    ("csm", {"preset": "truth-f1", "threshold_scale": 0.5}),
    ("sm", {}),
    ("sm", {"block": [4, 8], "threshold": 9}),
]


class TestParam:
    @pytest.mark.parametrize(
        ("spec", "value", "message"),
        [
            (Param("f", "number", minimum=0, maximum=1), 2, "Should be in [0, 1]. Got: 2"),
            (
                Param(
                    "g", "number", minimum=0, maximum=math.inf, open_minimum=True, open_maximum=True
                ),
                0,
                "Should be in (0, inf). Got: 0",
            ),
            (Param("t", "number"), math.nan, "Should be a finite number. Got: nan"),
            (Param("t", "number", minimum=0), True, "Should be a number >= 0. Got: True"),
            (
                Param("n", "integer", minimum=1, maximum=256),
                2.0,
                "Should be an integer in [1, 256]. Got: 2.0",
            ),
            (Param("b", "bool"), 1, "Should be True or False. Got: 1"),
            (
                Param("c", "choice", choices=("raw", "rms")),
                "mean",
                "Should be one of 'raw', 'rms'. Got: 'mean'",
            ),
            (
                Param("p", "path", rule="the path of a file"),
                5,
                "Should be the path of a file. Got: 5",
            ),
            (
                Param("u", "number", minimum=0, choices=("matlab", "otsu")),
                "mat",
                "Should be a number >= 0 or one of 'matlab', 'otsu'. Got: 'mat'",
            ),
        ],
    )
    def test_a_bad_value_names_the_parameter_the_rule_and_the_value(self, spec, value, message):
        with pytest.raises(ValueError) as info:
            spec.check(value)
        assert str(info.value) == f"Invalid {spec.name}. {message}"

    def test_a_union_gives_each_form_back_checked(self):
        spec = Param("threshold", "number", minimum=0, choices=("matlab",))
        assert spec.check("matlab") == "matlab"
        assert spec.check(np.int64(3)) == 3.0 and type(spec.check(3)) is float
        assert Param("n", "integer").check(np.int32(4)) == 4
        assert Param("p", "path").check(Path("a/b.toml")) == "a/b.toml"

    def test_none_is_accepted_only_when_it_is_the_default(self):
        assert Param("s", "bool").with_default(None).check(None) is None
        with pytest.raises(ValueError, match="Invalid s"):
            Param("s", "bool").with_default(True).check(None)

    def test_a_kind_of_its_own_needs_a_coerce_function(self):
        with pytest.raises(TypeError, match="coerce"):
            Param("configs", "configs")


class TestDeclaredParameters:
    @pytest.mark.parametrize("name", sorted(registry.BUILTIN))
    def test_every_shipped_class_declares_each_constructor_argument(self, name):
        cls = baselines.detector_class(name)
        assert cls.PARAMS is not None
        assert [p.name for p in cls.PARAMS] == list(cls.parameter_names())
        # The defaults are the constructor's own (taken from its signature).
        signature = inspect.signature(cls.__init__).parameters
        for spec in cls.PARAMS:
            default = signature[spec.name].default
            assert spec.default == (REQUIRED if default is inspect.Parameter.empty else default)

    def test_a_class_whose_params_and_constructor_differ_is_refused(self):
        with pytest.raises(TypeError, match=r"declares \['a'\], but its constructor takes \['b'\]"):

            class Drift(Detector):  # pragma: no cover - never instantiated
                PARAMS = (Param("a", "number"),)

                def __init__(self, *, b=1.0):
                    super().__init__(b=b)

    @pytest.mark.parametrize(("name", "params"), VARIANTS)
    def test_check_params_is_what_the_constructor_records(self, name, params):
        cls = baselines.detector_class(name)
        detector = baselines.get(name, **params)
        assert cls.check_params(params) == detector.params
        checked = cls.check_params(params)
        assert cls.tune_limit(checked) == detector.max_tune_budget()
        assert cls.tune_settings(checked, 9) == detector.tune_space(9)

    @pytest.mark.parametrize(
        ("name", "params", "message"),
        [
            ("sobel", {"threshold": -1}, "Invalid threshold. Should be a number >= 0 or one of"),
            (
                "sobel",
                {"fraction": 0.5},
                "Invalid fraction. It applies only to threshold='fraction'",
            ),
            ("canny", {"blur_sigma": 1.0}, "Invalid blur_sigma. It applies only to"),
            ("canny", {"gaussian_sigma": 2000.0}, "Should be at most 1000 pixels. Got: 2000.0"),
            ("csm", {"configs": []}, "Invalid configs. Should hold at least one. Got: []"),
            ("csm", {"preset": "papr-ga"}, "Unknown CSM preset 'papr-ga'. Did you mean"),
            ("sm", {"block": [0, 2]}, "Invalid block"),
            ("hed", {"threshold": 1.5}, "Invalid threshold. Should be in [0, 1]. Got: 1.5"),
            ("hed", {"threads": 0}, "Invalid threads. Should be an integer in [1, 256]. Got: 0"),
            ("onnx", {}, "Invalid parameters for method 'onnx': missing required 'model'"),
            ("onnx", {"model": None}, "Invalid model. Should be the path of a TOML description"),
            ("sobel", {"bogus": 1}, "Invalid parameters for method 'sobel': unknown 'bogus'. "),
        ],
    )
    def test_check_params_refuses_what_the_constructor_refuses(self, name, params, message):
        with pytest.raises(ValueError) as info:
            baselines.detector_class(name).check_params(params)
        assert message in str(info.value)

    def test_hed_is_checked_without_building_its_model(self, monkeypatch):
        from baselines.hed import detector as hed

        def no_model(**_):
            raise AssertionError("the model was built")

        monkeypatch.setattr(hed, "hed_model_path", no_model)
        assert hed.HedDetector.check_params({"threshold": 0.3}) == {"threshold": 0.3, "threads": 1}
        assert hed.HedDetector.tune_limit({"threshold": 0.3, "threads": 1}) > 900


class TestCsmConfigs:
    def test_one_conversion_to_the_form_csm_takes(self, monkeypatch):
        # A profile's [m, n, threshold] lists reach combined_edges as csm.Config values,
        # scaled; params records them as JSON dicts.
        seen = []

        def combined_edges(image, configs, **options):
            seen.append(configs)
            return np.zeros(np.shape(image), bool)

        detector = baselines.get("csm", configs=[[4, 2, 30]], threshold_scale=2.0)
        monkeypatch.setattr(csm, "combined_edges", combined_edges)
        detector.detect(np.zeros((8, 8), np.uint8))
        assert seen == [[csm.Config(4, 2, 60.0)]]
        assert all(type(c) is csm.Config for c in seen[0])
        assert detector.params["configs"] == [{"m": 4, "n": 2, "threshold": 30.0}]
        assert json.loads(json.dumps(detector.params))["configs"] == detector.params["configs"]

    def test_every_form_of_a_config_is_the_same_detector(self):
        forms = [[[4, 2, 30.0]], [{"m": 4, "n": 2, "threshold": 30}], [csm.Config(4, 2, 30.0)]]
        params = [baselines.get("csm", configs=form).params for form in forms]
        assert params[0] == params[1] == params[2]

    def test_the_preset_is_parsed_by_csm(self, tmp_path):
        from baselines.csm_detector import load_preset

        path = tmp_path / "p.json"
        path.write_text(json.dumps({"configs": [{"m": 3, "n": 5, "threshold": 9}], "seams": True}))
        assert load_preset(str(path)) == csm.load_configs(str(path))
        path.write_text(json.dumps({"configs": [], "seams": True}))
        with pytest.raises(ValueError, match=r"^Invalid preset '.*p\.json': Invalid configs\."):
            load_preset(str(path))


class TestRegistry:
    def test_importing_baselines_loads_no_detector(self):
        code = (
            "import sys, baselines\n"
            "names = baselines.available()\n"
            "baselines.detector_class('sobel')\n"
            "print(sorted(m for m in sys.modules if m.startswith('baselines.')))\n"
        )
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        ).stdout
        loaded = set(ast.literal_eval(out))
        assert "baselines.sobel" in loaded
        assert not loaded & {"baselines.canny", "baselines.csm_detector", "baselines.hed"}

    def test_no_module_imports_the_registry_that_the_registry_imports(self):
        # The registry imports base (and params); the detector modules import base, never
        # the registry, which finds them through its table by name.
        def imports(path: Path) -> set[str]:
            # The modules of baselines/ that ``path`` imports from, relative to baselines.
            package = path.parent.relative_to(BASELINES).parts
            found = set()
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, ast.ImportFrom) and node.level:
                    base = package[: len(package) + 1 - node.level]
                    names = [node.module] if node.module else [alias.name for alias in node.names]
                    found.update(".".join((*base, name)) for name in names)
            return found

        assert imports(BASELINES / "registry.py") == {"base"}
        for path in BASELINES.rglob("*.py"):
            if path.relative_to(BASELINES).as_posix() not in ("__init__.py", "registry.py"):
                assert "registry" not in imports(path), path.name
        for target in registry.BUILTIN.values():
            module = target.split(":")[0].removeprefix("baselines.")
            assert (BASELINES / f"{module.replace('.', '/')}.py").is_file()

    def test_the_table_names_each_class_by_its_own_name(self):
        for name in registry.BUILTIN:
            assert baselines.detector_class(name).name == name
        assert set(baselines.describe()) == set(registry.BUILTIN)

    def test_a_plugin_registers_beside_the_table(self, monkeypatch):
        monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))

        @baselines.register("flat-plugin", description="nothing")
        class Flat(Detector):
            def detect(self, image):
                return np.zeros(np.shape(image)[:2], bool)

            def strength(self, image):
                return np.zeros(np.shape(image)[:2], np.float32)

        assert "flat-plugin" in baselines.available()
        assert baselines.detector_class("flat-plugin") is Flat
        assert Flat.check_params({}) == {} and not Flat.can_tune()
        with pytest.raises(ValueError, match="unknown 'x'"):
            Flat.check_params({"x": 1})
        with pytest.raises(ValueError, match=r"Unknown method 'flat-plugn'\. Did you mean"):
            baselines.get("flat-plugn")
