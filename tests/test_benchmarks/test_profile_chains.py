"""Chains of degradations in a profile's scene groups (``before``, ``after``) and the
options of the degradations a group sweeps (``degradation_options``): parsing and every
error, the order and seeds of the steps, the cache keys of cases without them, and a run
of a chained group through ``csm-bench run`` to its report."""

from __future__ import annotations

import json
import textwrap

import numpy as np
import pandas as pd
import pytest

import synthetic
from bench_common.results import read_results
from benchmarks.cli import main
from benchmarks.running.cases import Case, build_cases, degradation_seed, render_case
from benchmarks.running.profiles import load_profile
from benchmarks.running.tuning import tuning_cases

SIZE = (48, 64)

PROFILE = """
name = "chains"
size = [48, 64]
seeds = [0]
[[methods]]
name = "canny"
[[scenes]]
group = "dusk"
shapes = {shapes}
{group}
"""


def _write(tmp_path, group: str, shapes: str = '["pole"]') -> str:
    path = tmp_path / "p.toml"
    path.write_text(PROFILE.format(group=textwrap.dedent(group), shapes=shapes))
    return str(path)


def _load(tmp_path, group: str, shapes: str = '["pole"]'):
    return load_profile(_write(tmp_path, group, shapes))


CHAINED = """
degradations = { none = [0], motion_blur = [3, 5], defocus = [2] }
degradation_options = { motion_blur = { angle = 30 } }
before = [{ kind = "low_light", level = 4 }, { kind = "rolling_shutter", level = 4 }]
after = [
    { kind = "motion_blur", level = 2, options = { angle = 90 } },
    { kind = "gaussian_noise", level = 5 },
]
"""


class TestParsing:
    def test_the_group_holds_its_chains_and_options(self, tmp_path):
        (group,) = _load(tmp_path, CHAINED).scenes
        assert group.before == (("low_light", 4.0, ()), ("rolling_shutter", 4.0, ()))
        assert group.after == (
            ("motion_blur", 2.0, (("angle", 90.0),)),
            ("gaussian_noise", 5.0, ()),
        )
        assert group.degradation_options == {"motion_blur": (("angle", 30.0),)}

    def test_metadata_records_them(self, tmp_path):
        (record,) = _load(tmp_path, CHAINED).to_dict()["scenes"]
        assert record["before"] == [
            {"kind": "low_light", "level": 4.0},
            {"kind": "rolling_shutter", "level": 4.0},
        ]
        assert record["after"] == [
            {"kind": "motion_blur", "level": 2.0, "options": {"angle": 90.0}},
            {"kind": "gaussian_noise", "level": 5.0},
        ]
        assert record["degradation_options"] == {"motion_blur": {"angle": 30.0}}
        json.dumps(record)  # plain data for metadata.json

    def test_a_group_without_them_records_what_it_did(self, tmp_path):
        (record,) = _load(tmp_path, "degradations = { blur = [1] }").to_dict()["scenes"]
        assert list(record) == [
            "group", "shapes", "params", "sweep", "degradations", "tune", "contour"
        ]  # fmt: skip

    def test_the_given_options_only(self, tmp_path):
        # No default filled in: a kind gaining an option leaves other cases' keys alone.
        (group,) = _load(tmp_path, 'after = [{ kind = "motion_blur", level = 2 }]').scenes
        assert group.after == (("motion_blur", 2.0, ()),)


def _error(tmp_path, group: str, message: str, shapes: str = '["pole"]') -> None:
    path = _write(tmp_path, group, shapes)
    with pytest.raises(ValueError) as info:
        load_profile(path)
    text = str(info.value)
    assert text.startswith(f"Invalid profile {path}: "), text
    assert message in text, text


