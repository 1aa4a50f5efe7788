"""Tempo scaling, tempo shift, seed diversity, window joins and the 2D camera, on test dancers.

The dancers here are small deterministic functions of the beats (not the networks), so
each measurement can be checked against what the dancer is known to do.
"""
import numpy as np
import pytest

from danceanyway.data.skeleton import JOINT_NAMES
from danceanyway.eval.camera import facing_direction, project_to_camera
from danceanyway.eval.sequences import Sequence
from danceanyway.eval.tempo import pick_songs
from danceanyway.eval.extras import (
    ExtrasConfig, cadence_change, discontinuity, seed_diversity, stretch_song, tempo_scaling,
)
from danceanyway.eval.generate import Dance, GenerationConfig
from danceanyway.eval.table import TableConfig, make_reference
from test_eval_features import standing_pose

FPS = 10.0


def swing(turns: np.ndarray, frames: int, amplitude: np.ndarray | float = 0.8) -> np.ndarray:
    """Forearms swing about the elbows and turn round at t = turns + ½ (speed minima at the turns)."""
    t = np.arange(frames, dtype=np.float64)
    turns = np.asarray(turns, dtype=np.float64) + 0.5
    if len(turns) < 2:
        turns = np.array([0.5, frames + 0.5])
    phase = np.interp(t, turns, np.arange(len(turns)),
                      left=(t[0] - turns[0]) / (turns[1] - turns[0]),
                      right=len(turns) - 1 + (t[-1] - turns[-1]) / (turns[-1] - turns[-2]))
    phase = np.where(t < turns[0], (t - turns[0]) / (turns[1] - turns[0]), phase)
    phase = np.where(t > turns[-1], len(turns) - 1 + (t - turns[-1]) / (turns[-1] - turns[-2]), phase)
    angle = amplitude * np.cos(np.pi * phase)
    motion = np.repeat(standing_pose()[None], frames, axis=0)
    c, s = np.cos(angle), np.sin(angle)
    for elbow, moving in ((4, (5, 6)), (13, (14, 15))):
        for joint in moving:
            rel = motion[:, joint] - motion[:, elbow]
            motion[:, joint, 1] = motion[:, elbow, 1] + c * rel[:, 1] - s * rel[:, 2]
            motion[:, joint, 2] = motion[:, elbow, 2] + s * rel[:, 1] + c * rel[:, 2]
    return motion


def joins(frames: int) -> list[int]:
    return [50 * k + 20 for k in range(1, frames) if 50 * k + 20 < frames]


class BeatDancer:
    """Turns round on every music beat; the noise seed sets the swing's amplitude."""

    def __init__(self, lag_frames: int = 0, seed_sensitive: bool = True):
        self.lag = lag_frames
        self.seed_sensitive = seed_sensitive

    def dance(self, audio, beat_frames, noise_seed, cfg=GenerationConfig()):
        frames = len(audio)
        amplitude = 0.5 + 0.1 * (noise_seed % 5) if self.seed_sensitive else 0.8
        motion = swing(np.asarray(beat_frames) + self.lag, frames, amplitude)
        if not cfg.seed_conditioning:  # each window starts from its own random offset
            rng = np.random.default_rng(noise_seed)
            for f in joins(frames):
                motion[f:, 3:7, 1] += rng.normal(0, 0.2)
                motion[f:, 12:16, 1] += rng.normal(0, 0.2)
        return Dance(motion, joins(frames))


class DeafDancer:
    """Swings every 6 frames whatever the music."""

    def dance(self, audio, beat_frames, noise_seed, cfg=GenerationConfig()):
        frames = len(audio)
        return Dance(swing(np.arange(0, frames, 6), frames), joins(frames))


def song(frames: int, period: float, start: float = 2.0):
    return np.random.default_rng(0).normal(size=(frames, 73)).astype(np.float32), \
        np.round(np.arange(start, frames, period)).astype(np.int64)


def test_stretch_song_keeps_features_and_beats_together():
    audio, beats = song(200, 5)
    fast, fast_beats = stretch_song(audio, beats, 1.25)
    slow, slow_beats = stretch_song(audio, beats, 0.8)
    assert len(fast) == 160 and len(slow) == 250
    np.testing.assert_array_equal(fast_beats, np.unique(np.round(beats / 1.25)))
    assert slow_beats.max() < len(slow) and len(slow_beats) == len(beats)


def test_motion_beat_rate_scales_with_tempo_for_a_beat_following_dancer():
    audio, beats = song(300, 6)
    follows = tempo_scaling(BeatDancer(), audio, beats, ExtrasConfig())
    deaf = tempo_scaling(DeafDancer(), audio, beats, ExtrasConfig())
    assert follows["exponent"] == pytest.approx(1.0, abs=0.1)
    assert abs(deaf["exponent"]) < 0.1
    rows = {r["factor"]: r for r in follows["rows"]}
    assert rows[1.25]["rateRatio"] == pytest.approx(1.25, rel=0.1) and rows[0.8]["rateRatio"] == pytest.approx(0.8, rel=0.1)


