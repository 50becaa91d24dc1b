"""Ground-truth contour definitions: exact on hand-checked masks, related as documented,
recorded in the scene's params, and carried by a profile's scene group into the cases."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

import synthetic
from benchmarks.running.cases import build_cases, render_case
from benchmarks.running.profiles import load_profile
from synthetic.raster import contour_map

DEFINITIONS = ("inner4", "perim8", "outer", "band2")


def _mask(rows: str) -> np.ndarray:
    """A label map from a picture: '#' is region 1, '.' the ground."""
    return np.array([[c == "#" for c in row] for row in rows.split()], dtype=np.int32)


def _picture(array: np.ndarray) -> str:
    return " ".join("".join("#" if v else "." for v in row) for row in array)


class TestHandChecked:
    def test_square(self):
        labels = _mask("..... .###. .###. .###. .....")
        assert _picture(contour_map(labels, "inner4")) == "..... .###. .#.#. .###. ....."
        assert _picture(contour_map(labels, "perim8")) == "..... .###. .#.#. .###. ....."
        assert _picture(contour_map(labels, "outer")) == ".###. #...# #...# #...# .###."
        assert _picture(contour_map(labels, "band2")) == ".###. ##### ##.## ##### .###."

    def test_diagonal_line(self):
        labels = _mask("#.... .#... ..#.. ...#. ....#")
        # No pixel of a diagonal line has a 4-neighbour on the line: all are contour.
        for definition in ("inner4", "perim8"):
            assert _picture(contour_map(labels, definition)) == _picture(labels)
        assert _picture(contour_map(labels, "outer")) == ".#... #.#.. .#.#. ..#.# ...#."

    def test_single_pixel(self):
        labels = _mask("... .#. ...")
        assert _picture(contour_map(labels, "inner4")) == "... .#. ..."
        assert _picture(contour_map(labels, "perim8")) == "... .#. ..."
        assert _picture(contour_map(labels, "outer")) == ".#. #.# .#."
        assert _picture(contour_map(labels, "band2")) == ".#. ### .#."

    def test_a_diagonal_ground_neighbour_counts_for_perim8_only(self):
        labels = _mask(".### #### #### ####")
        # The image border is ground for both inner definitions, as for bwperim.
        assert _picture(contour_map(labels, "inner4")) == ".### #..# #..# ####"
        assert _picture(contour_map(labels, "perim8")) == ".### ##.# #..# ####"
        # Off the image is no region: only the one ground pixel is outer.
        assert _picture(contour_map(labels, "outer")) == "#... .... .... ...."

    def test_touching_the_border(self):
        labels = _mask("#### .... ....")
        assert _picture(contour_map(labels, "inner4")) == "#### .... ...."
        assert _picture(contour_map(labels, "perim8")) == "#### .... ...."
        assert _picture(contour_map(labels, "outer")) == ".... #### ...."

    def test_two_regions_mark_both_sides_of_their_edge(self):
        labels = np.array([[0, 0, 0, 0], [0, 1, 2, 0], [0, 0, 0, 0]], dtype=np.int32)
        # Against the ground: object side (inner), ground side (outer); between the two
        # regions both sides under every definition.
        assert contour_map(labels, "inner4")[1, 1:3].all()
        assert contour_map(labels, "outer")[1, 1:3].all()
        assert contour_map(labels, "outer").sum() == 2 + 6

    def test_unknown_definition(self):
        with pytest.raises(ValueError, match=r"Unknown contour 'perim4'\. Did you mean 'perim8'"):
            contour_map(_mask("#."), "perim4")


class TestAgainstMorphology:
    """Single-region maps against scipy's zero-padded erosion, MATLAB's general method."""

    @pytest.mark.parametrize("seed", range(5))
    def test_random_masks(self, seed):
        mask = np.random.default_rng(seed).random((23, 31)) < 0.6
        labels = mask.astype(np.int32)
        for definition, structure in (("inner4", None), ("perim8", np.ones((3, 3), bool))):
            eroded = ndimage.binary_erosion(mask, structure=structure, border_value=0)
            np.testing.assert_array_equal(contour_map(labels, definition), mask & ~eroded)
        grown = ndimage.binary_dilation(mask)  # 4-connected cross
        np.testing.assert_array_equal(contour_map(labels, "outer"), grown & ~mask)


class TestScenes:
    @pytest.mark.parametrize("shape", list(synthetic.SHAPES))
    def test_relations(self, shape):
        scenes = {
            d: synthetic.make_scene(shape, size=(48, 64), seed=2, contour=d) for d in DEFINITIONS
        }
        inner, perim, outer, band = (scenes[d].contour for d in DEFINITIONS)
        assert not (inner & ~perim).any()
        # Slanted edges and concave corners have pixels whose only ground neighbour is
        # diagonal; the staircase's stacked bands of equal width have neither.
        assert (perim & ~inner).any() == (shape != "staircase")
        np.testing.assert_array_equal(band, inner | outer)
        # Only the image, never the mask, depends on the definition.
        for scene in scenes.values():
            np.testing.assert_array_equal(scene.image, scenes["inner4"].image)
            np.testing.assert_array_equal(scene.mask, scenes["inner4"].mask)
        if shape in ("rectangle", "triangle", "circle"):  # one region: outer is the ground's
            assert not (outer & scenes["outer"].mask).any()
        else:  # internal edges: outer marks the region side too, as inner4 does
            inside = outer & scenes["outer"].mask
            assert inside.any() and not (inside & ~inner).any()

    @pytest.mark.parametrize("definition", DEFINITIONS)
    def test_round_trip(self, definition):
        scene = synthetic.make_scene("staircase", size=(40, 40), seed=4, contour=definition)
        assert scene.params["contour"] == definition
        again = synthetic.make_scene("staircase", size=scene.size, **scene.params)
        np.testing.assert_array_equal(again.contour, scene.contour)
        assert again.params == scene.params

    def test_default_is_inner4(self):
        scene = synthetic.make_scene("circle", size=(32, 32), seed=1)
        assert scene.params["contour"] == "inner4"
        labels = scene.mask.astype(np.int32)
        np.testing.assert_array_equal(scene.contour, contour_map(labels, "inner4"))

    @pytest.mark.parametrize(
        "value, message",
        [
            ("outr", r"Unknown contour 'outr'\. Did you mean 'outer'\?"),
            (8, r"Unknown contour 8\."),
            (None, r"Unknown contour None\."),
        ],
    )
    def test_bad_contour(self, value, message):
        with pytest.raises(ValueError, match=message):
            synthetic.make_scene("circle", contour=value)


PROFILE = """
name = "c"
size = [32, 32]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "sobel"