class TestErrors:
    @pytest.mark.parametrize(
        "group, message",
        [
            (
                'before = { kind = "low_light" }',
                "'scenes[0].before' should be an array of steps",
            ),
            ("after = [4]", "'scenes[0].after[0]' should be a table"),
            ("before = [{ level = 4 }]", "'scenes[0].before[0]' should name its degradation"),
            (
                'after = [{ kind = "low_lite", level = 4 }]',
                "'scenes[0].after[0].kind': Unknown degradation 'low_lite'. Did you mean "
                "'low_light'",
            ),
            (
                "after = [{ kind = 3, level = 4 }]",
                "'scenes[0].after[0].kind': Unknown degradation 3",
            ),
            (
                'before = [{ kind = "none", level = 1 }]',
                "'scenes[0].before[0].kind': Unknown degradation 'none'",
            ),
            (
                'before = [{ kind = "defocus" }]',
                "'scenes[0].before[0]' should give the level of defocus as 'level'",
            ),
            (
                'before = [{ kind = "defocus", level = -1 }]',
                "'scenes[0].before[0].level' should hold finite numbers >= 0. Got: -1",
            ),
            (
                'before = [{ kind = "defocus", level = "2" }]',
                "'scenes[0].before[0].level' should hold finite numbers >= 0. Got: '2'",
            ),
            (
                'before = [{ kind = "defocus", level = true }]',
                "'scenes[0].before[0].level' should hold finite numbers >= 0. Got: True",
            ),
            (
                'before = [{ kind = "defocus", level = nan }]',
                "'scenes[0].before[0].level' should hold finite numbers >= 0. Got: nan",
            ),
            (
                'after = [{ kind = "blur", level = 1 }, { kind = "defocus", level = 0 }]',
                "'scenes[0].after[1].level': level 0 of defocus does nothing (the image as it "
                "is); give a level > 0 or remove the step. Got: 0",
            ),
            (
                'after = [{ kind = "low_light", level = 30 }]',
                "'scenes[0].after[0].level': Invalid level for low_light. Should be a finite "
                "number >= 0 and <= 24",
            ),
            (
                'after = [{ kind = "jpeg", level = 2.5 }]',
                "'scenes[0].after[0].level': Invalid level for jpeg. Should be an integer",
            ),
            (
                'after = [{ kind = "motion_blur", level = 2, options = { angel = 30 } }]',
                "'scenes[0].after[0].options.angel': Unknown option 'angel' of degradation "
                "'motion_blur'. Did you mean 'angle'?",
            ),
            (
                'after = [{ kind = "motion_blur", level = 2, options = { angle = 180 } }]',
                "'scenes[0].after[0].options.angle': Invalid option 'angle' of degradation "
                "'motion_blur'. Should be a finite number in [0, 180) (degrees). Got: 180",
            ),
            (
                'after = [{ kind = "low_light", level = 2, options = { angle = 30 } }]',
                "'scenes[0].after[0].options.angle': Invalid option 'angle' of degradation "
                "'low_light'. It takes no options",
            ),
            (
                'before = [{ kind = "rolling_shutter", level = 2, options = { angle = 30 } }]',
                "unknown key 'options' in scenes[0].before[0]. Allowed keys: kind, level",
            ),
            (
                # An option is given in the step's options table, not beside kind and level.
                'after = [{ kind = "motion_blur", level = 2, angle = 30 }]',
                "'scenes[0].after[0]': Unknown key 'angle'. Available: kind, level, options; "
                "give the options of motion_blur as options = { angle = ... }",
            ),
            (
                'after = [{ kind = "blur", level = 2, optoins = { angle = 30 } }]',
                "'scenes[0].after[0]': Unknown key 'optoins'. Did you mean 'options'?",
            ),
            (
                'after = [{ kind = "motion_blur", level = 2, options = 30 }]',
                "'scenes[0].after[0].options' should be a non-empty table { option = value }",
            ),
            (
                'after = [{ kind = "motion_blur", level = 2, options = {} }]',
                "'scenes[0].after[0].options' should be a non-empty table { option = value }",
            ),
            (
                'before = [{ kind = "rolling_shutter", level = 300 }]',
                "'scenes[0].before[0].level': Invalid level for rolling_shutter. Should be a "
                "number in [0, 200]",
            ),
            (
                "degradations = { rolling_shutter = [4] }\n"
                'before = [{ kind = "rolling_shutter", level = 2 }]',
                "'scenes[0].before[0].kind': 'rolling_shutter' is also swept by the group",
            ),
            (
                'before = [{ kind = "rolling_shutter", level = 2 }, '
                '{ kind = "rolling_shutter", level = 3 }]',
                "'scenes[0].before[1].kind': 'rolling_shutter' is in the group's chains twice",
            ),
            (
                'after = [{ kind = "rolling_shutter", level = 3 }]',
                "'scenes[0].after[0].kind': 'rolling_shutter' is a scene degradation; it acts "
                "on the scene, before every image step, so it belongs in 'before'",
            ),
            (
                "degradations = { blur = [1] }\ndegradation_options = { blur = {} }",
                "'scenes[0].degradation_options.blur': blur takes no options; remove it. Got: {}",
            ),
            (
                "degradations = { motion_blur = [2] }\ndegradation_options = { motion_blur = {} }",
                "'scenes[0].degradation_options.motion_blur': the table is empty; remove it.",
            ),
            (
                "degradation_options = { none = {} }",
                "'scenes[0].degradation_options.none': the group sweeps no image "
                "degradation, so it takes no degradation options",
            ),
            (
                "params = { rolling_shutter = 5 }\n"
                'before = [{ kind = "rolling_shutter", level = 2 }]',
                "'scenes[0].before[0].level': 'rolling_shutter' is in the group's params too",
            ),
            (
                "degradations = { blur = [1] }\ndegradation_options = [1]",
                "'scenes[0].degradation_options' should be a table",
            ),
            (
                "degradations = { blur = [1], motion_blur = [2] }\n"
                "degradation_options = { motion_blr = { angle = 3 } }",
                "'scenes[0].degradation_options.motion_blr': Unknown degradation 'motion_blr' "
                "among the image degradations it sweeps. Did you mean 'motion_blur'?",
            ),
            (
                "degradations = { blur = [1] }\n"
                "degradation_options = { motion_blur = { angle = 3 } }",
                "'scenes[0].degradation_options.motion_blur': Unknown degradation "
                "'motion_blur' among the image degradations it sweeps",
            ),
            (
                "degradations = { motion_blur = [2] }\ndegradation_options = { motion_blur = 3 }",
                "'scenes[0].degradation_options.motion_blur' should be a table",
            ),
            (
                "degradations = { motion_blur = [2] }\n"
                "degradation_options = { motion_blur = { angel = 3 } }",
                "'scenes[0].degradation_options.motion_blur.angel': Unknown option 'angel'",
            ),
            (
                "degradations = { motion_blur = [2] }\n"
                "degradation_options = { motion_blur = { angle = -1 } }",
                "'scenes[0].degradation_options.motion_blur.angle': Invalid option 'angle' "
                "of degradation 'motion_blur'. Should be a finite number in [0, 180) "
                "(degrees). Got: -1",
            ),
            (
                "degradations = { blur = [1] }\ndegradation_options = { blur = { sigma = 3 } }",
                "'scenes[0].degradation_options.blur.sigma': Invalid option 'sigma' of "
                "degradation 'blur'. It takes no options",
            ),
        ],
    )
    def test_refused_naming_the_key_and_the_value(self, tmp_path, group, message):
        _error(tmp_path, group, message)

    def test_a_scene_degradation_on_a_scene_that_does_not_take_it(self, tmp_path):
        _error(
            tmp_path,
            'before = [{ kind = "rolling_shutter", level = 4 }]',
            "'scenes[0].before[0].level': shape 'circle' does not take rolling_shutter = 4",
            shapes='["pole", "circle"]',
        )


