"""Kinetic and geometric motion features on motions whose answers are known."""
import numpy as np
import pytest

from danceanyway.data.skeleton import JOINT_NAMES, ROOT_JOINT
from danceanyway.eval.features import (
    NUM_GEOMETRIC, BodyScale, KineticConfig, geometric_features, geometric_frames,
    kinetic_features, smpl_points, zero_start,
)

J = len(JOINT_NAMES)


def standing_pose() -> np.ndarray:
    """A plausible (23, 3) standing pose in metres, Y up, facing +Z; arms hanging."""
    p = {
        "spine": (0, 1.0, 0), "head_a": (-0.05, 1.6, 0), "head_b": (0.05, 1.6, 0),
        "right_shoulder": (-0.2, 1.45, 0), "right_elbow": (-0.22, 1.17, 0), "right_wrist": (-0.23, 0.92, 0),
        "right_hand": (-0.23, 0.85, 0), "right_hand_extra": (-0.23, 1.0, 0),
        "left_shoulder": (0.2, 1.45, 0), "left_elbow": (0.22, 1.17, 0), "left_wrist": (0.23, 0.92, 0),
        "left_hand": (0.23, 0.85, 0), "left_hand_extra": (0.23, 1.05, 0),
        "right_hip": (-0.1, 0.95, 0), "right_knee": (-0.1, 0.5, 0.02), "right_ankle": (-0.1, 0.08, 0),
        "right_heel": (-0.1, 0.02, -0.05), "right_toe": (-0.1, 0.02, 0.15),
        "left_hip": (0.1, 0.95, 0), "left_knee": (0.1, 0.5, 0.02), "left_ankle": (0.1, 0.08, 0),
        "left_heel": (0.1, 0.02, -0.05), "left_toe": (0.1, 0.02, 0.15),
    }
    return np.array([p[name] for name in JOINT_NAMES], dtype=np.float64)


SCALE = BodyScale(humerus_m=0.28, shoulder_width_m=0.4, hip_width_m=0.2)


def reference_loop_kinetic(pos: np.ndarray, fps: float, window: int = 2) -> np.ndarray:
    """Direct per-frame transcription of the AIST++ definition (module doc), as an oracle."""
    t_count, joints, _ = pos.shape
    dt = 1.0 / fps
    out = []
    for j in range(joints):
        ke_h = ke_v = ee = 0.0
        for i in range(1, t_count):
            vel, n = np.zeros(3), 0
            for k in range(-window, window + 1):
                if i + k - 1 >= 0 and i + k < t_count:
                    vel += pos[i + k, j] - pos[i + k - 1, j]
                    n += 1
            vel /= n * dt
            ke_h += vel[0] ** 2 + vel[2] ** 2
            ke_v += vel[1] ** 2
            acc, n = np.zeros(3), 0
            for k in range(-window, window + 1):
                if i + k - 1 >= 0 and i + k + 1 < t_count:
                    acc += ((pos[i + k + 1, j] - pos[i + k, j]) - (pos[i + k, j] - pos[i + k - 1, j])) / dt**2
                    n += 1
            ee += np.linalg.norm(acc / n)
        out += [ke_h / (t_count - 1), ke_v / (t_count - 1), ee / (t_count - 1)]
    return np.array(out)


def test_still_pose_has_zero_kinetic_energy():
    still = np.repeat(standing_pose()[None], 30, axis=0)
    features = kinetic_features(still)
    assert features.shape == (3 * J,)
    np.testing.assert_array_equal(features, 0.0)


def test_constant_horizontal_velocity_gives_v_squared_and_no_expenditure():
    speed_m_s = 1.5
    t = np.arange(40) / 10.0
    motion = standing_pose()[None] + (t * speed_m_s)[:, None, None] * np.array([1.0, 0, 0])
    features = kinetic_features(motion).reshape(J, 3)
    np.testing.assert_allclose(features[:, 0], speed_m_s**2, rtol=1e-5)
    np.testing.assert_allclose(features[:, 1], 0.0, atol=1e-9)
    np.testing.assert_allclose(features[:, 2], 0.0, atol=1e-6)


