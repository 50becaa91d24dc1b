"""Tests of ``synthetic``: exact ground truth, degradations and scene files."""

from __future__ import annotations

import dataclasses
import json
import math
import re

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.path import Path as MplPath
from scipy import ndimage

import synthetic
from synthetic import (
    DEGRADATIONS,
    SHAPES,
    apply_degradations,
    degrade,
    degrade_scene,
    make_scene,
    read_scene,
    scene_files,
)
from synthetic.raster import Polygon, label_map, region_contour

ALL_SHAPES = ["rectangle", "triangle", "circle", "staircase", "door"]
CROSS = ndimage.generate_binary_structure(2, 1)  # 4-connectivity


# --- an independent rasteriser and contour rule, from the geometry alone -------------


def _regions(geometry):
    """``(kind, data)`` per region in paint order."""
    if geometry["kind"] == "polygon":
        return [("polygon", geometry["vertices"])]
    if geometry["kind"] == "circle":
        return [("circle", (geometry["center"], geometry["radius"]))]
    assert geometry["kind"] == "polygons"
    return [("polygon", q) for q in geometry["polygons"]]


def _segment_distance(px, py, a, b):
    (ax, ay), (bx, by) = a, b
    dx, dy = bx - ax, by - ay
    t = np.clip(((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy), 0, 1)
    return np.hypot(px - ax - t * dx, py - ay - t * dy)


def independent_labels(geometry, size):
    """Labels by matplotlib's point-in-polygon test (or the circle's row spans), and a
    mask of the pixel centres within 1e-6 px of a boundary, where ties may go either way."""
    h, w = size
    rows, cols = np.mgrid[0:h, 0:w]
    points = np.column_stack([cols.ravel(), rows.ravel()]).astype(float)
    labels = np.zeros(h * w, dtype=int)
    near = np.zeros(h * w, dtype=bool)
    for index, (kind, data) in enumerate(_regions(geometry), start=1):
        if kind == "polygon":
            inside = MplPath(np.asarray(data)).contains_points(points, radius=0.0)
            for a, b in zip(data, [*data[1:], data[0]], strict=True):
                near |= _segment_distance(points[:, 0], points[:, 1], a, b) < 1e-6
        else:
            (cx, cy), r = data
            inside = np.zeros(h * w, dtype=bool)
            for y in range(h):  # the span of columns of each row, by hand
                half = r * r - (y - cy) ** 2
                if half >= 0:
                    lo, hi = cx - math.sqrt(half), cx + math.sqrt(half)
                    inside[y * w : (y + 1) * w] = (np.arange(w) >= lo) & (np.arange(w) <= hi)
            near |= np.abs(np.hypot(points[:, 0] - cx, points[:, 1] - cy) - r) < 1e-6
        labels[inside] = index
    return labels.reshape(size), near.reshape(size)


def independent_contour(labels):
    """Each region's pixels that its 4-connected erosion (outside = not in it) removes."""
    contour = np.zeros(labels.shape, dtype=bool)
    for k in np.unique(labels[labels > 0]):
        region = labels == k
        contour |= region & ~ndimage.binary_erosion(region, CROSS, border_value=0)
    return contour


def independent_image(scene, labels):
    intensities = scene.geometry.get("intensities")
    if intensities is None:
        intensities = [scene.params["foreground"]]
    lut = np.array([scene.params["background"], *intensities])
    return np.rint(lut[labels]).astype(np.uint8)


def assert_matches_geometry(scene):
    labels, near = independent_labels(scene.geometry, scene.size)
    # Ties within 1e-6 px of an edge are rare for drawn shapes: a few pixels at most.
    assert near.sum() <= 4
    far = ~near
    np.testing.assert_array_equal(scene.mask[far], (labels > 0)[far])
    if not near.any():
        np.testing.assert_array_equal(scene.contour, independent_contour(labels))
        if scene.params["antialias"] == 1:
            np.testing.assert_array_equal(scene.image, independent_image(scene, labels))


def test_independent_contour_rule_on_a_hand_case():
    # The oracle itself: a 2x3 block touching the right border.
    labels = np.zeros((4, 5), dtype=int)
    labels[1:3, 2:5] = 1
    expected = labels.astype(bool)  # a 2-row block is all contour
    np.testing.assert_array_equal(independent_contour(labels), expected)


# --- hand-made cases -----------------------------------------------------------------


class TestHandMade:
    def test_axis_aligned_square_boundary_counts_inside(self):
        # Corners (2, 2) and (5, 5) lie on pixel centres, which count as inside.
        s = make_scene("rectangle", size=(8, 8), cx=3.5, cy=3.5, width=3, height=3, rotation=0)
        expected = np.zeros((8, 8), dtype=bool)
        expected[2:6, 2:6] = True
        np.testing.assert_array_equal(s.mask, expected)
        ring = expected.copy()
        ring[3:5, 3:5] = False
        np.testing.assert_array_equal(s.contour, ring)
        assert s.image[2, 2] == 200 and s.image[0, 0] == 50 and s.image[6, 6] == 50
        assert s.geometry == {
            "kind": "polygon",
            "vertices": [(2.0, 2.0), (5.0, 2.0), (5.0, 5.0), (2.0, 5.0)],
        }

    def test_half_integer_edges(self):
        s = make_scene("rectangle", size=(8, 8), cx=3, cy=3, width=3, height=1, rotation=0)
        expected = np.zeros((8, 8), dtype=bool)
        expected[3, 2:5] = True  # x in [1.5, 4.5], y in [2.5, 3.5]
        np.testing.assert_array_equal(s.mask, expected)
        np.testing.assert_array_equal(s.contour, expected)

    def test_rotation_by_90_is_exact(self):
        a = make_scene("rectangle", size=(16, 16), cx=7, cy=8, width=6, height=3, rotation=90)
        b = make_scene("rectangle", size=(16, 16), cx=7, cy=8, width=3, height=6, rotation=0)
        np.testing.assert_array_equal(a.mask, b.mask)
        assert a.mask.sum() == 3 * 7  # x in [5.5, 8.5], y in [5, 11]

    def test_small_disk(self):
        s = make_scene("circle", size=(9, 9), cx=4, cy=4, radius=1)
        expected = np.zeros((9, 9), dtype=bool)
        expected[4, 3:6] = expected[3:6, 4] = True  # a plus: the 4 tips lie on the circle
        np.testing.assert_array_equal(s.mask, expected)
        ring = expected.copy()
        ring[4, 4] = False
        np.testing.assert_array_equal(s.contour, ring)

    def test_contour_on_image_border(self):
        # x in [-2, 4], y in [2, 6]: cut by the left border, whose pixels are contour.
        s = make_scene("rectangle", size=(8, 10), cx=1, cy=4, width=6, height=4, rotation=0)
        expected = np.zeros((8, 10), dtype=bool)
        expected[2:7, 0:5] = True
        np.testing.assert_array_equal(s.mask, expected)
        expected[3:6, 1:4] = False
        np.testing.assert_array_equal(s.contour, expected)

    @pytest.mark.parametrize("order", [1, -1])
    def test_polygon_either_winding(self, order):
        triangle = [(0.0, 0.0), (4.0, 0.0), (0.0, 4.0)][::order]
        labels = label_map([Polygon(tuple(triangle))], (6, 6))
        rows, cols = np.mgrid[0:6, 0:6]
        np.testing.assert_array_equal(labels == 1, rows + cols <= 4)
        assert (labels == 1).sum() == 15

    def test_later_region_wins_shared_boundary(self):
        first = Polygon(((0.0, 0.0), (3.0, 0.0), (3.0, 3.0), (0.0, 3.0)))
        second = Polygon(((3.0, 0.0), (5.0, 0.0), (5.0, 3.0), (3.0, 3.0)))
        labels = label_map([first, second], (4, 6))
        assert (labels[0:4, 3] == 2).all() and (labels[0:4, 2] == 1).all()

    def test_region_contour_two_regions(self):
        labels = np.array([[0, 0, 0, 0], [0, 1, 1, 2], [0, 1, 1, 2], [0, 0, 0, 0]])
        expected = labels > 0  # every labelled pixel touches the ground or the other region
        np.testing.assert_array_equal(region_contour(labels), expected)
        labels = np.zeros((5, 5), dtype=int)
        labels[1:4, 1:4] = 1
        assert region_contour(labels).sum() == 8  # the centre is interior

    def test_staircase_bands(self):
        # x in [0.5, 6.5] (cols 1..6), y in [0.5, 8.5]: four 2-row bands, from the floor
        # up riser (rows 7-8), tread (5-6), riser (3-4), tread (1-2).
        s = make_scene("staircase", size=(10, 8), cx=3.5, cy=4.5, width=6, height=8, steps=2)
        column = s.image[:, 3].tolist()
        assert column == [50, 200, 200, 120, 120, 200, 200, 120, 120, 50]
        assert (s.image[1:9, 1:7] == s.image[1:9, 3:4]).all()
        expected = np.zeros((10, 8), dtype=bool)
        expected[1:9, 1:7] = True
        np.testing.assert_array_equal(s.mask, expected)
        np.testing.assert_array_equal(s.contour, expected)  # every band is 2 rows thick
        assert len(s.geometry["polygons"]) == 4
        assert s.geometry["intensities"] == [120.0, 200.0, 120.0, 200.0]

    def test_door_frame_and_leaf(self):
        # Frame: x in [1.5, 7.5], y in [1.5, 9.5]; leaf: x in [2.5, 6.5], y in [2.5, 9.5].
        s = make_scene("door", size=(12, 10), cx=4.5, cy=5.5, width=6, height=8, frame_width=1)
        frame = np.zeros((12, 10), dtype=bool)
        frame[2, 2:8] = frame[3:10, 2] = frame[3:10, 7] = True
        leaf = np.zeros((12, 10), dtype=bool)
        leaf[3:10, 3:7] = True
        np.testing.assert_array_equal(s.image == 120, frame)
        np.testing.assert_array_equal(s.image == 200, leaf)
        np.testing.assert_array_equal(s.mask, frame | leaf)
        interior = np.zeros((12, 10), dtype=bool)
        interior[4:9, 4:6] = True  # leaf pixels whose 4 neighbours are all leaf
        np.testing.assert_array_equal(s.contour, (frame | leaf) & ~interior)


# --- ground truth against the independent computation ----------------------------------


class TestGroundTruth:
    @pytest.mark.parametrize("shape", ALL_SHAPES)
    @pytest.mark.parametrize("seed", [0, 1, 7, 123])
    def test_against_independent_raster(self, shape, seed):
        s = make_scene(shape, size=(64, 80), seed=seed)
        assert s.mask.any()
        assert_matches_geometry(s)

    @pytest.mark.parametrize("angle", [0, 7.5, 15, 22.5, 30, 37.5, 45])
    def test_rotated_rectangles(self, angle):
        assert_matches_geometry(make_scene("rectangle", size=(96, 96), seed=4, rotation=angle))

    @pytest.mark.parametrize("tilt", [0.2, 0.5])
    def test_tilted_staircase(self, tilt):
        assert_matches_geometry(make_scene("staircase", size=(96, 96), seed=2, tilt=tilt))

    @pytest.mark.parametrize("rotation", [10, 30])
    def test_rotated_door(self, rotation):
        s = make_scene("door", size=(96, 96), seed=3, rotation=rotation)
        assert_matches_geometry(s)
        assert not (s.mask[0].any() or s.mask[-1].any() or s.mask[:, 0].any())

    @settings(max_examples=60, deadline=None)
    @given(
        shape=st.sampled_from(ALL_SHAPES),
        h=st.integers(8, 48),
        w=st.integers(8, 48),
        seed=st.integers(0, 2**32 - 1),
    )
    def test_property_drawn_scenes(self, shape, h, w, seed):
        s = make_scene(shape, size=(h, w), seed=seed)
        assert s.image.shape == s.mask.shape == s.contour.shape == (h, w)
        assert s.image.dtype == np.uint8 and s.mask.dtype == bool and s.contour.dtype == bool
        assert s.mask.any()
        # Drawn shapes fit with a one-pixel margin.
        border = np.ones((h, w), dtype=bool)
        border[1:-1, 1:-1] = False
        assert not (s.mask & border).any()
        assert not (s.contour & ~s.mask).any()
        assert_matches_geometry(s)
        again = make_scene(shape, size=(h, w), **s.params)
        np.testing.assert_array_equal(again.image, s.image)
        np.testing.assert_array_equal(again.contour, s.contour)


# --- the Scene and its params --------------------------------------------------------


class TestScene:
    @pytest.mark.parametrize("shape", ALL_SHAPES)
    def test_deterministic_per_seed(self, shape):
        a, b = make_scene(shape, size=(48, 48), seed=9), make_scene(shape, size=(48, 48), seed=9)
        np.testing.assert_array_equal(a.image, b.image)
        np.testing.assert_array_equal(a.mask, b.mask)
        assert a.params == b.params and a.geometry == b.geometry

    @pytest.mark.parametrize("shape", ALL_SHAPES)
    def test_seeds_differ(self, shape):
        a, b = make_scene(shape, size=(64, 64), seed=1), make_scene(shape, size=(64, 64), seed=2)
        assert a.params != b.params
        assert not np.array_equal(a.image, b.image)

    @pytest.mark.parametrize("shape", ALL_SHAPES)
    def test_params_round_trip(self, shape):
        s = make_scene(shape, size=(40, 56), seed=5, antialias=2)
        params = json.loads(json.dumps(s.params))
        assert params == s.params
        assert set(params) == set(SHAPES[shape].params) | {"seed", "antialias", "contour"}
        again = make_scene(shape, size=s.size, **params)
        np.testing.assert_array_equal(again.image, s.image)
        np.testing.assert_array_equal(again.mask, s.mask)
        assert again.params == s.params and again.geometry == s.geometry

    def test_giving_one_param_keeps_the_drawn_others(self):
        base = make_scene("rectangle", seed=5).params
        for angle in (0, 20, 45):
            p = make_scene("rectangle", seed=5, rotation=angle).params
            assert p["rotation"] == angle
            assert {k: v for k, v in p.items() if k != "rotation"} == {
                k: v for k, v in base.items() if k != "rotation"
            }

    def test_orientation_sweep_keeps_the_area(self):
        areas = [make_scene("rectangle", seed=3, rotation=a).mask.sum() for a in range(0, 46, 5)]
        p = make_scene("rectangle", seed=3).params
        assert np.allclose(areas, p["width"] * p["height"], rtol=0.05)

    def test_defaults_documented(self):
        s = make_scene("circle")
        assert s.size == (256, 256)
        assert s.params["foreground"] == 200 and s.params["background"] == 50
        assert s.params["seed"] == 0 and s.params["antialias"] == 1
        assert set(np.unique(s.image)) == {50, 200}
        door = make_scene("door")
        assert door.params["rotation"] == 0 and door.params["frame_width"] >= 1

    def test_contrast_params(self):
        s = make_scene("triangle", size=(32, 32), foreground=10, background=240)
        assert set(np.unique(s.image)) == {10, 240}
        assert (s.image[s.mask] == 10).all()

    def test_frozen_and_read_only(self):
        s = make_scene("circle", size=(16, 16))
        with pytest.raises(dataclasses.FrozenInstanceError):
            s.image = None
        with pytest.raises(ValueError, match="read-only"):
            s.image[0, 0] = 1

    def test_staircase_tilt_narrows_the_top(self):
        s = make_scene("staircase", size=(64, 64), seed=1, tilt=0.5, steps=4)
        rows = np.flatnonzero(s.mask.any(axis=1))
        top, bottom = s.mask[rows[0]].sum(), s.mask[rows[-1]].sum()
        assert top < 0.6 * bottom
        flat = make_scene("staircase", size=(64, 64), seed=1, steps=4)
        widths = flat.mask[flat.mask.any(axis=1)].sum(axis=1)
        assert len(set(widths.tolist())) == 1

    @pytest.mark.parametrize("tilt", [0.0, 0.3])
    def test_staircase_bands_share_exact_edges(self, tilt):
        # Band edges at or within an ulp of integer rows (55.4 - 2 * 7.2 = 41): a gap of
        # one ulp between neighbouring bands would drop a whole row of pixels.
        s = make_scene(
            "staircase",
            size=(64, 64),
            cx=31.5,
            cy=30.2,
            width=40,
            height=50.4,
            steps=7,
            riser_fraction=0.5,
            tilt=tilt,
        )
        q = s.geometry["polygons"]
        for lower, upper in zip(q[:-1], q[1:], strict=True):
            assert lower[0] == upper[3] and lower[1] == upper[2]
        rows = np.flatnonzero(s.mask.any(axis=1))
        assert (np.diff(rows) == 1).all()  # no empty row inside the flight
        np.testing.assert_array_equal(ndimage.binary_fill_holes(s.mask), s.mask)
        for r in rows:  # each row is one band: one gray level across it
            assert len(np.unique(s.image[r][s.mask[r]])) == 1

    def test_door_leaf_stands_on_the_frame_bottom(self):
        s = make_scene("door", size=(64, 64), seed=4, rotation=0)
        frame, leaf = s.geometry["polygons"]
        assert leaf[2][1] == frame[2][1] and leaf[3][1] == frame[3][1]

    @pytest.mark.parametrize("steps", [1, 3, 6])
    def test_staircase_step_count(self, steps):
        s = make_scene("staircase", size=(96, 64), seed=0, steps=steps, tread=220, riser=90)
        column = s.image[s.mask.any(axis=1), 32]
        changes = np.count_nonzero(np.diff(column.astype(int)))
        assert changes == 2 * steps - 1
        assert column[-1] == 90 and column[0] == 220  # a riser at the floor, a tread on top

    def test_pillar_has_one_region(self):
        s = make_scene("door", size=(64, 64), seed=2, frame_width=0)
        assert len(s.geometry["polygons"]) == 1
        assert set(np.unique(s.image)) == {50, 200}
        rows, cols = np.flatnonzero(s.mask.any(1)), np.flatnonzero(s.mask.any(0))
        assert s.mask[rows[0] : rows[-1] + 1, cols[0] : cols[-1] + 1].all()  # axis-aligned


class TestAntialias:
    @pytest.mark.parametrize("shape", ALL_SHAPES)
    @pytest.mark.parametrize("k", [2, 3, 4])
    def test_mask_and_contour_unchanged(self, shape, k):
        plain = make_scene(shape, size=(48, 48), seed=6)
        smooth = make_scene(shape, size=(48, 48), seed=6, antialias=k)
        np.testing.assert_array_equal(plain.mask, smooth.mask)
        np.testing.assert_array_equal(plain.contour, smooth.contour)
        assert plain.geometry == smooth.geometry
        assert smooth.params["antialias"] == k

    def test_only_edge_pixels_change(self):
        plain = make_scene("circle", size=(48, 48), seed=6)
        smooth = make_scene("circle", size=(48, 48), seed=6, antialias=4)
        changed = plain.image != smooth.image
        assert changed.any()
        near_edge = ndimage.binary_dilation(plain.contour, np.ones((3, 3)))
        assert not (changed & ~near_edge).any()
        values = smooth.image[changed]
        assert ((values > 50) & (values < 200)).any()
        assert values.min() >= 50 and values.max() <= 200


class TestSceneErrors:
    def test_unknown_shape(self):
        with pytest.raises(ValueError) as err:
            make_scene("cirle")
        assert str(err.value) == (
            "Unknown shape 'cirle'. Did you mean 'circle'? "
            "Available: bollard, circle, curb, door, pillar, pole, rectangle, staircase, "
            "stairs_down, stairs_up, triangle, wall_door"
        )

    def test_unknown_param(self):
        with pytest.raises(
            ValueError,
            match=r"Unknown parameter 'rotaton' for shape "
            r"'rectangle'\. Did you mean 'rotation'\?",
        ):
            make_scene("rectangle", rotaton=3)
        with pytest.raises(ValueError, match="Unknown parameter 'radius' for shape 'rectangle'"):
            make_scene("rectangle", radius=3)

    @pytest.mark.parametrize(
        ("shape", "params", "match"),
        [
            ("rectangle", {"width": -1}, r"Invalid width for shape 'rectangle'.*Got: -1"),
            ("rectangle", {"width": 0}, r"Invalid width.*> 0.*Got: 0"),
            ("circle", {"radius": float("nan")}, r"Invalid radius.*Got: nan"),
            ("circle", {"cx": "a"}, r"Invalid cx.*Got: 'a'"),
            ("circle", {"cx": True}, r"Invalid cx.*Got: True"),
            ("triangle", {"foreground": 300}, r"Invalid foreground.*<= 255.*Got: 300"),
            ("triangle", {"foreground": 50}, r"foreground and background must differ"),
            ("staircase", {"steps": 2.5}, r"Invalid steps.*integer.*Got: 2.5"),
            ("staircase", {"steps": 0}, r"Invalid steps.*>= 1.*Got: 0"),
            ("staircase", {"tilt": 1}, r"Invalid tilt.*< 1.*Got: 1"),
            ("staircase", {"riser_fraction": 0}, r"Invalid riser_fraction.*Got: 0"),
            ("staircase", {"tread": 120}, r"tread and riser must differ"),
            ("door", {"frame_width": 30, "width": 40}, r"Invalid frame_width.*Got: 30"),
            ("door", {"frame_width": -1}, r"Invalid frame_width.*>= 0.*Got: -1"),
            ("door", {"frame": 200}, r"door and frame must differ"),
        ],
    )
    def test_bad_param_values(self, shape, params, match):
        with pytest.raises(ValueError, match=match):
            make_scene(shape, size=(64, 64), **params)

    @pytest.mark.parametrize(
        "size", [(7, 64), (64, 1), (8.0, 8), "256", (8,), (8, 8, 8), (True, 8)]
    )
    def test_bad_size(self, size):
        with pytest.raises(
            ValueError,
            match=r"Invalid size\. Should be \(height, width\), "
            r"integers >= 8\. Got: ",
        ):
            make_scene("circle", size=size)

    @pytest.mark.parametrize("seed", [-1, 1.5, "0", None])
    def test_bad_seed(self, seed):
        with pytest.raises(ValueError, match=r"Invalid seed\. Should be an integer >= 0\. Got: "):
            make_scene("circle", seed=seed)

    @pytest.mark.parametrize("antialias", [0, 2.0, True])
    def test_bad_antialias(self, antialias):
        with pytest.raises(ValueError, match=r"Invalid antialias.*Got: "):
            make_scene("circle", antialias=antialias)

    @pytest.mark.parametrize("shape", ALL_SHAPES)
    @pytest.mark.parametrize(("name", "value"), [("cx", 1000), ("cx", -0.5), ("cy", 64)])
    def test_centre_outside_the_image(self, shape, name, value):
        # cx=1000 used to give an empty scene, where a blank detector scored F1 = 1.0.
        high = 79 if name == "cx" else 63
        with pytest.raises(ValueError) as err:
            make_scene(shape, size=(64, 80), **{name: value})
        assert str(err.value) == (
            f"Invalid {name} for shape {shape!r}. Should be a finite number >= 0 and "
            f"<= {high} (the shape's centre lies in the image). Got: {value}"
        )

    @pytest.mark.parametrize(
        ("shape", "params", "got"),
        [
            ("circle", {"radius": 0.1, "cx": 10.5, "cy": 10.5}, "radius=0.1, cx=10.5, cy=10.5"),
            ("triangle", {"radius": 0.3, "cx": 10.5, "cy": 10.5}, "radius=0.3, rotation="),
            ("rectangle", {"width": 0.5, "height": 0.5, "cx": 3.5, "cy": 3.5}, "width=0.5"),
            ("staircase", {"width": 0.5, "cx": 3.5}, "width=0.5, height="),
            ("door", {"width": 0.5, "height": 0.5, "frame_width": 0, "cx": 3.5}, "rotation=0.0, h"),
        ],
    )
    def test_shape_between_pixel_centres(self, shape, params, got):
        with pytest.raises(ValueError) as err:
            make_scene(shape, size=(32, 32), **params)
        message = str(err.value)
        assert message.startswith(
            f"Invalid geometry for shape {shape!r}: it covers no pixel centre of the 32x32 "
            f"image, so the scene would have no contour. Got: {got}"
        )
        assert "foreground" not in message and "background" not in message

    @pytest.mark.parametrize(
        ("shape", "params"),
        [
            ("circle", {"radius": 1000}),
            ("rectangle", {"width": 5000, "height": 40, "rotation": 90}),
            ("triangle", {"radius": 10**6}),
            ("staircase", {"width": 100, "height": 100, "steps": 1, "riser_fraction": 0.999}),
            ("door", {"width": 10**6, "height": 10**6, "frame_width": 4}),
        ],
    )
    def test_shape_over_the_whole_image(self, shape, params):
        # Its contour would be the image border, where the image shows no step.
        with pytest.raises(ValueError, match=r"covers the whole 32x40 image, so the scene "):
            make_scene(shape, size=(32, 40), **params)

    def test_two_regions_over_the_whole_image_still_show_an_edge(self):
        s = make_scene("door", size=(32, 40), width=1000, height=1000, frame_width=490)
        assert s.mask.all() and len(np.unique(s.image)) == 2 and not s.contour.all()

    @pytest.mark.parametrize(
        ("shape", "name"), [("circle", "radius"), ("rectangle", "width"), ("door", "frame_width")]
    )
    def test_sizes_beyond_any_image(self, shape, name):
        # 1e300 overflowed the squares of the rasteriser (OverflowError, RuntimeWarnings).
        with pytest.raises(ValueError) as err:
            make_scene(shape, **{name: 1e300})
        low = ">= 0" if name == "frame_width" else "> 0"
        assert str(err.value) == (
            f"Invalid {name} for shape {shape!r}. Should be a finite number {low} and "
            "<= 1000000. Got: 1e+300"
        )

    @pytest.mark.parametrize(("height", "steps", "high"), [(300, 10**9, 256), (40.5, 41, 40)])
    def test_too_many_steps(self, height, steps, high):
        # 10**9 steps used to run for hours: each step paints two regions.
        with pytest.raises(ValueError) as err:
            make_scene("staircase", size=(40, 40), height=height, steps=steps)
        assert str(err.value) == (
            f"Invalid steps for shape 'staircase'. Should be an integer >= 1 and <= {high} "
            f"(at most 256, and one per pixel of height). Got: {steps}"
        )
        assert make_scene("staircase", size=(40, 40), height=height, steps=high).contour.any()


_GEOMETRY = {
    "cx": st.floats(-20, 60),
    "cy": st.floats(-20, 60),
    "width": st.floats(1e-3, 200),
    "height": st.floats(1e-3, 200),
    "radius": st.floats(1e-3, 100),
    "rotation": st.floats(-360, 360),
    "frame_width": st.floats(0, 5),
    "steps": st.integers(1, 12),
}


@settings(max_examples=150, deadline=None)
@given(data=st.data(), shape=st.sampled_from(ALL_SHAPES), h=st.integers(8, 40))
def test_no_scene_has_an_empty_or_invisible_contour(data, shape, h):
    """Any geometry gives a scene with a contour on a visible step, or a ValueError.

    An empty contour scores a detector that finds nothing as perfect (F1 = 1.0, both
    maps empty): that must never happen on a generated scene.
    """
    from benchmarks.metrics import boundary_scores, pixel_scores

    names = sorted(set(SHAPES[shape].params) & set(_GEOMETRY))
    given_names = data.draw(st.lists(st.sampled_from(names), unique=True))
    params = {name: data.draw(_GEOMETRY[name], label=name) for name in given_names}
    try:
        s = make_scene(shape, size=(h, 40), **params)
    except ValueError as exc:
        assert str(exc).startswith("Invalid "), exc
        return
    padded = np.pad(s.image.astype(int), 1, mode="edge")
    centre = padded[1:-1, 1:-1]
    step = np.zeros(s.size, bool)
    for shifted in (padded[:-2, 1:-1], padded[2:, 1:-1], padded[1:-1, :-2], padded[1:-1, 2:]):
        step |= shifted != centre
    assert (s.contour & step).any()
    blank = np.zeros(s.size, bool)
    assert pixel_scores(blank, s.contour)["f1"] == 0.0
    assert boundary_scores(blank, s.contour, max_dist=1.0)["f1"] == 0.0


# --- degradations ----------------------------------------------------------------------


def _flat(value=128, size=(128, 128)):
    return np.full(size, value, dtype=np.uint8)


class TestDegradations:
    def test_registry(self):
        assert set(DEGRADATIONS) == {
            "gaussian_noise",
            "salt_pepper",
            "blur",
            "illumination",
            "jpeg",
            "motion_blur_vertical",
            "motion_blur_horizontal",
            "motion_blur",
            "defocus",
            "low_light",
            "over_exposure",
            "vignetting",
        }
        for name, spec in DEGRADATIONS.items():
            assert spec.name == name and spec.unit and spec.description
            assert spec.levels[0] == 0 and list(spec.levels) == sorted(set(spec.levels))
            for key, option in spec.options.items():
                assert option.name == key and option.unit and option.description
                assert option.minimum <= option.default < option.maximum
        with pytest.raises(TypeError):
            DEGRADATIONS["x"] = None
        assert set(DEGRADATIONS["motion_blur"].options) == {"angle"}
        assert all(not DEGRADATIONS[k].options for k in DEGRADATIONS if k != "motion_blur")
        with pytest.raises(TypeError):
            DEGRADATIONS["motion_blur"].options["x"] = None  # read-only
        with pytest.raises(dataclasses.FrozenInstanceError):
            DEGRADATIONS["motion_blur"].options["angle"].default = 5
        # A spec is hashable (frozen, its options a tuple), as it was before it had options.
        assert len({DEGRADATIONS[k] for k in DEGRADATIONS}) == len(DEGRADATIONS)
        assert hash(DEGRADATIONS["blur"]) == hash(DEGRADATIONS["blur"])

    def test_existing_positional_construction_has_no_options(self):
        spec = synthetic.Degradation("k", "u", (0, 1), "d", 1.0, False, lambda im, lv, rng: im)
        assert dict(spec.options) == {}
        with pytest.raises(TypeError):
            spec.options["angle"] = None

    @pytest.mark.parametrize("kind", sorted(DEGRADATIONS))
    def test_level_zero_is_an_unchanged_copy(self, kind):
        image = make_scene("triangle", size=(32, 32)).image
        out = degrade(image, kind, 0, seed=3)
        np.testing.assert_array_equal(out, image)
        assert out is not image and out.flags.writeable

    @pytest.mark.parametrize("kind", sorted(DEGRADATIONS))
    def test_every_default_level_runs(self, kind):
        image = make_scene("circle", size=(32, 32)).image
        for level in DEGRADATIONS[kind].levels:
            out = degrade(image, kind, level, seed=1)
            assert out.shape == image.shape and out.dtype == np.uint8

    @pytest.mark.parametrize("sigma", [5, 10, 20])
    def test_gaussian_noise_std(self, sigma):
        out = degrade(_flat(), "gaussian_noise", sigma, seed=0).astype(float)
        assert abs(out.std() - sigma) < 0.05 * sigma
        assert abs(out.mean() - 128) < 0.5

    def test_gaussian_noise_clips(self):
        out = degrade(_flat(250), "gaussian_noise", 30, seed=0)
        assert out.max() == 255 and (out == 255).mean() > 0.3

    def test_salt_pepper_density(self):
        out = degrade(_flat(), "salt_pepper", 0.1, seed=0)
        hit = out != 128
        assert abs(hit.mean() - 0.1) < 0.01
        assert set(np.unique(out[hit])) == {0, 255}
        assert abs((out == 255).sum() / hit.sum() - 0.5) < 0.05
        full = degrade(_flat(), "salt_pepper", 1, seed=0)
        assert set(np.unique(full)) == {0, 255}

    def test_blur_matches_a_gaussian_filter(self):
        image = make_scene("rectangle", size=(64, 64), seed=2).image
        out = degrade(image, "blur", 2.0)
        reference = ndimage.gaussian_filter(image.astype(float), 2.0, mode="mirror")
        assert np.abs(out.astype(float) - reference).max() <= 1.0
        np.testing.assert_array_equal(degrade(_flat(), "blur", 3.0), _flat())

    def test_blur_smooths_a_step(self):
        step = np.zeros((16, 16), dtype=np.uint8)
        step[:, 8:] = 200
        row = degrade(step, "blur", 1.5)[8].astype(int)
        assert (np.diff(row) >= 0).all() and 0 < row[7] < 100 < row[8] < 200

    def test_illumination_ramp(self):
        out = degrade(_flat(size=(65, 65)), "illumination", 100).astype(int)
        assert out[0, 0] == 78 and out[-1, -1] == 178 and out[32, 32] == 128
        assert out[0, -1] == out[-1, 0] == 128  # constant along the anti-diagonal
        assert abs(out.mean() - 128) < 0.5
        wide = degrade(_flat(size=(8, 8)), "illumination", 400)
        assert wide[0, 0] == 0 and wide[-1, -1] == 255  # clipped

    def test_jpeg(self):
        image = make_scene("circle", size=(64, 64), seed=1).image
        mild = degrade(image, "jpeg", 10).astype(float)
        harsh = degrade(image, "jpeg", 95).astype(float)
        err_mild, err_harsh = (np.abs(x - image).mean() for x in (mild, harsh))
        assert 0 < err_mild < err_harsh
        ok, buffer = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, 30])
        np.testing.assert_array_equal(
            degrade(image, "jpeg", 70), cv2.imdecode(buffer, cv2.IMREAD_GRAYSCALE)
        )

    def test_seeding(self):
        image = _flat(size=(32, 32))
        a = degrade(image, "gaussian_noise", 10, seed=4)
        np.testing.assert_array_equal(a, degrade(image, "gaussian_noise", 10, seed=4))
        assert not np.array_equal(a, degrade(image, "gaussian_noise", 10, seed=5))
        np.testing.assert_array_equal(degrade(image, "blur", 1, seed=1), degrade(image, "blur", 1))

    def test_input_not_modified(self):
        image = _flat(size=(16, 16))
        degrade(image, "salt_pepper", 0.5, seed=0)
        assert (image == 128).all()

    @pytest.mark.parametrize(
        ("kind", "level", "match"),
        [
            (
                "gaussian_noise",
                -1,
                r"Invalid level for gaussian_noise\. Should be a finite "
                r"number >= 0 and <= 255\.0 \(gray levels \(sigma\)\)\. Got: -1",
            ),
            ("blur", float("inf"), r"Invalid level for blur.*Got: inf"),
            ("salt_pepper", 1.5, r"Invalid level for salt_pepper.*<= 1.0.*Got: 1.5"),
            (
                "jpeg",
                100,
                r"Invalid level for jpeg\. Should be an integer >= 0 and <= 99.*"
                r"Got: 100",
            ),
            ("jpeg", 2.5, r"Invalid level for jpeg.*Got: 2.5"),
            ("illumination", True, r"Invalid level for illumination.*Got: True"),
            ("illumination", "10", r"Invalid level for illumination.*Got: '10'"),
        ],
    )
    def test_bad_levels(self, kind, level, match):
        with pytest.raises(ValueError, match=match):
            degrade(_flat(), kind, level)

    def test_unknown_kind(self):
        with pytest.raises(
            ValueError,
            match=r"Unknown degradation 'noise'\. Did you mean 'gaussian_noise'\? Available: blur, "
            r"defocus, gaussian_noise, illumination, jpeg, low_light, ",
        ):
            degrade(_flat(), "noise", 1)
        with pytest.raises(ValueError, match=r"Did you mean 'blur', 'motion_blur'\?"):
            degrade(_flat(), "blurr", 1)

    @pytest.mark.parametrize(
        "image",
        [np.zeros((4, 4)), np.zeros((4, 4, 3), np.uint8), np.zeros(4, np.uint8), [[1, 2]]],
    )
    def test_bad_images(self, image):
        with pytest.raises(
            ValueError, match=r"Invalid image\. Should be a 2-D uint8 array\. Got: "
        ):
            degrade(image, "blur", 1)

    @pytest.mark.parametrize("kind", sorted(DEGRADATIONS))
    def test_empty_image_gives_empty_image(self, kind):
        empty = np.zeros((0, 5), dtype=np.uint8)
        out = degrade(empty, kind, DEGRADATIONS[kind].levels[-1])
        assert out.shape == (0, 5) and out.dtype == np.uint8

    @pytest.mark.parametrize("seed", [-1, 0.5, "1"])
    def test_bad_seed(self, seed):
        with pytest.raises(ValueError, match=r"Invalid seed.*Got: "):
            degrade(_flat(), "gaussian_noise", 1, seed=seed)
        with pytest.raises(ValueError, match=r"Invalid seed.*Got: "):
            apply_degradations(_flat(), [("gaussian_noise", 1)], seed=seed)