def _by_hand(case: Case, scene_image, steps) -> np.ndarray:
    """``steps`` (name, kind, level, options) degraded one by one with ``degrade``."""
    image = scene_image
    for name, kind, level, options in steps:
        if name == "own":
            seed = case.degradation_seed()
        else:
            seed = degradation_seed(case.seed, f"{name}:{kind}", stream=1)
        image = synthetic.degrade(image, kind, level, seed=seed, **options)
    return image


class TestRender:
    def test_the_steps_in_order_with_their_own_seeds(self, tmp_path):
        profile = _load(tmp_path, CHAINED)
        cases = {(c.degradation, c.level): c for c in build_cases(profile)}
        case = cases[("motion_blur", 5.0)]
        scene, image = render_case(case)
        clean = synthetic.make_scene("pole", size=SIZE, seed=0, rolling_shutter=4.0)
        np.testing.assert_array_equal(scene.contour, clean.contour)
        steps = [
            ("before0", "low_light", 4.0, {}),
            ("own", "motion_blur", 5.0, {"angle": 30.0}),
            ("after0", "motion_blur", 2.0, {"angle": 90.0}),
            ("after1", "gaussian_noise", 5.0, {}),
        ]
        np.testing.assert_array_equal(image, _by_hand(case, clean.image, steps))
        # Another order, or another step's seed, gives another image: the comparison
        # above tells them apart.
        swapped = [steps[0], steps[2], steps[1], steps[3]]
        assert not np.array_equal(image, _by_hand(case, clean.image, swapped))
        reseeded = [*steps[:3], ("after0", "gaussian_noise", 5.0, {})]  # another step's seed
        assert not np.array_equal(image, _by_hand(case, clean.image, reseeded))

    def test_level_zero_is_the_chain_alone_without_options(self, tmp_path):
        text = CHAINED.replace("motion_blur = [3, 5]", "motion_blur = [0, 3, 5]")
        cases = [c for c in build_cases(_load(tmp_path, text)) if c.level == 0]
        assert [c.degradation for c in cases] == ["none", "motion_blur"]
        assert [c.degradation_options for c in cases] == [(), ()]
        clean = synthetic.make_scene("pole", size=SIZE, seed=0, rolling_shutter=4.0)
        steps = [
            ("before0", "low_light", 4.0, {}),
            ("after0", "motion_blur", 2.0, {"angle": 90.0}),
            ("after1", "gaussian_noise", 5.0, {}),
        ]
        for case in cases:
            np.testing.assert_array_equal(render_case(case)[1], _by_hand(case, clean.image, steps))

    def test_a_flat_shape_through_image_steps(self, tmp_path):
        text = 'degradations = { blur = [1] }\nbefore = [{ kind = "low_light", level = 6 }]'
        (case,) = build_cases(_load(tmp_path, text, shapes='["circle"]'))
        clean = synthetic.make_scene("circle", size=SIZE, seed=0)
        steps = [("before0", "low_light", 6.0, {}), ("own", "blur", 1.0, {})]
        np.testing.assert_array_equal(render_case(case)[1], _by_hand(case, clean.image, steps))

    def test_a_scene_degradation_in_a_chain_moves_the_truth(self, tmp_path):
        text = 'before = [{ kind = "rolling_shutter", level = 40 }]'
        (case,) = build_cases(_load(tmp_path, text))
        assert case.scene_params == {"rolling_shutter": 40.0} and case.before == ()
        scene, image = render_case(case)
        clean = synthetic.make_scene("pole", size=SIZE, seed=0)
        direct = synthetic.make_scene("pole", size=SIZE, seed=0, rolling_shutter=40.0)
        assert not np.array_equal(scene.contour, clean.contour)
        np.testing.assert_array_equal(scene.contour, direct.contour)
        np.testing.assert_array_equal(image, direct.image)


