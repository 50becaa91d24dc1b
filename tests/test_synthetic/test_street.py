"""Urban obstacle scenes in perspective (synthetic.street, synthetic.pinhole, synthetic.materials)."""

import math

import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial import ConvexHull, cKDTree

from synthetic import materials, raycast, street
from synthetic.obstacles import OBSTACLES, Cylinder, circle
from synthetic.pinhole import NEAR, Camera
from synthetic.raster import Polygon, label_map
from synthetic.sensor import GAMMA
from synthetic.street import make_street

SMALL = (120, 160)


def _scene(shape, **kwargs):
    kwargs = {"size": SMALL, "antialias": 1, **kwargs}
    return make_street(shape, **kwargs)


class TestCamera:
    def test_optical_axis_hits_the_principal_point(self):
        camera = Camera(height=1.3, pitch=15)
        ahead = 1.3 / math.tan(math.radians(15))  # where the optical axis meets the ground
        x, y = camera.project([[0.0, ahead, 0.0]], (480, 640))[0]
        assert x == pytest.approx(319.5) and y == pytest.approx(239.5)

    def test_field_of_view_spans_the_image(self):
        camera = Camera(pitch=0.0, hfov=60.0)
        depth = 5.0
        half = depth * math.tan(math.radians(30))
        xs = camera.project([[-half, depth, 1.3], [half, depth, 1.3]], (480, 640))[:, 0]
        np.testing.assert_allclose(xs, [-0.5, 639.5])

    def test_rays_project_back(self):
        camera = Camera(pitch=20, roll=5, x=0.3, y=-1.0)
        x, y = np.array([0.0, 100.5, 639.0]), np.array([0.0, 240.0, 479.0])
        points = camera.centre + 3.0 * camera.rays(x, y, (480, 640))
        np.testing.assert_allclose(
            camera.project(points, (480, 640)), np.stack([x, y], 1), atol=1e-9
        )

    def test_clipping_keeps_only_points_in_front(self):
        camera = Camera(pitch=0.0)
        square = [[-1, -1, 0], [1, -1, 0], [1, 3, 0], [-1, 3, 0]]
        clipped = camera.clip_polygon(square)
        assert (camera.depth(clipped) >= NEAR - 1e-12).all()
        assert len(clipped) == 4 and camera.depth(clipped).max() == pytest.approx(3.0)
        assert camera.clip_segment([0, -2, 0], [0, -1, 0]) is None

    @pytest.mark.parametrize(
        "name, value", [("height", 0.0), ("pitch", 95.0), ("hfov", float("nan")), ("roll", 90)]
    )
    def test_bad_values(self, name, value):
        with pytest.raises(ValueError, match=rf"Invalid camera {name}\..*Got: {value!r}"):
            Camera(**{name: value})


class TestMaterials:
    @pytest.mark.parametrize("name", sorted(materials.MATERIALS))
    def test_no_texture_is_the_mean_reflectance(self, name):
        material = materials.MATERIALS[name]
        texture = material.build(np.random.default_rng(0), 0.0)
        s, t = np.meshgrid(np.linspace(0, 3, 50), np.linspace(0, 2, 40))
        np.testing.assert_allclose(texture(s, t), material.reflectance)

    def test_plausible_reflectances(self):
        ranges = {"asphalt": (0.05, 0.20), "concrete": (0.25, 0.40), "brick": (0.20, 0.40)}
        for name, (low, high) in ranges.items():
            assert low <= materials.MATERIALS[name].reflectance <= high

    def test_brick_mortar_courses(self):
        texture = materials.MATERIALS["brick"].build(np.random.default_rng(0), 1.0)
        pitch = materials.BRICK[1] + materials.MORTAR
        # Mid-course points are brick (darker than mortar), joint points are mortar.
        mortar = texture(np.full(5, 0.1), np.arange(5) * pitch + materials.MORTAR / 2)
        brick = texture(np.full(5, 0.1), np.arange(5) * pitch + pitch / 2 + 0.005)
        assert (mortar > brick).all()

    def test_seeded_and_stationary(self):
        build = materials.MATERIALS["asphalt"].build
        s, t = np.meshgrid(np.linspace(0, 1, 30), np.linspace(0, 1, 30))
        a = build(np.random.default_rng(3), 1.0)(s, t)
        np.testing.assert_array_equal(a, build(np.random.default_rng(3), 1.0)(s, t))
        assert (a != build(np.random.default_rng(4), 1.0)(s, t)).any()


