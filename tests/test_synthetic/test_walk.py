"""Walking sequences (synthetic.walk) and temporal stability (benchmarks.metrics.temporal)."""

import math

import numpy as np
import pytest

from benchmarks.metrics.temporal import first_kept, flicker, seen_before
from synthetic.pinhole import Camera
from synthetic.walk import Gait, distance_ahead, make_sequence, motion, walking_cameras

SMALL = (96, 128)


class TestWalkingCameras:
    def test_forward_speed_and_gait(self):
        cameras = walking_cameras(61, fps=30, gait=Gait(speed=1.4, cadence=2.0, bob=0.02))
        ys = np.array([c.y for c in cameras])
        np.testing.assert_allclose(np.diff(ys), 1.4 / 30)
        heights = np.array([c.height for c in cameras])
        assert heights.max() == pytest.approx(1.32, abs=1e-3)
        assert heights.min() == pytest.approx(1.28, abs=1e-3)
        # The bob repeats every step (15 frames at 2 steps/s), the sway every stride (30).
        np.testing.assert_allclose(heights[15:], heights[:-15], atol=1e-12)
        xs = np.array([c.x for c in cameras])
        np.testing.assert_allclose(xs[30:], xs[:-30], atol=1e-12)
        assert not np.allclose(xs[15:], xs[:-15])

    def test_start_pose_is_kept(self):
        start = Camera(pitch=20, height=1.1, y=-2.0)
        first = walking_cameras(1, start=start)[0]
        assert first == start

    @pytest.mark.parametrize(
        "kwargs, pattern",
        [
            ({"frames": 0}, r"Invalid frames\..*Got: 0"),
            ({"frames": 2.0}, r"Invalid frames\..*Got: 2\.0"),
            ({"frames": 3, "fps": 0}, r"Invalid fps\..*Got: 0"),
            ({"frames": 3, "gait": "walk"}, r"Invalid gait\..*Got: 'walk'"),
        ],
    )
    def test_bad_values(self, kwargs, pattern):
        with pytest.raises(ValueError, match=pattern):
            walking_cameras(**kwargs)

    def test_bad_gait(self):
        with pytest.raises(ValueError, match=r"Invalid gait speed\..*Got: -1"):
            Gait(speed=-1)


class TestSequence:
    def test_frames_approach_the_obstacle(self):
        frames = make_sequence("stairs_up", frames=4, size=SMALL, antialias=1, texture=0.5)
        assert len(frames) == 4
        distances = [distance_ahead(f) for f in frames]
        np.testing.assert_allclose(np.diff(distances), -1.4 / 30)
        assert distances[0] == frames[0].params["distance"]
        # The first nosing is below eye level: it sinks in the image as the camera nears.
        rows = [np.nonzero(f.parts["nosing_1"])[0].mean() for f in frames]
        assert rows == sorted(rows) and rows[-1] > rows[0]

    def test_motion_explains_the_true_contour(self):
        # The truth of frame k-1 carried by the known motion lands on the truth of frame k:
        # its flicker is small, and much smaller than that of a contour left in place
        # when the view moves a lot.
        gait = Gait(speed=1.4, sway=0.05, roll=3.0)
        size = (240, 320)
        frames = make_sequence("pillar", frames=3, fps=15, gait=gait, size=size, antialias=1)
        cameras = walking_cameras(3, fps=15, gait=gait)
        for k in (1, 2):
            flow = motion(frames[k - 1], cameras[k])
            moved = flicker(frames[k - 1].contour, frames[k].contour, flow)
            rows, cols = np.mgrid[0 : size[0], 0 : size[1]].astype(float)
            still = np.stack([cols, rows], axis=-1)
            stuck = flicker(frames[k - 1].contour, frames[k].contour, still)
            assert moved < 0.03 and stuck > 10 * moved, (moved, stuck)

    def test_textures_move_with_the_world(self):
        # Same seed in every frame: a texture point keeps its reflectance, so the image
        # of frame 1 sampled where frame 0's pixels went matches frame 0 closely.
        frames = make_sequence("curb", frames=2, size=SMALL, antialias=1, shadows=False)
        flow = motion(frames[0], walking_cameras(2)[1])
        x, y = np.rint(flow[..., 0]), np.rint(flow[..., 1])
        inside = (x >= 0) & (x < SMALL[1]) & (y >= 0) & (y < SMALL[0])
        before = frames[0].image[inside].astype(int)
        after = frames[1].image[y[inside].astype(int), x[inside].astype(int)].astype(int)
        assert np.median(np.abs(after - before)) <= 3

    def test_walk_into_the_obstacle_is_refused(self):
        with pytest.raises(ValueError, match=r"Invalid frames for shape 'curb'.*Got: 90"):
            make_sequence("curb", frames=90, size=SMALL)

    def test_camera_is_the_walks(self):
        with pytest.raises(ValueError, match=r"Invalid camera\. A sequence moves its own"):
            make_sequence("curb", frames=2, camera=Camera())

    def test_unknown_shape(self):
        with pytest.raises(ValueError, match=r"Unknown shape 'stair'"):
            make_sequence("stair", frames=2)