#: The fields of a case, and so its cache key's inputs, before chains existed.
OLD_FIELDS = [
    "group", "shape", "seed", "degradation", "level", "sweep", "sweep_value",
    "scene_params", "size", "role",
]  # fmt: skip


class TestCacheKeys:
    def test_a_case_without_chains_keeps_its_key(self, tmp_path):
        for case in build_cases(_load(tmp_path, "degradations = { none = [0], blur = [1] }")):
            d = case.to_dict()
            assert list(d) == OLD_FIELDS
            assert d == {name: getattr(case, name) for name in OLD_FIELDS} | {"size": [48, 64]}

    def test_chains_and_options_change_the_key(self, tmp_path):
        (plain,) = build_cases(_load(tmp_path, "degradations = { motion_blur = [3] }"))
        (optioned,) = build_cases(
            _load(
                tmp_path,
                "degradations = { motion_blur = [3] }\n"
                "degradation_options = { motion_blur = { angle = 30 } }",
            )
        )
        keys = {json.dumps(c.to_dict(), sort_keys=True) for c in (plain, optioned)}
        assert len(keys) == 2
        assert optioned.to_dict()["degradation_options"] == (("angle", 30.0),)

    def test_chain_seeds_are_distinct_and_stable(self, tmp_path):
        text = (
            "degradations = { gaussian_noise = [5] }\n"
            'before = [{ kind = "gaussian_noise", level = 5 }]\n'
            'after = [{ kind = "gaussian_noise", level = 5 }, { kind = "gaussian_noise", level = 5 }]'
        )
        (case,) = build_cases(_load(tmp_path, text))
        seeds = [seed for *_, seed in case.steps()]
        assert len(set(seeds)) == 4
        assert (
            seeds[1] == degradation_seed(0, "gaussian_noise", stream=1) == case.degradation_seed()
        )
        assert seeds[0] == degradation_seed(0, "before0:gaussian_noise", stream=1)
        assert seeds[2:] == [
            degradation_seed(0, f"after{i}:gaussian_noise", stream=1) for i in range(2)
        ]