class TestComposition:
    def test_each_step_has_its_own_child_stream(self):
        image = make_scene("circle", size=(32, 32)).image
        steps = [("gaussian_noise", 10), ("salt_pepper", 0.05)]
        children = np.random.SeedSequence(7).spawn(2)
        by_hand = degrade(degrade(image, *steps[0], seed=children[0]), *steps[1], seed=children[1])
        np.testing.assert_array_equal(apply_degradations(image, steps, seed=7), by_hand)
        # Adding a step leaves the earlier ones untouched.
        first = apply_degradations(image, steps[:1], seed=7)
        np.testing.assert_array_equal(first, degrade(image, *steps[0], seed=children[0]))

    def test_order_matters_and_seeds_matter(self):
        image = make_scene("rectangle", size=(32, 32)).image
        a = apply_degradations(image, [("blur", 1), ("gaussian_noise", 10)], seed=1)
        b = apply_degradations(image, [("gaussian_noise", 10), ("blur", 1)], seed=1)
        c = apply_degradations(image, [("blur", 1), ("gaussian_noise", 10)], seed=2)
        assert not np.array_equal(a, b) and not np.array_equal(a, c)

    def test_empty_and_zero_steps(self):
        image = make_scene("circle", size=(16, 16)).image
        np.testing.assert_array_equal(apply_degradations(image, []), image)
        np.testing.assert_array_equal(apply_degradations(image, [("jpeg", 0), ("blur", 0)]), image)

    @pytest.mark.parametrize(
        ("steps", "match"),
        [
            ("blur", r"Invalid steps"),
            ([("blur",)], r"Invalid step\. Should be a \(kind, level\) pair or .*Got: \('blur',\)"),
            ([("blur", 1), ("fog", 1)], r"Unknown degradation 'fog'"),
            ([("blur", -2)], r"Invalid level for blur.*Got: -2"),
        ],
    )
    def test_bad_steps(self, steps, match):
        with pytest.raises(ValueError, match=match):
            apply_degradations(_flat(), steps)