def test_kinetic_features_match_the_reference_definition_on_random_motion():
    rng = np.random.default_rng(3)
    motion = np.cumsum(rng.normal(0, 0.05, size=(17, 4, 3)), axis=0)
    np.testing.assert_allclose(kinetic_features(motion), reference_loop_kinetic(motion, 10.0), rtol=1e-5)


def test_frame_time_sets_the_physical_scale():
    rng = np.random.default_rng(4)
    motion = np.cumsum(rng.normal(0, 0.05, size=(20, 3, 3)), axis=0)
    slow = kinetic_features(motion, KineticConfig(fps=10.0)).reshape(3, 3)
    fast = kinetic_features(motion, KineticConfig(fps=20.0)).reshape(3, 3)
    np.testing.assert_allclose(fast[:, :2], 4 * slow[:, :2], rtol=1e-5)  # energy ∝ 1/dt²
    np.testing.assert_allclose(fast[:, 2], 4 * slow[:, 2], rtol=1e-5)  # acceleration ∝ 1/dt²


def test_vertical_bounce_is_vertical_energy_only():
    t = np.arange(50)
    motion = standing_pose()[None] + (0.1 * np.sin(t / 3.0))[:, None, None] * np.array([0, 1.0, 0])
    features = kinetic_features(motion).reshape(J, 3)
    assert np.all(features[:, 1] > 0) and np.allclose(features[:, 0], 0.0)


def test_kinetic_features_of_2d_keypoints_use_image_y_as_up():
    rng = np.random.default_rng(5)
    motion = np.cumsum(rng.normal(0, 0.05, size=(20, 5, 2)), axis=0)
    features = kinetic_features(motion).reshape(5, 3)
    assert np.all(features > 0)
    flat = motion.copy()
    flat[..., 1] = 0.0
    np.testing.assert_allclose(kinetic_features(flat).reshape(5, 3)[:, 1], 0.0)


def test_kinetic_features_reject_too_short_motion():
    with pytest.raises(ValueError, match="T >= 3"):
        kinetic_features(np.zeros((2, J, 3)))


def test_virtual_spine_points_follow_the_mapping():
    pose = standing_pose()[None]
    points = smpl_points(pose)
    neck = 0.5 * (pose[0, JOINT_NAMES.index("left_shoulder")] + pose[0, JOINT_NAMES.index("right_shoulder")])
    np.testing.assert_allclose(points["neck"][0], neck)
    np.testing.assert_allclose(points["chest"][0], pose[0, ROOT_JOINT] + 0.6 * (neck - pose[0, ROOT_JOINT]))
    np.testing.assert_allclose(points["y_min"][0], [0, 0.02, 0])
    assert np.all(points["rwrist"] == pose[:, JOINT_NAMES.index("right_wrist")])


def test_still_standing_pose_relations():
    still = np.repeat(standing_pose()[None], 10, axis=0)
    frames = geometric_frames(still, SCALE)
    assert frames.shape == (9, NUM_GEOMETRIC)
    # Velocity relations (0, 1, 4, 5, 9–13, 21, 22, 31), hands above the neck (2, 3), elbow
    # and knee bends (6, 7, 19, 20), wide hands / feet (8, 18), feet lifted (16, 17),
    # arms or thighs away from the torso (23–26), torso horizontal (28), hands near the
    # floor (29, 30): none holds for a still, upright, arms-down stance.
    false_now = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 16, 17, 18, 19, 20,
                 21, 22, 23, 24, 25, 26, 28, 29, 30, 31]
    assert not frames[:, false_now].any()
    features = geometric_features(still, SCALE)
    assert features.shape == (NUM_GEOMETRIC,) and set(np.unique(features)) <= {0.0, 1.0}


def raised_arms_pose() -> np.ndarray:
    pose = standing_pose()
    for side in ("right", "left"):
        shoulder = pose[JOINT_NAMES.index(f"{side}_shoulder")]
        pose[JOINT_NAMES.index(f"{side}_elbow")] = shoulder + [0, 0.0, 0.28]  # upper arm forward
        pose[JOINT_NAMES.index(f"{side}_wrist")] = shoulder + [0, 0.25, 0.28]  # forearm up: 90° bend
    return pose