#: The head of a profile that tunes Sobel: its [[scenes]] follow.
TUNED = """
name = "chain-run"
size = [32, 32]
seeds = [0]
tuning_seeds = [100]
tune_budget = 2

[[methods]]
name = "sobel"
tune = true
"""


class TestTuning:
    def test_a_chained_group_tunes_on_its_own_chain(self, tmp_path):
        path = tmp_path / "t.toml"
        path.write_text(
            TUNED
            + textwrap.dedent(
                """
                [[scenes]]
                group = "plain"
                shapes = ["circle"]
                degradations = { none = [0], blur = [0, 1] }
                tune = true
                [[scenes]]
                group = "chained"
                shapes = ["circle"]
                degradations = { none = [0], blur = [0, 1] }
                before = [{ kind = "gaussian_noise", level = 20 }]
                tune = true
                """
            )
        )
        cases = tuning_cases(load_profile(path))
        # Each group's clean case once and its blur case; the chained ones keep their chain.
        assert [(c.group, c.degradation, c.level) for c in cases] == [
            ("plain", "none", 0.0), ("plain", "blur", 1.0),
            ("chained", "none", 0.0), ("chained", "blur", 1.0),
        ]  # fmt: skip
        assert [c.before for c in cases] == [(), (), *[(("gaussian_noise", 20.0, ()),)] * 2]


RUN = (
    TUNED
    + """
[[scenes]]
group = "plain"
shapes = ["circle"]
degradations = { none = [0], motion_blur = [3] }
tune = true

[[scenes]]
group = "chained"
shapes = ["circle"]
degradations = { none = [0], motion_blur = [3] }
degradation_options = { motion_blur = { angle = 30 } }
before = [{ kind = "low_light", level = 4 }]
after = [{ kind = "blur", level = 1 }]
tune = true
"""
)