class TestOptions:
    """Named options of a degradation (``Degradation.options``, ``check_options``)."""

    def test_defaults_filled_in_as_floats(self):
        assert synthetic.check_options("motion_blur", {}) == {"angle": 0.0}
        checked = synthetic.check_options("motion_blur", {"angle": 30})
        assert checked == {"angle": 30.0} and type(checked["angle"]) is float
        assert synthetic.check_options("blur", {}) == {}
        zero = synthetic.check_options("motion_blur", {"angle": -0.0})["angle"]
        assert math.copysign(1, zero) == 1 and type(zero) is float  # -0.0 is the angle 0
        assert str(synthetic.check_options("motion_blur", {"angle": np.float32(-0.0)})) == str(
            {"angle": 0.0}
        )
        spec = DEGRADATIONS["motion_blur"].options["angle"]
        assert (spec.unit, spec.default, spec.minimum, spec.maximum) == ("degrees", 0, 0, 180)
        assert spec.maximum_exclusive and spec.range_text == "[0, 180)"
        assert spec.admits(179.9) and not spec.admits(180) and not spec.admits(True)

    def test_an_inclusive_maximum_admits_itself(self):
        spec = synthetic.DegradationOption("x", "u", 0.5, 0.0, 1.0, False, "d")
        assert spec.admits(1.0) and not spec.admits(1.01) and not spec.admits(-0.1)
        assert spec.range_text == "[0, 1]"

    def test_degrade_takes_the_options(self):
        image = make_scene("triangle", size=(32, 32), seed=1).image
        a = degrade(image, "motion_blur", 9, angle=30)
        assert a.shape == image.shape and a.dtype == np.uint8
        assert not np.array_equal(a, degrade(image, "motion_blur", 9, angle=60))
        np.testing.assert_array_equal(a, degrade(image, "motion_blur", 9, angle=np.float32(30)))

    def test_level_zero_with_an_option_is_an_unchanged_copy(self):
        image = make_scene("circle", size=(16, 16)).image
        out = degrade(image, "motion_blur", 0, angle=45)
        np.testing.assert_array_equal(out, image)
        assert out is not image

    @pytest.mark.parametrize(
        ("kind", "options", "message"),
        [
            (
                "motion_blur",
                {"anlge": 30},
                "Unknown option 'anlge' of degradation 'motion_blur'. Did you mean 'angle'? "
                "Available: angle",
            ),
            (
                "motion_blur",
                {"length": 3},
                "Unknown option 'length' of degradation 'motion_blur'. Available: angle",
            ),
            (
                "blur",
                {"angle": 30},
                "Invalid option 'angle' of degradation 'blur'. It takes no options. Got: angle=30",
            ),
        ]
        + [
            (
                "motion_blur",
                {"angle": value},
                "Invalid option 'angle' of degradation 'motion_blur'. Should be a finite "
                f"number in [0, 180) (degrees). Got: {value!r}",
            )
            for value in (180, -1, 360.5, float("nan"), float("inf"), True, "30", None)
        ],
    )
    def test_bad_options(self, kind, options, message):
        with pytest.raises(ValueError) as err:
            synthetic.check_options(kind, options)
        assert str(err.value) == message
        # degrade checks them the same way, at level 0 too, before any work.
        for level in (0, 3):
            with pytest.raises(ValueError) as err:
                degrade(_flat(size=(8, 8)), kind, level, **options)
            assert str(err.value) == message

    def test_not_a_mapping_or_not_a_kind(self):
        with pytest.raises(ValueError, match=r"Invalid options of degradation 'motion_blur'\. "
                           r"Should be a mapping .*Got: \[\('angle', 3\)\]"):  # fmt: skip
            synthetic.check_options("motion_blur", [("angle", 3)])
        with pytest.raises(ValueError, match=r"Unknown degradation 'fog'"):
            synthetic.check_options("fog", {})

    def test_steps_with_options(self):
        image = make_scene("circle", size=(32, 32), seed=2).image
        steps = [("gaussian_noise", 10), ("motion_blur", 7, {"angle": 30}), ("salt_pepper", 0.05)]
        children = np.random.SeedSequence(4).spawn(3)
        by_hand = degrade(image, "gaussian_noise", 10, seed=children[0])
        by_hand = degrade(by_hand, "motion_blur", 7, seed=children[1], angle=30)
        by_hand = degrade(by_hand, "salt_pepper", 0.05, seed=children[2])
        np.testing.assert_array_equal(apply_degradations(image, steps, seed=4), by_hand)
        # An option-less triple is the pair; a triple of motion_blur without angle is angle 0.
        np.testing.assert_array_equal(
            apply_degradations(image, [("blur", 1, {}), ("motion_blur", 5, {})], seed=1),
            apply_degradations(image, [("blur", 1), ("motion_blur", 5)], seed=1),
        )

    def test_check_steps_normalises_steps(self):
        from synthetic.degrade import check_steps

        # A triple exactly for a kind with options (defaults filled in), float levels.
        steps = check_steps(
            iter([["blur", 1], ("motion_blur", 5, {}), ("jpeg", 50, {}), ("motion_blur", 3)])
        )
        assert steps == [
            ("blur", 1.0), ("motion_blur", 5.0, {"angle": 0.0}), ("jpeg", 50.0),
            ("motion_blur", 3.0, {"angle": 0.0}),
        ]  # fmt: skip
        assert all(type(level) is float for _, level, *_ in steps)

    @pytest.mark.parametrize(
        ("step", "match"),
        [
            (("motion_blur", 5, {"anlge": 1}), r"Unknown option 'anlge' of degradation"),
            (("motion_blur", 5, {"angle": 200}), r"Invalid option 'angle'.*Got: 200"),
            (("motion_blur", 5, 30), r"Invalid options of degradation 'motion_blur'.*Got: 30"),
            (("blur", 1, {"angle": 3}), r"It takes no options"),
            (("motion_blur", 5, {}, {}), r"Invalid step\. Should be a \(kind, level\) pair or"),
            (("motion_blur", 500, {"angle": 3}), r"Invalid level for motion_blur.*Got: 500"),
        ],
    )
    def test_bad_steps_with_options(self, step, match):
        with pytest.raises(ValueError, match=match):
            apply_degradations(_flat(size=(8, 8)), [("blur", 1), step])


