"""Canonical skeleton: tree structure, sides, mirroring and pose round trips."""
import numpy as np
import pytest

from danceanyway.data import skeleton as sk
from danceanyway.data.checks import side_check
from data_synth import TEMPLATE_CM


def test_parent_list_is_a_tree_rooted_at_spine_in_index_order():
    assert len(sk.JOINT_NAMES) == len(sk.PARENTS) == 23
    assert sk.PARENTS[sk.ROOT_JOINT] == -1 and sk.JOINT_NAMES[sk.ROOT_JOINT] == "spine"
    assert [j for j, p in enumerate(sk.PARENTS) if p < 0] == [2]
    for joint, parent in enumerate(sk.PARENTS):
        if parent >= 0 and parent != sk.ROOT_JOINT:
            assert parent < joint, f"{sk.JOINT_NAMES[joint]} comes before its parent"
    assert sk.BONE_CHILDREN == tuple(j for j in range(23) if j != 2)


def test_left_right_pairs_match_names_and_cover_every_sided_joint():
    paired = {j for pair in sk.LEFT_RIGHT for j in pair}
    for left, right in sk.LEFT_RIGHT:
        a, b = sk.JOINT_NAMES[left], sk.JOINT_NAMES[right]
        assert (a.replace("left", "right") == b) or (a, b) == ("head_b", "head_a")
    sided = {j for j, n in enumerate(sk.JOINT_NAMES) if n.startswith(("left_", "right_"))}
    assert sided <= paired
    perm = sk.mirror_permutation()
    assert (perm[perm] == np.arange(23)).all()
    for j, p in enumerate(sk.PARENTS):  # mirroring maps the tree onto itself
        if p >= 0:
            assert sk.PARENTS[perm[j]] == perm[p]


def test_unit_bones_and_forward_kinematics_round_trip():
    rng = np.random.default_rng(1)
    positions = TEMPLATE_CM[None] / 100 + rng.normal(scale=0.02, size=(5, 23, 3))
    bones = sk.unit_bones(positions)
    assert bones.shape == (5, 22, 3)
    np.testing.assert_allclose(np.linalg.norm(bones, axis=-1), 1.0, rtol=1e-12)
    lengths = sk.bone_lengths(positions)
    rebuilt = np.stack([sk.forward_kinematics(bones[i], lengths[i], positions[i, 2]) for i in range(5)])
    np.testing.assert_allclose(rebuilt, positions, atol=1e-12)


def test_zero_length_bone_is_reported_by_name():
    positions = TEMPLATE_CM[None] / 100
    positions = positions.copy()
    positions[0, 4] = positions[0, 3]
    with pytest.raises(ValueError, match="right_shoulder→right_elbow"):
        sk.unit_bones(positions)


def test_mirror_negates_x_swaps_sides_and_is_an_involution():
    positions = TEMPLATE_CM[None] / 100 + np.array([0.3, 0.0, -0.2])
    mirrored = sk.mirror_positions(positions)
    np.testing.assert_allclose(sk.mirror_positions(mirrored), positions)
    right_shoulder, left_shoulder = 3, 12
    np.testing.assert_allclose(mirrored[0, left_shoulder], positions[0, right_shoulder] * [-1, 1, 1])
    np.testing.assert_allclose(mirrored[0, 2], positions[0, 2] * [-1, 1, 1])


def test_skeleton_dict_carries_lengths_and_rejects_wrong_shape():
    d = sk.skeleton_dict(np.full(22, 0.25))
    assert d["names"][21] == "left_hand_extra" and d["boneChildren"][0] == 0 and len(d["boneLengths"]) == 22
    with pytest.raises(ValueError, match="expected shape"):
        sk.skeleton_dict(np.ones(23))


def test_reference_lengths_give_a_standing_figure_of_human_height():
    lengths = np.asarray(sk.REFERENCE_BONE_LENGTHS_M)
    assert lengths.shape == (sk.NUM_BONES,) and (lengths > 0.05).all()
    standing = sk.unit_bones(TEMPLATE_CM[None].astype(np.float64))[0]
    pose = sk.forward_kinematics(standing, lengths, np.zeros(3))
    height = pose[:, 1].max() - pose[:, 1].min()
    assert 1.3 < height < 2.0


def test_mirrored_dancer_is_still_anatomically_named_and_a_swap_is_caught():
    positions = TEMPLATE_CM[None] / 100 + np.zeros((4, 1, 1))
    assert side_check(sk.mirror_positions(positions))["toeForward"] == 1.0
    assert side_check(sk.mirror_positions(positions))["headLeftCm"] == side_check(positions)["headLeftCm"] > 0
    swapped_names = positions[:, sk.mirror_permutation()]  # the dataset's own labels: sides exchanged
    assert side_check(swapped_names)["toeForward"] == 0.0