class TestStreetScene:
    @pytest.mark.parametrize("shape", sorted(OBSTACLES))
    def test_smoke(self, shape):
        scene = _scene(shape)
        assert scene.image.shape == SMALL and scene.image.dtype == np.uint8
        assert scene.contour.dtype == bool and scene.mask.dtype == bool and scene.mask.any()
        assert scene.parts and all(part.any() for part in scene.parts.values()), {
            k: int(v.sum()) for k, v in scene.parts.items()
        }
        for part in scene.parts.values():
            assert not (part & ~scene.contour).any()  # parts are contour pixels
        assert not scene.image.flags.writeable

    @pytest.mark.parametrize("shape", sorted(OBSTACLES))
    @pytest.mark.parametrize("skew", [0.0, 25.0])
    def test_regions_are_the_projected_outlines_painted_far_to_near(self, shape, skew):
        # The rule of the 2-D shapes: a pixel is in a region iff its centre is inside the
        # projected outline, later regions over earlier ones. Checked against the rays'
        # z-buffer, row by row under a rolling shutter (each row's own camera).
        camera = Camera()
        scene = _scene(shape, camera=camera, rolling_shutter=skew)
        layout = OBSTACLES[shape].build({**scene.params}, camera)
        view = raycast.View(camera, SMALL, sweep=skew / camera.focal(SMALL[1]))
        painted = np.zeros(SMALL, int)
        rows = [0] if skew == 0 else range(0, SMALL[0], 17)  # every row has its own camera
        for item in layout.items:
            if not raycast.faces_camera(item, camera):
                continue
            if isinstance(item, Cylinder):
                points = np.concatenate(
                    [circle(item.centre, item.radius, z) for z in (0, item.height)]
                )
            else:
                points = item.vertices
            for row in rows:
                # The points as the mid camera sees them from this row's camera, clipped
                # to that camera's near plane.
                turned = raycast._turn(points - camera.centre, -view._angle(row)) + camera.centre
                if isinstance(item, Cylinder):
                    turned = turned[camera.depth(turned) >= NEAR]
                else:
                    turned = camera.clip_polygon(turned)
                xy = camera.project(turned, SMALL)
                outline = Polygon(tuple(map(tuple, xy[ConvexHull(xy).vertices])))
                region = label_map([outline], SMALL) > 0
                if skew:
                    region[np.arange(SMALL[0]) != row] = False
                painted[region] = scene.surface_names.index(item.surface)
        # Centres within ~1e-9 px of an outline may go either way.
        checked = slice(None) if skew == 0 else list(rows)
        agree = (painted[checked] == scene.surfaces[checked]).mean()
        assert agree > 0.999, agree

    def test_known_gray_level_without_texture_or_shadows(self):
        scene = _scene("curb", texture=0.0, shadows=False, sun=(60.0, 0.0))
        sun_z = math.sin(math.radians(60))
        for name, material in (("road", "asphalt"), ("sidewalk", "concrete")):
            rho = materials.MATERIALS[material].reflectance
            expected = round(
                255 * (rho * (street.AMBIENT + street.DIRECT * sun_z) / street.WHITE) ** (1 / GAMMA)
            )
            pixels = scene.image[scene.surfaces == scene.surface_names.index(name)]
            assert (pixels == expected).all(), (name, np.unique(pixels), expected)

    def test_truth_does_not_depend_on_texture_light_or_antialias(self):
        base = _scene("stairs_up", seed=1)
        for kwargs in (
            {"texture": 0.0},
            {"sun": (20.0, -60.0)},
            {"shadows": False},
            {"antialias": 3},
            {"seed": 9},
        ):
            other = _scene("stairs_up", **{"seed": 1, **kwargs})
            np.testing.assert_array_equal(other.contour, base.contour)
            assert all((other.parts[k] == base.parts[k]).all() for k in base.parts)

    def test_seeded(self):
        a, b = _scene("wall_door", seed=2), _scene("wall_door", seed=2)
        np.testing.assert_array_equal(a.image, b.image)
        assert (a.image != _scene("wall_door", seed=3).image).any()

    def test_frame_border_is_no_edge(self):
        scene = _scene("curb")
        assert not scene.contour[0].any()  # the top row is all facade

    def test_stair_nosings_nearest_first(self):
        scene = _scene("stairs_up")
        rows = [np.nonzero(part)[0].mean() for part in scene.parts.values()]
        assert rows == sorted(rows, reverse=True)  # nearer is lower in the image

    def test_shadows_darken(self):
        lit = _scene("pillar", shadows=False, texture=0.0)
        shaded = _scene("pillar", shadows=True, texture=0.0)
        ground = lit.surfaces == lit.surface_names.index("ground")
        darker = shaded.image[ground] < lit.image[ground]
        assert darker.any() and not (shaded.image[ground] > lit.image[ground]).any()

    def test_contour_definitions(self):
        inner = _scene("wall_door").contour
        outer = _scene("wall_door", contour="outer").contour
        np.testing.assert_array_equal(_scene("wall_door", contour="band2").contour, inner | outer)
        perim = _scene("wall_door", contour="perim8").contour
        assert (perim >= inner).all() and perim.sum() > inner.sum()

    def test_street_contour_marks_the_nearer_side(self):
        surfaces = np.zeros((4, 6), int)
        surfaces[:, 3:] = 1
        distance = np.where(surfaces == 1, 5.0, 9.0)  # the right surface is nearer
        inner = street.street_contour(surfaces, distance, "inner4")
        expected = np.zeros_like(inner)
        expected[:, 3] = True
        np.testing.assert_array_equal(inner, expected)
        outer = street.street_contour(surfaces, distance, "outer")
        np.testing.assert_array_equal(outer, np.roll(expected, -1, axis=1))
        band = street.street_contour(surfaces, distance, "band2")
        np.testing.assert_array_equal(band, inner | outer)
        # A tie goes to the left (or upper) pixel; the frame's border is no edge.
        tie = street.street_contour(surfaces, np.ones((4, 6)), "inner4")
        np.testing.assert_array_equal(tie, np.roll(expected, -1, axis=1))
        assert not street.street_contour(np.zeros((4, 6), int), distance, "inner4").any()

    def test_street_contour_perim8_adds_diagonal_neighbours(self):
        surfaces = np.zeros((3, 3), int)
        surfaces[2, 2] = 1
        distance = np.where(surfaces == 1, 1.0, 2.0)
        perim = street.street_contour(surfaces, distance, "perim8")
        inner = street.street_contour(surfaces, distance, "inner4")
        assert perim[2, 2] and inner[2, 2] and perim.sum() == inner.sum() == 1
        far = np.where(surfaces == 1, 2.0, 1.0)  # now the corner pixel is behind
        assert street.street_contour(surfaces, far, "perim8").sum() == 3  # 2 sides + diagonal
        assert street.street_contour(surfaces, far, "inner4").sum() == 2

    def test_params_recorded(self):
        scene = _scene("stairs_up", steps=3, rise=0.15)
        assert scene.params["steps"] == 3 and scene.params["rise"] == 0.15
        assert scene.params["camera"]["height"] == 1.3 and list(scene.parts) == [
            "nosing_1",
            "nosing_2",
            "nosing_3",
        ]