class TestRun:
    def test_a_chained_group_runs_to_its_report(self, tmp_path, capsys):
        path = tmp_path / "p.toml"
        path.write_text(RUN)
        out = tmp_path / "out"
        assert main(["run", "--profile", str(path), "--out", str(out), "--workers", "1",
                     "--no-progress"]) == 0  # fmt: skip
        capsys.readouterr()
        table, _, meta = read_results(out)
        rows = table[table["protocol"] == "default"]
        keys = ["group", "degradation", "level"]
        assert rows[keys].to_records(index=False).tolist() == [
            ("plain", "none", 0.0), ("plain", "motion_blur", 3.0),
            ("chained", "none", 0.0), ("chained", "motion_blur", 3.0),
        ]  # fmt: skip
        # The chain is the chained group's own: its clean scene is another image.
        tol = rows.set_index(["group", "degradation"])["tol_f1"]
        assert tol[("plain", "none")] != tol[("chained", "none")]
        tuned = meta["tuned"]["sobel"]["chosen"]
        assert [(r["group"], r["degradation"]) for r in tuned] == [
            ("plain", "none"), ("plain", "motion_blur"),
            ("chained", "none"), ("chained", "motion_blur"),
        ]  # fmt: skip
        assert set(meta["degradations"]) == {"motion_blur", "low_light", "blur"}
        angle = meta["degradations"]["motion_blur"]["options"]["angle"]
        assert angle["unit"] == "degrees"
        # The range of an option says whether its maximum is valid; a kind without options
        # is recorded as before options existed.
        assert angle["range"] == [0.0, 180.0] and angle["maximum_exclusive"] is True
        assert set(meta["degradations"]["blur"]) == {
            "unit", "range", "description", "moves_geometry"
        }  # fmt: skip
        chained = meta["profile"]["scenes"][1]
        assert chained["before"] == [{"kind": "low_light", "level": 4.0}]
        report = (out / "report" / "report.md").read_text()
        expected = (
            "every case also goes through: before its own degradation, low_light 4 (EV "
            "below a 10,000 e- exposure); after it, blur 1 (pixels (sigma)); it sweeps "
            "motion_blur at angle 30 deg"
        )
        assert "Group `chained`, 32x32 images." in report
        assert report.count(expected) == 1, report  # the differences
        assert report.count("E" + expected[1:]) == 1, report  # a sentence of the Scenes section
        scenes = report[report.index("Group `plain`") :].split("\n\n")[0]
        assert "every case also goes through" not in scenes


WEARABLE = """
name = "chain-street"
size = [48, 64]
seeds = [0]

[[methods]]
name = "canny"

[[scenes]]
group = "street"
shapes = ["pole"]
degradations = { none = [0], defocus = [2] }

[[scenes]]
group = "dusk"
shapes = ["pole"]
degradations = { none = [0], defocus = [2] }
before = [{ kind = "low_light", level = 6 }]
"""


class TestWearableSection:
    def test_a_chained_group_is_not_merged_with_another(self, tmp_path, capsys):
        path = tmp_path / "p.toml"
        path.write_text(WEARABLE)
        out = tmp_path / "out"
        assert main(["run", "--profile", str(path), "--out", str(out), "--workers", "1",
                     "--no-progress"]) == 0  # fmt: skip
        capsys.readouterr()
        report = (out / "report" / "report.md").read_text()
        section = report.split("## Wearable conditions", 1)[1].split("\n## ", 1)[0]
        for condition in (
            "`street`: clean", "`street`: defocus 2",
            "`dusk` (low_light 6): chain only", "`dusk` (low_light 6): chain and defocus 2",
        ):  # fmt: skip
            assert f"| {condition} |" in section, section
        assert (
            "Group `dusk`: every case also goes through: before its own degradation, "
            "low_light 6 (EV below a 10,000 e- exposure)." in section
        )
        summary = pd.read_csv(out / "report" / "tables" / "wearable_part_recall.csv")
        table, _, _ = read_results(out)
        for group in ("street", "dusk"):
            mine = summary[(summary["group"] == group) & (summary["degradation"] == "none")]
            clean = table[(table["group"] == group) & (table["level"] == 0)]
            assert mine["part_recall"].tolist() == [pytest.approx(clean["part_recall"].mean())]
        assert len(summary) == 4