def test_raised_bent_arms_relations():
    frames = geometric_frames(np.repeat(raised_arms_pose()[None], 4, axis=0), SCALE)
    assert frames[:, [2, 3]].all()  # wrists 0.25 m above the neck > 0.2 · humerus
    assert frames[:, [6, 7]].all()  # elbows bent 90°, inside (0°, 110°)
    assert frames[:, [23, 24]].all()  # upper arms 90° from the spine, inside (25°, 180°)


def test_root_speed_relation_uses_the_reference_double_speed():
    # f_fast(root, 2.3 hl) with hl = 0.28 m: threshold 0.644 on twice the physical speed,
    # so 0.35 m/s triggers it and 0.3 m/s does not.
    for speed_m_s, expected in ((0.3, False), (0.35, True)):
        t = np.arange(8)[:, None, None] / 10.0
        walking = standing_pose()[None] + t * np.array([speed_m_s, 0.0, 0.0])
        frames = geometric_frames(walking, SCALE)
        assert frames[:, 31].all() == expected and not frames[:, 9:12].any()


def test_body_scale_is_measured_on_the_skeleton():
    scale = BodyScale.from_positions([np.repeat(standing_pose()[None], 3, axis=0)])
    assert scale.shoulder_width_m == pytest.approx(0.4)
    assert scale.hip_width_m == pytest.approx(0.2)
    assert scale.humerus_m == pytest.approx(np.hypot(0.02, 0.28))


def test_zero_start_moves_the_first_root_to_the_origin():
    motion = np.repeat(standing_pose()[None], 3, axis=0) + 5.0
    np.testing.assert_allclose(zero_start(motion)[0, ROOT_JOINT], 0.0)


class OneFrameRelations:
    """The reference's per-frame relation functions (aist_plusplus/features/utils.py semantics)."""

    def __init__(self, points, frame, speed_scale):
        self.c = {k: v[frame] for k, v in points.items()}
        self.p = {k: v[frame - 1] for k, v in points.items()}
        self.k = speed_scale

    def move(self, j1, j2, j3, j4, threshold):
        velocity = self.c[j3] - self.c[j1] - (self.p[j3] - self.p[j1])
        direction = self.c[j2] - self.c[j1]
        return np.dot(velocity, direction) / np.linalg.norm(direction) * self.k > threshold

    def nmove(self, j1, j2, j3, j4, threshold):
        velocity = self.c[j4] - self.c[j1] - (self.p[j4] - self.p[j1])
        direction = np.cross(self.c[j3] - self.c[j1], self.c[j2] - self.c[j1])
        return np.dot(velocity, direction) / np.linalg.norm(direction) * self.k > threshold

    def plane(self, j1, j2, j3, j4, threshold):
        cross = np.cross(self.c[j3] - self.c[j1], self.c[j2] - self.c[j1])
        return np.dot(cross, self.c[j4] - self.c[j1]) / np.linalg.norm(cross) > threshold

    def nplane(self, j1, j2, j3, j4, threshold):
        normal = self.c[j2] - self.c[j1]
        return np.dot(normal, self.c[j4] - self.c[j3]) / np.linalg.norm(normal) > threshold

    def angle(self, j1, j2, j3, j4, range_deg):
        a, b = self.c[j2] - self.c[j1], self.c[j4] - self.c[j3]
        deg = np.degrees(np.arccos(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b))))
        return range_deg[0] < deg < range_deg[1]

    def fast(self, j, threshold):
        return np.linalg.norm(self.c[j] - self.p[j]) * self.k > threshold


def test_vectorized_relations_match_frame_by_frame_evaluation():
    from danceanyway.eval.features import _relation_list

    rng = np.random.default_rng(11)
    motion = standing_pose()[None] + np.cumsum(rng.normal(0, 0.04, size=(40, J, 3)), axis=0)
    points = smpl_points(motion)
    loop = np.array([[f() for f in _relation_list(OneFrameRelations(points, t, 20.0), SCALE)]
                     for t in range(1, len(motion))])
    np.testing.assert_array_equal(geometric_frames(motion, SCALE), loop)
    assert 0 < loop.mean() < 1  # the random motion exercises both outcomes