class TestStreetErrors:
    def test_unknown_shape(self):
        with pytest.raises(ValueError, match=r"Unknown shape 'stairs'\. Did you mean"):
            make_street("stairs")

    def test_unknown_parameter(self):
        with pytest.raises(ValueError, match=r"Unknown parameter 'step'.*Did you mean 'steps'"):
            make_street("stairs_up", step=3)

    @pytest.mark.parametrize(
        "kwargs, pattern",
        [
            ({"steps": 2.5}, r"Invalid steps for shape 'stairs_up'\. Should be an integer"),
            ({"rise": 1.0}, r"Invalid rise for shape 'stairs_up'.*Got: 1\.0"),
            ({"texture": -1}, r"Invalid texture\..*Got: -1"),
            ({"sun": (0.0, 0.0)}, r"Invalid sun elevation\..*Got: 0\.0"),
            ({"size": (4, 4)}, r"Invalid size\..*Got: \(4, 4\)"),
            ({"antialias": 0}, r"Invalid antialias\..*Got: 0"),
            ({"camera": "chest"}, r"Invalid camera\..*Got: 'chest'"),
            ({"shadows": 1}, r"Invalid shadows\..*Got: 1"),
            ({"contour": "inner"}, r"Unknown contour 'inner'"),
            ({"seed": -1}, r"Invalid seed"),
            ({"nosing_strip": 0.2}, r"Invalid nosing_strip for shape 'stairs_up'.*Got: 0\.2"),
        ],
    )
    def test_bad_values(self, kwargs, pattern):
        with pytest.raises(ValueError, match=pattern):
            make_street("stairs_up", **{"size": SMALL, **kwargs})