class TestFlicker:
    def test_empty(self):
        empty = np.zeros((4, 4), bool)
        assert flicker(empty, empty, np.zeros((4, 4, 2))) == 0.0

    def test_all_vanish_or_appear(self):
        one = np.zeros((4, 4), bool)
        one[1, 1] = True
        rows, cols = np.mgrid[0:4, 0:4].astype(float)
        identity = np.stack([cols, rows], -1)
        assert flicker(one, np.zeros_like(one), identity) == 1.0
        assert flicker(np.zeros_like(one), one, identity) == 1.0
        assert flicker(one, one, identity) == 0.0

    def test_unknown_motion_is_left_out(self):
        prev = np.zeros((4, 4), bool)
        prev[0, :] = True
        rows, cols = np.mgrid[0:4, 0:4].astype(float)
        flow = np.stack([cols, rows], -1)
        flow[0, :2] = math.nan  # two pixels of the previous frame showed the sky
        cur = np.zeros_like(prev)
        cur[0, 2:] = True
        assert flicker(prev, cur, flow) == 0.0

    def test_sky_is_left_out_both_ways(self):
        # Rows 0-1 show the sky in the previous frame (no known motion); the rest does not
        # move. A detection on the sky in either frame has no knowable counterpart: it is
        # neither vanished nor appeared.
        rows, cols = np.mgrid[0:6, 0:8].astype(float)
        flow = np.stack([cols, rows], -1)
        flow[:2] = math.nan
        prev = np.zeros((6, 8), bool)
        prev[4, 1:7] = True
        cur = prev.copy()
        assert flicker(prev, cur, flow) == 0.0
        prev_sky, cur_sky = prev.copy(), cur.copy()
        prev_sky[0, 3] = True  # on the sky before
        cur_sky[1, 5] = True  # on the sky now
        assert flicker(prev_sky, cur, flow) == 0.0
        assert flicker(prev, cur_sky, flow) == 0.0
        assert flicker(prev_sky, cur_sky, flow) == 0.0
        # Off the sky the same extra detections count: 2 unexplained of 14.
        prev_ground, cur_ground = prev.copy(), cur.copy()
        prev_ground[2, 3] = cur_ground[2, 6] = True
        assert flicker(prev_ground, cur_ground, flow) == pytest.approx(2 / 14)

    def test_what_leaves_or_enters_the_frame_is_left_out_both_ways(self):
        # Everything moves 2 columns right: the previous frame's last 2 columns leave, the
        # current frame's first 2 columns come into view.
        rows, cols = np.mgrid[0:5, 0:8].astype(float)
        right_two = np.stack([cols + 2, rows], -1)
        prev = np.zeros((5, 8), bool)
        prev[2, 2] = True
        cur = np.zeros_like(prev)
        cur[2, 4] = True  # where prev[2, 2] went
        assert flicker(prev, cur, right_two) == 0.0
        leaving, entering = prev.copy(), cur.copy()
        leaving[1, 7] = True  # lands on column 9, out of the frame
        entering[3, 1] = True  # column 1 was out of the previous frame
        assert flicker(leaving, entering, right_two) == 0.0
        np.testing.assert_array_equal(seen_before(right_two)[0], [False] * 2 + [True] * 6)

    def test_seen_before_has_no_gaps_where_the_view_expands(self):
        # A zoom by 1.5 about the centre: the landings of pixel centres are 1.5 px apart,
        # but every pixel the previous frame covers is seen before.
        rows, cols = np.mgrid[0:20, 0:20].astype(float)
        zoom = np.stack([9.5 + 1.5 * (cols - 9.5), 9.5 + 1.5 * (rows - 9.5)], -1)
        seen = seen_before(zoom)
        assert seen.all()
        zoom[:, :10] = math.nan  # the left half showed the sky
        seen = seen_before(zoom)
        assert seen[:, 11:].all() and not seen[:, :9].any()

    def test_tolerance(self):
        prev = np.zeros((5, 5), bool)
        prev[2, 2] = True
        cur = np.zeros_like(prev)
        cur[3, 3] = True  # sqrt(2) away from where the motion says
        rows, cols = np.mgrid[0:5, 0:5].astype(float)
        identity = np.stack([cols, rows], -1)
        assert flicker(prev, cur, identity, max_dist=1.0) == 1.0
        assert flicker(prev, cur, identity, max_dist=1.5) == 0.0

    def test_bad_motion(self):
        a = np.zeros((4, 4), bool)
        with pytest.raises(ValueError, match=r"Invalid motion\. Should have shape \(4, 4, 2\)"):
            flicker(a, a, np.zeros((4, 4)))
        with pytest.raises(ValueError, match=r"Invalid max_dist"):
            flicker(a, a, np.zeros((4, 4, 2)), max_dist=-1)


class TestFirstKept:
    @pytest.mark.parametrize(
        "found, expected",
        [
            ([True, True], 0),
            ([False, True, False, True, True], 3),
            ([True, False], None),
            ([], None),
            ([False, False, True], 2),
        ],
    )
    def test_values(self, found, expected):
        assert first_kept(found) == expected


def test_frames_past_the_camera_range_fail_before_building_the_walk():
    # 10**8 frames used to build 10**8 cameras, then name the camera's y, not frames.
    with pytest.raises(ValueError) as info:
        walking_cameras(10**8)
    message = str(info.value)
    assert message.startswith("Invalid frames. 100000000 frames at 30.0 fps end the walk")
    assert message.endswith("Got: 100000000")
    assert walking_cameras(20000)[-1].y == pytest.approx(1.4 * 19999 / 30)