[[scenes]]
group = "plain"
shapes = ["circle"]

[[scenes]]
group = "outer"
shapes = ["circle"]
{extra}
"""


def _profile(tmp_path, extra='contour = "outer"'):
    path = tmp_path / "p.toml"
    path.write_text(PROFILE.format(extra=extra))
    return str(path)


class TestProfiles:
    def test_contour_enters_the_case_and_its_key(self, tmp_path):
        profile = load_profile(_profile(tmp_path))
        assert [g.contour for g in profile.scenes] == ["inner4", "outer"]
        plain, outer = build_cases(profile)
        # The default leaves a case's description, hence its cache key, as it was.
        assert "contour" not in plain.scene_params and "contour" not in str(plain.to_dict())
        assert outer.to_dict()["scene_params"] == {"contour": "outer"}
        scene, _ = render_case(outer)
        assert scene.params["contour"] == "outer" and not (scene.contour & scene.mask).any()
        assert render_case(plain)[0].params["contour"] == "inner4"

    def test_shipped_profiles_keep_the_default(self):
        for name in ("quick", "full"):
            assert {g.contour for g in load_profile(name).scenes} == {"inner4"}

    @pytest.mark.parametrize(
        "extra, message",
        [
            ('contour = "outr"', r"scenes\[1\]: Unknown contour 'outr'\. Did you mean 'outer'"),
            ("contour = 4", r"scenes\[1\]: Unknown contour 4"),
            ('params = { contour = "outer" }', r"scenes\[1\]: give .* as the 'contour' key"),
        ],
    )
    def test_bad_contour_key(self, tmp_path, extra, message):
        with pytest.raises(ValueError, match=message):
            load_profile(_profile(tmp_path, extra))