class TestNosingStrip:
    """A contrasting strip along each nosing: texture only, the truth and parts unchanged."""

    @staticmethod
    def _contrast(scene, part):
        """Median over the part's pixels of the gray-level range of their 3x3 block."""
        image = scene.image.astype(float)
        spread = ndimage.maximum_filter(image, 3) - ndimage.minimum_filter(image, 3)
        return np.median(spread[scene.parts[part]])

    @pytest.mark.parametrize("shape", ["stairs_up", "stairs_down"])
    def test_truth_parts_and_other_surfaces_unchanged(self, shape):
        plain = _scene(shape, size=(240, 320), texture=0)
        striped = _scene(shape, size=(240, 320), texture=0, nosing_strip=0.055)
        np.testing.assert_array_equal(plain.contour, striped.contour)
        for name in plain.parts:
            np.testing.assert_array_equal(plain.parts[name], striped.parts[name])
        changed = plain.image != striped.image
        assert changed.any()
        # Only pixels near a nosing change: none further than the strip's image from one.
        near = np.zeros_like(changed)
        for mask in plain.parts.values():
            rows, cols = np.nonzero(mask)
            for dr in range(-6, 7):
                near[np.clip(rows + dr, 0, near.shape[0] - 1), cols] = True
        assert not (changed & ~near).any()

    def test_stairs_down_nosings_gain_contrast(self):
        plain = _scene("stairs_down", size=(240, 320))
        striped = _scene("stairs_down", size=(240, 320), nosing_strip=0.055)
        for name in plain.parts:
            assert self._contrast(plain, name) < 10
            assert self._contrast(striped, name) > 25

    def test_strip_reflectance(self):
        base = materials.Texture(lambda s, t: np.full(np.shape(s), 0.35))
        striped = materials.with_strip(base, (0.1, 0.2))
        values = striped(np.zeros(4), np.array([0.05, 0.1, 0.2, 0.25]))
        np.testing.assert_array_equal(values, [0.35, 0.65, 0.65, 0.35])
        assert materials.NOSING_REFLECTANCE - materials.MATERIALS["concrete"].reflectance >= 0.3


class TestMakeSceneAndFiles:
    def test_make_scene_renders_obstacles(self):
        import synthetic

        scene = synthetic.make_scene("curb", size=SMALL, seed=3, texture=0.5)
        assert isinstance(scene, street.StreetScene) and scene.geometry is None
        again = synthetic.make_scene("curb", size=scene.size, **scene.params)
        np.testing.assert_array_equal(again.image, scene.image)
        np.testing.assert_array_equal(again.contour, scene.contour)
        assert "curb" in synthetic.SCENES and "circle" in synthetic.SCENES

    def test_degrading_keeps_parts_and_truth(self):
        import synthetic

        scene = synthetic.make_scene("stairs_up", size=SMALL)
        worse = synthetic.degrade_scene(scene, [("motion_blur_vertical", 5)], seed=1)
        assert isinstance(worse, street.StreetScene)
        np.testing.assert_array_equal(worse.contour, scene.contour)
        assert worse.parts is scene.parts
        assert (worse.image != scene.image).any()

    def test_files_round_trip(self, tmp_path):
        import synthetic

        scene = synthetic.degrade_scene(
            synthetic.make_scene("pole", size=SMALL), [("low_light", 6)], seed=2
        )
        for name, data in synthetic.scene_files(scene, "pole_0000").items():
            (tmp_path / name).write_bytes(data)
        assert (tmp_path / "pole_0000_ground.png").is_file()
        back = synthetic.read_scene(tmp_path / "pole_0000.json")
        assert isinstance(back, street.StreetScene) and back.geometry is None
        np.testing.assert_array_equal(back.image, scene.image)
        np.testing.assert_array_equal(back.ground, scene.ground)
        assert list(back.parts) == list(scene.parts)
        for name in scene.parts:
            np.testing.assert_array_equal(back.parts[name], scene.parts[name])
        assert back.params == scene.params and back.degradations == scene.degradations