def test_tempo_scaling_dances_to_what_the_stretch_gives():
    """With a stretch (eval/tempo.py: SoX + the feature engine) the dancer gets its songs for
    every factor but 1, which stays the song as recorded."""
    audio, beats = song(300, 6)
    asked = []

    def stretch(factor):
        asked.append(factor)
        return stretch_song(audio, beats, factor)

    got = tempo_scaling(BeatDancer(), audio, beats, ExtrasConfig(), stretch=stretch)
    assert asked == [0.8, 1.25] and got["exponent"] == pytest.approx(1.0, abs=0.1)
    assert {r["factor"]: r["frames"] for r in got["rows"]} == {0.8: 375, 1.0: 300, 1.25: 240}


def test_tempo_songs_are_picked_one_per_genre_first():
    def seq(name, genre):
        return Sequence(name, np.zeros((1, 22, 3)), np.zeros((1, 3)), np.zeros((1, 73)), np.zeros(0, np.int64), genre)

    picked = pick_songs([seq("W1", "W"), seq("W2", "W"), seq("C1", "C"), seq("R1", "R"), seq("C2", "C")], 3)
    assert [s.name for s in picked] == ["W1", "C1", "R1"]
    assert [s.name for s in pick_songs([seq("W1", "W"), seq("W2", "W")], 3)] == ["W1", "W2"]


def jump_song(jump_s=30.0, before=5.0, after=3.75, seconds=60.0):
    first = np.arange(1.0, jump_s * FPS, before)
    second = np.arange(jump_s * FPS, seconds * FPS, after)
    beats = np.round(np.concatenate([first, second])).astype(np.int64)
    return np.zeros((int(seconds * FPS), 73), np.float32), beats


def test_cadence_change_is_found_at_the_tempo_jump():
    audio, beats = jump_song()
    result = cadence_change(BeatDancer().dance(audio, beats, 0).positions, 30.0, 160 / 120, ExtrasConfig())
    assert result["followed"] and abs(result["delaySeconds"]) <= 0.5
    assert result["rateRatio"] == pytest.approx(160 / 120, rel=0.1)


def test_a_late_or_deaf_dancer_does_not_follow_the_jump():
    audio, beats = jump_song()
    late = swing(np.concatenate([np.arange(1, 330, 5), np.arange(330, 600, 3.75)]), 600)  # switches 3 s late
    late_result = cadence_change(late, 30.0, 160 / 120, ExtrasConfig())
    assert late_result["delaySeconds"] == pytest.approx(3.0, abs=0.5) and not late_result["followed"]
    deaf = cadence_change(DeafDancer().dance(audio, beats, 0).positions, 30.0, 160 / 120, ExtrasConfig())
    assert not deaf["followed"]


def test_seed_diversity_is_zero_for_a_seed_blind_dancer_and_bas_holds():
    audio, beats = song(200, 6)
    reference = make_reference([swing(np.arange(0, 300, p), 300, a) for p, a in ((5, 0.5), (6, 0.7), (7, 0.9))],
                               TableConfig())
    blind = seed_diversity(BeatDancer(seed_sensitive=False), audio, beats, reference, ExtrasConfig())
    varied = seed_diversity(BeatDancer(), audio, beats, reference, ExtrasConfig())
    assert blind["divK"] == pytest.approx(0.0, abs=1e-9) and varied["divK"] > 0.01
    assert varied["basMin"] > 0.9 and len(varied["bas"]) == 5


def test_joins_jump_only_without_seed_conditioning():
    songs = [song(260, 6), song(210, 5)]
    result = discontinuity(BeatDancer(), songs, ExtrasConfig())
    assert result["withSeed"]["joins"] == 4 + 3
    assert result["withSeed"]["poseJumpRatio"] == pytest.approx(1.0, abs=0.5)
    assert result["withoutSeed"]["poseJumpRatio"] > 2 * result["withSeed"]["poseJumpRatio"]


def test_camera_faces_the_dancer():
    pose = standing_pose()
    np.testing.assert_allclose(facing_direction(pose), [0, 0, 1], atol=1e-9)  # toes point to +Z
    image = project_to_camera(pose[None])[0]
    root = JOINT_NAMES.index("spine")
    np.testing.assert_allclose(image[root], [0, 0], atol=1e-12)
    left, right = JOINT_NAMES.index("left_shoulder"), JOINT_NAMES.index("right_shoulder")
    assert image[left, 0] > 0 > image[right, 0]  # seen from the front: the dancer's left is image right
    np.testing.assert_allclose(image[JOINT_NAMES.index("head_a"), 1], 0.6, rtol=1e-9)  # same depth: metres
    closer = pose.copy()
    closer[:, 2] += 5.0  # five metres nearer the 10 m camera: twice as large
    assert project_to_camera(np.stack([pose, closer]))[1, JOINT_NAMES.index("head_a"), 1] == pytest.approx(1.2)