SM_PROFILE = """
name = "sm"
size = [48, 64]
seeds = [0]
[[methods]]
name = "sm"
[[methods]]
name = "csm"
[[scenes]]
group = "plain"
shapes = ["circle"]
[[scenes]]
group = "dark"
shapes = ["circle"]
after = [{ kind = "low_light", level = 8 }, { kind = "gaussian_noise", level = 40 }]
"""


class TestCleanRule:
    def test_a_chained_group_is_never_clean(self, tmp_path, capsys):
        from reports.claims import checks
        from reports.loading import load_results
        from reports.tables import clean_rows

        path = tmp_path / "p.toml"
        path.write_text(SM_PROFILE)
        out = tmp_path / "out"
        assert main(["run", "--profile", str(path), "--out", str(out), "--workers", "1",
                     "--no-progress"]) == 0  # fmt: skip
        capsys.readouterr()
        table, _, _ = load_results(out)
        assert set(table["group"]) == {"plain", "dark"}  # both groups ran at level 0
        assert set(clean_rows(table, protocol="default")["group"]) == {"plain"}
        check = checks.csm_improves_on_sm(table, view="default")
        assert "on 0 of 1 clean scenes" in check.numbers, check.numbers
        plain = table[(table["group"] == "plain") & (table["protocol"] == "default")]
        f1 = plain.set_index("method")["tol_f1"]
        assert f"mean {f1['csm']:.3g} against {f1['sm']:.3g}" in check.numbers
        report = (out / "report" / "report.md").read_text()
        assert "CSM ahead by >= 0.05 on 0 of 1 clean scenes" in report


class TestChainText:
    def test_a_scene_degradation_is_a_parameter_of_the_scene(self):
        from reports.sections.context import chain_text

        metadata = {
            "degradations": {
                "rolling_shutter": {"unit": "pixels", "moves_geometry": True},
                "gaussian_noise": {"unit": "gray levels", "moves_geometry": False},
            }
        }
        group = {
            "before": [{"kind": "rolling_shutter", "level": 6.0}],
            "after": [{"kind": "gaussian_noise", "level": 5.0}],
        }
        assert chain_text(group, metadata) == (
            "every case is of the scene with rolling_shutter 6 (pixels), then goes through: "
            "after its own degradation, gaussian_noise 5 (gray levels)"
        )
        group["after"] = []
        assert chain_text(group, metadata) == (
            "every case is of the scene with rolling_shutter 6 (pixels)"
        )


class TestWearableExamples:
    def _report(self, tmp_path, capsys, text):
        path = tmp_path / "p.toml"
        path.write_text(text)
        out = tmp_path / "out"
        assert main(["run", "--profile", str(path), "--out", str(out), "--workers", "1",
                     "--no-progress"]) == 0  # fmt: skip
        capsys.readouterr()
        return (out / "report" / "report.md").read_text()

    def test_the_clean_examples_come_from_a_group_without_a_chain(self, tmp_path, capsys):
        header, street, dusk = WEARABLE.split("[[scenes]]")
        report = self._report(tmp_path, capsys, f"{header}[[scenes]]{dusk}\n[[scenes]]{street}")
        assert "Each obstacle of group `street`, clean (first evaluation seed)" in report
        assert "group `dusk`, clean" not in report

    def test_every_group_chained_is_captioned_with_its_chain(self, tmp_path, capsys):
        header, _, dusk = WEARABLE.split("[[scenes]]")
        report = self._report(tmp_path, capsys, f"{header}[[scenes]]{dusk}")
        assert (
            "Each obstacle of group `dusk`, its chain only: low_light 6 (EV below a 10,000 "
            "e- exposure) (first evaluation seed)" in report
        ), report
        assert ", clean (first evaluation seed)" not in report