class TestDefaults:
    def test_one_antialias_for_static_scenes_walks_and_files(self):
        import synthetic
        from synthetic.walk import make_sequence

        size = (24, 32)
        static = synthetic.make_scene("stairs_up", size=size, texture=0.0)
        walk = make_sequence("stairs_up", frames=2, size=size, texture=0.0)
        direct = make_street("stairs_up", size=size, texture=0.0)
        assert street.ANTIALIAS > 1
        assert static.params["antialias"] == street.ANTIALIAS
        assert all(frame.params["antialias"] == street.ANTIALIAS for frame in walk)
        np.testing.assert_array_equal(static.image, direct.image)
        np.testing.assert_array_equal(walk[0].image, direct.image)  # frame 0 is the default camera
        assert synthetic.make_scene("circle", size=size).params["antialias"] == 1

    def test_vertical_faces_see_half_the_sky(self):
        # A riser (normal -Y) against a tread (normal +Z), the sun 60 degrees up behind the
        # camera: the riser gets half the sky's light, the tread all of it.
        scene = _scene("stairs_up", texture=0.0, shadows=False, sun=(60.0, 0.0))
        rho = materials.MATERIALS["concrete"].reflectance
        sun = (math.cos(math.radians(60)), math.sin(math.radians(60)))  # (n.sun for -Y, for +Z)
        for name, sky, lambert in (("riser_1", 0.5, sun[0]), ("tread_1", 1.0, sun[1])):
            light = rho * (street.AMBIENT * sky + street.DIRECT * lambert) / street.WHITE
            pixels = scene.image[scene.surfaces == scene.surface_names.index(name)]
            assert (pixels == round(255 * light ** (1 / GAMMA))).all(), (name, np.unique(pixels))

    @pytest.mark.parametrize("shape", ["stairs_up", "stairs_down"])
    def test_treads_are_three_rows_or_more(self, shape):
        scene = make_street(shape, size=(240, 320), antialias=1, shadows=False)
        column = scene.surfaces[:, 160]
        for k in range(1, scene.params["steps"]):
            rows = int((column == scene.surface_names.index(f"tread_{k}")).sum())
            assert rows >= 3, (f"tread_{k}", rows)
        # Every nosing is one row at the centre column, the same for each.
        assert all(part[:, 160].sum() == 1 for part in scene.parts.values())

    @pytest.mark.parametrize("size", [(240, 320), (480, 640)])
    @pytest.mark.parametrize("shape", sorted(OBSTACLES))
    def test_no_pixel_in_two_parts(self, shape, size):
        for seed in (0, 1) if size == (240, 320) else (0,):
            scene = make_street(shape, size=size, antialias=1, shadows=False, seed=seed)
            count = sum(part.astype(int) for part in scene.parts.values())
            assert count.max() <= 1, [k for k, v in scene.parts.items() if (v & (count > 1)).any()]
            assert all(part.any() for part in scene.parts.values())

    @pytest.mark.parametrize("shape", ["pole", "bollard"])
    @pytest.mark.parametrize("lateral", [-0.3, 0.0, 0.3])
    def test_sides_are_named_by_their_image_column(self, shape, lateral):
        scene = _scene(shape, lateral=lateral, size=(240, 320))
        # Row by row, the left side is at the post's leftmost pixel, the right at its
        # rightmost (the sides lean with the pitch).
        for name, edge in (("left_side", np.min), ("right_side", np.max)):
            rows, cols = np.nonzero(scene.parts[name])
            assert len(rows) > 50, name
            post = [edge(np.nonzero(scene.mask[row])[0]) for row in rows]
            assert np.abs(cols - post).max() <= 1, name