# --- files -----------------------------------------------------------------------------


def _write(files, folder):
    for name, data in files.items():
        (folder / name).write_bytes(data)


class TestDataset:
    def test_files_and_sidecar(self):
        s = make_scene("staircase", size=(32, 48), seed=2)
        files = scene_files(s, "stairs")
        assert sorted(files) == [
            "stairs.json",
            "stairs.png",
            "stairs_contour.png",
            "stairs_mask.png",
        ]
        decode = {
            k: cv2.imdecode(np.frombuffer(v, np.uint8), cv2.IMREAD_UNCHANGED)
            for k, v in files.items()
            if k.endswith(".png")
        }
        np.testing.assert_array_equal(decode["stairs.png"], s.image)
        np.testing.assert_array_equal(decode["stairs_mask.png"], s.mask * 255)
        assert set(np.unique(decode["stairs_contour.png"])) == {0, 255}
        meta = json.loads(files["stairs.json"])
        assert meta["format"] == "csm-bench-scene" and meta["version"] == synthetic.FORMAT_VERSION
        assert meta["shape"] == "staircase" and meta["size"] == [32, 48] and meta["seed"] == 2
        assert meta["params"] == s.params and meta["degradations"] == []
        assert meta["geometry"]["kind"] == "polygons"

    @pytest.mark.parametrize("shape", ALL_SHAPES)
    def test_round_trip(self, shape, tmp_path):
        s = make_scene(shape, size=(24, 40), seed=3, antialias=2)
        _write(scene_files(s, f"{shape}_x"), tmp_path)
        for path in (
            tmp_path / f"{shape}_x",
            tmp_path / f"{shape}_x.json",
            tmp_path / f"{shape}_x.png",
            str(tmp_path / f"{shape}_x_mask.png"),
            tmp_path / f"{shape}_x_contour.png",
        ):
            back = read_scene(path)
            for name in ("image", "mask", "contour"):
                a, b = getattr(back, name), getattr(s, name)
                assert a.dtype == b.dtype
                np.testing.assert_array_equal(a, b)
            assert back.shape == s.shape and back.params == s.params
            assert back.geometry == s.geometry
            assert back.degradations == () and back.degradation_seed is None

    def test_round_trip_degraded(self, tmp_path):
        clean = make_scene("circle", size=(32, 32), seed=1)
        steps = [("gaussian_noise", 10), ("jpeg", 50)]
        s = degrade_scene(clean, steps, seed=11)
        np.testing.assert_array_equal(s.mask, clean.mask)
        np.testing.assert_array_equal(s.image, apply_degradations(clean.image, steps, seed=11))
        _write(scene_files(s, "noisy"), tmp_path)
        back = read_scene(tmp_path / "noisy")
        assert back.degradations == (("gaussian_noise", 10.0), ("jpeg", 50.0))
        assert back.degradation_seed == 11
        np.testing.assert_array_equal(back.image, s.image)
        # The sidecar is enough to rebuild the degraded image.
        rebuilt = make_scene(back.shape, size=back.size, **back.params)
        np.testing.assert_array_equal(
            apply_degradations(rebuilt.image, back.degradations, seed=back.degradation_seed),
            back.image,
        )
        with pytest.raises(ValueError, match="Should be clean"):
            degrade_scene(s, steps)

    def test_round_trip_with_options(self, tmp_path):
        clean = make_scene("triangle", size=(32, 32), seed=3)
        steps = [("motion_blur", 7, {"angle": 30}), ("gaussian_noise", 5), ("motion_blur", 3, {})]
        s = degrade_scene(clean, steps, seed=8)
        recorded = (
            ("motion_blur", 7.0, {"angle": 30.0}),
            ("gaussian_noise", 5.0),
            ("motion_blur", 3.0, {"angle": 0.0}),
        )
        assert s.degradations == recorded
        files = scene_files(s, "streak")
        meta = json.loads(files["streak.json"])
        assert meta["degradations"] == [
            {"kind": "motion_blur", "level": 7.0, "options": {"angle": 30.0}},
            {"kind": "gaussian_noise", "level": 5.0},
            {"kind": "motion_blur", "level": 3.0, "options": {"angle": 0.0}},
        ]
        _write(files, tmp_path)
        back = read_scene(tmp_path / "streak")
        assert back.degradations == recorded
        rebuilt = make_scene(back.shape, size=back.size, **back.params)
        np.testing.assert_array_equal(
            apply_degradations(rebuilt.image, back.degradations, seed=back.degradation_seed),
            back.image,
        )

    @pytest.mark.parametrize("options", [[1, 2], "ab", {"angle": None}])
    def test_malformed_options_in_the_sidecar(self, tmp_path, options):
        s = degrade_scene(make_scene("circle", size=(16, 16)), [("motion_blur", 3, {})])
        files = scene_files(s, "m")
        meta = json.loads(files["m.json"])
        meta["degradations"][0]["options"] = options
        files["m.json"] = json.dumps(meta).encode()
        _write(files, tmp_path)
        with pytest.raises(ValueError, match=r"Invalid scene sidecar .*malformed"):
            read_scene(tmp_path / "m")

    @pytest.mark.parametrize(
        ("edit", "got"),
        [
            ({"kind": "bogus"}, "Unknown degradation 'bogus'"),
            ({"level": -1}, "Invalid level for motion_blur. .*Got: -1"),
            ({"level": True}, "Invalid level for motion_blur. .*Got: True"),
            ({"options": {"bogus": 3}}, "Unknown option 'bogus'"),
            ({"options": {"angle": 999}}, "Invalid option 'angle' .*Got: 999"),
            ({"options": {"angle": True}}, "Invalid option 'angle' .*Got: True"),
        ],
    )
    def test_invalid_recorded_steps(self, tmp_path, edit, got):
        # They were read back as they were: True as 1.0, an angle of 999.
        s = degrade_scene(make_scene("circle", size=(16, 16)), [("motion_blur", 3, {})])
        files = scene_files(s, "m")
        meta = json.loads(files["m.json"])
        meta["degradations"][0].update(edit)
        files["m.json"] = json.dumps(meta).encode()
        _write(files, tmp_path)
        with pytest.raises(ValueError) as err:
            read_scene(tmp_path / "m")
        text = str(err.value)
        assert text.startswith(f"Invalid scene sidecar {str(tmp_path / 'm.json')!r}: "), text
        assert re.search(got, text), text

    @pytest.mark.parametrize("value", [None, np.zeros((8, 8), np.uint8), {"image": 1}])
    def test_not_a_scene(self, value):
        for call in (lambda: scene_files(value, "x"), lambda: degrade_scene(value, [])):
            with pytest.raises(ValueError) as err:
                call()
            assert str(err.value) == (
                f"Invalid scene. Should be a synthetic.Scene. Got: {type(value).__name__}"
            )

    @pytest.mark.parametrize(
        ("steps", "match"),
        [
            ([("blur", "x")], r"Invalid level for blur.*Got: 'x'"),
            ([("blur",)], r"Invalid step\. Should be a \(kind, level\) pair or .*Got: \('blur',\)"),
            (5, r"Invalid steps\. .*Got: 5"),
            ([(1, 2)], r"Unknown degradation 1"),
        ],
    )
    def test_degrade_scene_bad_steps(self, steps, match):
        # float("x") and unpacking used to fail before the steps were checked.
        with pytest.raises(ValueError, match=match):
            degrade_scene(make_scene("circle", size=(16, 16)), steps)

    def test_degrade_scene_reads_an_iterator_once(self):
        s = make_scene("circle", size=(16, 16))
        steps = iter([("blur", 1), ("gaussian_noise", 5)])
        out = degrade_scene(s, steps, seed=2)
        assert out.degradations == (("blur", 1.0), ("gaussian_noise", 5.0))
        expected = apply_degradations(s.image, out.degradations, seed=2)
        np.testing.assert_array_equal(out.image, expected)

    @pytest.mark.parametrize("seed", [-1, 1.5, True])
    def test_degrade_scene_bad_seed(self, seed):
        with pytest.raises(ValueError, match=r"^Invalid seed\. Should be an integer >= 0\. Got: "):
            degrade_scene(make_scene("circle", size=(16, 16)), [("blur", 1)], seed=seed)

    @pytest.mark.parametrize("stem", ["", "a/b", "..", None])
    def test_bad_stem(self, stem):
        with pytest.raises(ValueError, match=r"Invalid stem.*Got: "):
            scene_files(make_scene("circle", size=(16, 16)), stem)

    def test_missing_files(self, tmp_path):
        with pytest.raises(FileNotFoundError):
            read_scene(tmp_path / "nothing")
        files = scene_files(make_scene("circle", size=(16, 16)), "c")
        (tmp_path / "c.json").write_bytes(files["c.json"])
        with pytest.raises(FileNotFoundError):
            read_scene(tmp_path / "c")

    def test_bad_sidecars(self, tmp_path):
        (tmp_path / "a.json").write_text("{not json")
        with pytest.raises(ValueError, match=r"Invalid scene sidecar .*a\.json"):
            read_scene(tmp_path / "a")
        (tmp_path / "b.json").write_text('{"format": "other"}')
        with pytest.raises(ValueError, match="Should have format 'csm-bench-scene'"):
            read_scene(tmp_path / "b")
        files = scene_files(make_scene("circle", size=(16, 16)), "c")
        meta = json.loads(files["c.json"])
        (tmp_path / "c.json").write_text(json.dumps({**meta, "version": 99}))
        with pytest.raises(ValueError, match="Unsupported scene format version.*Got: 99"):
            read_scene(tmp_path / "c")
        _write(files, tmp_path)
        for broken in (
            {k: v for k, v in meta.items() if k != "files"},
            {**meta, "size": 16},
            {**meta, "degradations": [{"kind": "blur"}]},
            {**meta, "files": {"image": "c.png"}},
        ):
            (tmp_path / "c.json").write_text(json.dumps(broken))
            with pytest.raises(ValueError, match=r"c\.json': a field is missing or malformed"):
                read_scene(tmp_path / "c")

    def test_mismatched_png(self, tmp_path):
        files = scene_files(make_scene("circle", size=(16, 16)), "c")
        _write(files, tmp_path)
        (tmp_path / "c_mask.png").write_bytes(cv2.imencode(".png", np.zeros((8, 8), np.uint8))[1])
        with pytest.raises(ValueError, match=r"c_mask\.png'\. Should be a 16x16 8-bit gray PNG"):
            read_scene(tmp_path / "c")
        (tmp_path / "c_mask.png").write_bytes(cv2.imencode(".png", np.ones((16, 16), np.uint8))[1])
        with pytest.raises(ValueError, match="Should hold only 0 and 255"):
            read_scene(tmp_path / "c")
