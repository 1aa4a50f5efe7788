"""eval/phase.py: a burst at fixed window frames stands out; evenly spread motion does not."""
import numpy as np

from danceanyway.eval.phase import MAX_PHASE_RATIO, window_phase


def _walk(frames: int, hop: int, burst_at: int | None = None, joints: int = 23) -> np.ndarray:
    rng = np.random.default_rng(0)
    steps = rng.normal(0.0, 0.02, (frames, joints, 3))
    if burst_at is not None:
        steps[np.arange(frames) % hop == burst_at] *= 8.0
    return np.cumsum(steps, axis=0)


def test_a_burst_locked_to_the_hop_is_found_and_fails():
    hop = 50
    result = window_phase([_walk(400, hop, burst_at=36), _walk(300, hop, burst_at=36)], hop)
    assert result["worstPhase"] == 36 and result["ratio"] > 5 and not result["pass"]
    assert result["rootRelative"]["worstPhase"] == 36
    assert len(result["profile"]) == hop


def test_even_motion_passes_and_short_dances_give_no_ratio():
    hop = 50
    even = window_phase([_walk(600, hop), _walk(450, hop)], hop)
    assert even["ratio"] < MAX_PHASE_RATIO and even["pass"]
    short = window_phase([_walk(40, hop)], hop)
    assert short["ratio"] is None and not short["pass"]