class TestRollingShutterAtTheCap:
    @pytest.mark.parametrize("size", [(240, 320), (480, 640)])
    @pytest.mark.parametrize("camera", [Camera(), Camera(roll=20, pitch=30)])
    @pytest.mark.parametrize("skew", [street.MAX_SKEW, -street.MAX_SKEW])
    def test_project_inverts_the_rays(self, size, camera, skew):
        view = raycast.View(camera, size, sweep=skew / camera.focal(size[1]))
        y, x = np.mgrid[0 : size[0] : 7, 0 : size[1] : 7].astype(float)
        for depth in (0.5, 3.0, 40.0):
            points = camera.centre + depth * view.rays(x, y)
            xy = view.project(points.reshape(-1, 3))
            error = np.hypot(xy[:, 0] - x.ravel(), xy[:, 1] - y.ravel())
            assert error.max() < 0.5 and error.max() < 1e-5, error.max()

    def test_points_off_the_frame_take_the_end_rows_cameras(self):
        camera = Camera()
        view = raycast.View(camera, (240, 320), sweep=street.MAX_SKEW / camera.focal(320))
        points = camera.centre + 5.0 * camera.rays(
            np.array([160.0]), np.array([-400.0]), (240, 320)
        )
        first_row = raycast.View(camera, (240, 320), sweep=0.0)
        turned = raycast._turn(points - camera.centre, -view._angle(-0.5)) + camera.centre
        np.testing.assert_allclose(view.project(points), first_row.project(turned), atol=1e-9)

    @pytest.mark.parametrize("shape", sorted(OBSTACLES))
    def test_parts_follow_the_skewed_geometry(self, shape):
        # Each part pixel is within the tolerance of its polylines' image, sampled every
        # half millimetre (View.project is the rays' exact inverse: the test above), and
        # each contour pixel on that image is in a part.
        size, camera = (240, 320), Camera()
        scene = make_street(
            shape, size=size, antialias=1, shadows=False, rolling_shutter=street.MAX_SKEW
        )
        view = raycast.View(camera, size, sweep=street.MAX_SKEW / camera.focal(size[1]))
        layout = OBSTACLES[shape].build(scene.params, camera)
        every_part = sum(scene.parts.values()).astype(bool)
        rows, cols = np.nonzero(scene.contour)
        for name, part in scene.parts.items():
            assert part.any() and not (part & ~scene.contour).any(), name
            samples = []
            for polyline in layout.parts[name]:
                for a, b in zip(polyline[:-1], polyline[1:], strict=True):
                    piece = view.clip_segment(a, b)
                    count = int(np.clip(np.linalg.norm(piece[1] - piece[0]) * 2000, 10, 3e5))
                    t = np.linspace(0, 1, count)[:, None]
                    samples.append(view.project(piece[0] + t * (piece[1] - piece[0])))
            image = np.concatenate(samples)
            image = image[np.isfinite(image).all(axis=1)]
            gap, _ = cKDTree(image).query(np.stack([cols, rows], axis=1))
            on_part = part[rows, cols]
            assert gap[on_part].max() <= street.PART_TOLERANCE + 0.05, (name, gap[on_part].max())
            assert every_part[rows, cols][gap <= 0.45].all(), name

    def test_a_vertical_edge_leans_by_the_skew(self):
        # Turning right while rows are read: lower rows see the pole farther left, by about
        # the skew times the share of the rows between them.
        size, skew = (240, 320), street.MAX_SKEW
        still = make_street("pole", size=size, antialias=1, shadows=False)
        skewed = make_street("pole", size=size, antialias=1, shadows=False, rolling_shutter=skew)
        for name in ("left_side", "right_side"):
            lean = []
            for scene in (still, skewed):
                rows, cols = np.nonzero(scene.parts[name])
                top, bottom = rows.min() + 5, rows.max() - 5
                lean.append(cols[rows == top].mean() - cols[rows == bottom].mean())
            expected = skew * (bottom - top) / (size[0] - 1)
            assert lean[1] - lean[0] == pytest.approx(expected, rel=0.25), (name, lean)
