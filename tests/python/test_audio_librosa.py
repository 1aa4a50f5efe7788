"""Our TypeScript audio analysis against librosa 0.11 on the same audio files.

Beats must agree with librosa.beat.beat_track (F-measure at +-70 ms, allowing the
double/half metrical level); MFCC, chroma CENS and onset strength must correlate with
librosa's (they are not defined identically: meyda's MFCC is log(mel+1) over 40 mel
bands, ours chroma is meyda's STFT chroma where librosa's CENS starts from a CQT).

Songs: the project's synthesized songs (public/songs), always; real recordings too when
DANCEANYWAY_AUDIO_DIR names a folder of mp3/wav/ogg/flac files (searched recursively),
e.g. DANCEANYWAY_AUDIO_DIR=../shared/data/dance-with-melody. The TypeScript side runs
once for all files (npm run features -- --batch).

Figures (librosa 0.11, 12:30 UTC 2026-12-14): on the 38 Dance-with-Melody recordings the
beat F-measure against librosa is 0.978 at the same metrical level and 0.986 allowing
double/half (36 songs >= 0.977; DANCE_W_11 0.925; DANCE_W_18 tracked at double tempo: 0.916); onset
strength r = 0.999-1.000; MFCC r 0.43-0.71 (mean 0.57); chroma CENS r mean 0.69.
tempo-jump is excluded from the beat comparison: librosa's single tempo cannot follow it.
"""

from __future__ import annotations

import json
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

import librosa
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
SR = 22050
HOP = 512
TOLERANCE_S = 0.07


def _audio_files() -> list[Path]:
    files = sorted((REPO / "public" / "songs").glob("*.mp3"))
    extra = os.environ.get("DANCEANYWAY_AUDIO_DIR")
    if extra:
        root = Path(extra)
        found = [p for ext in ("mp3", "wav", "ogg", "flac") for p in root.rglob(f"*.{ext}")]
        files += sorted(found)
    return files


def f_measure(estimated: np.ndarray, reference: np.ndarray, tol: float = TOLERANCE_S) -> float:
    """mir_eval-style beat F-measure (each reference beat matched at most once)."""
    if len(estimated) == 0 or len(reference) == 0:
        return float(len(estimated) == len(reference))
    hits, j = 0, 0
    for t in estimated:
        while j < len(reference) and reference[j] < t - tol:
            j += 1
        if j < len(reference) and abs(reference[j] - t) <= tol:
            hits += 1
            j += 1
    p, r = hits / len(estimated), hits / len(reference)
    return 0.0 if p + r == 0 else 2 * p * r / (p + r)


def metrical_variants(beats: np.ndarray) -> dict[str, list[np.ndarray]]:
    """The same beat sequence at its own, double and half metrical level."""
    double = np.sort(np.concatenate([beats, (beats[:-1] + beats[1:]) / 2])) if len(beats) > 1 else beats
    return {"same": [beats], "double": [double], "half": [beats[0::2], beats[1::2]]}


def best_level_f(ours: np.ndarray, theirs: np.ndarray) -> tuple[float, str]:
    best = (f_measure(ours, theirs), "same")
    for level, variants in metrical_variants(theirs).items():
        for v in variants:
            best = max(best, (f_measure(ours, v), level))
    return best


def pearson(a: np.ndarray, b: np.ndarray) -> float:
    a = a - a.mean()
    b = b - b.mean()
    denom = np.sqrt((a * a).sum() * (b * b).sum())
    return float((a * b).sum() / denom) if denom > 0 else 0.0


@dataclass
class Comparison:
    name: str
    beats_f_same: float
    beats_f_best: float
    best_level: str
    tempo_ours: float
    tempo_librosa: float
    mfcc_corr: float
    chroma_corr: float
    chroma_profile_corr: float
    onset_corr: float
    tempo_changes: bool


def _tempo_changes(path: Path) -> bool:
    """True for a project song whose ground truth has several tempo segments."""
    truth = path.with_name(f"{path.stem}.beats.json")
    return truth.exists() and len(json.loads(truth.read_text())["bpmSegments"]) > 1


@pytest.fixture(scope="module")
def comparisons(tmp_path_factory: pytest.TempPathFactory) -> list[Comparison]:
    files = _audio_files()
    out = tmp_path_factory.mktemp("features")
    listing = out / "list.tsv"
    listing.write_text("".join(f"{f}\t{out / str(i)}\n" for i, f in enumerate(files)))
    subprocess.run(
        ["npx", "tsx", "web/cli/features.ts", "--batch", str(listing)],
        cwd=REPO, check=True, timeout=1800, stdout=subprocess.DEVNULL,
    )
    results = []
    for i, path in enumerate(files):
        meta = json.loads((out / str(i) / "features.json").read_text())
        ours = np.fromfile(out / str(i) / "analysis.f32", dtype="<f4").reshape(meta["analysisFrames"], 73)
        y, _ = librosa.load(path, sr=SR, mono=True)
        tempo, beat_frames = librosa.beat.beat_track(y=y, sr=SR, hop_length=HOP)
        theirs_beats = librosa.frames_to_time(beat_frames, sr=SR, hop_length=HOP)
        our_beats = np.asarray(meta["beatTimesSeconds"])
        mfcc = librosa.feature.mfcc(y=y, sr=SR, n_mfcc=20, n_fft=2048, hop_length=HOP)
        cens = librosa.feature.chroma_cens(y=y, sr=SR, hop_length=HOP)
        onset = librosa.onset.onset_strength(y=y, sr=SR, hop_length=HOP)
        n = min(ours.shape[0], mfcc.shape[1], cens.shape[1], onset.shape[0])
        # Per-coefficient correlation over time, averaged over coefficients 1..19 (c0 is loudness in both).
        mfcc_corr = float(np.mean([pearson(ours[:n, k], mfcc[k, :n]) for k in range(1, 20)]))
        chroma_corr = pearson(ours[:n, 60:72].ravel(), cens[:, :n].T.ravel())
        # The song's pitch-class profile (time-averaged chroma): robust to the two chroma definitions.
        chroma_profile_corr = pearson(ours[:n, 60:72].mean(axis=0), cens[:, :n].mean(axis=1))
        onset_corr = pearson(ours[:n, 72], onset[:n])
        f_same = f_measure(our_beats, theirs_beats)
        f_best, level = best_level_f(our_beats, theirs_beats)
        results.append(
            Comparison(path.stem if path.parent.name == "songs" else path.parent.name, f_same, f_best, level,
                       float(meta["tempoBpm"]), float(np.atleast_1d(tempo)[0]), mfcc_corr, chroma_corr, chroma_profile_corr, onset_corr,
                       _tempo_changes(path))
        )
    print("\nname            F(same)  F(best level)  tempo ours/librosa   r(MFCC)  r(CENS)  r(profile)  r(onset)")
    for c in results:
        print(f"{c.name:15s} {c.beats_f_same:6.3f}  {c.beats_f_best:6.3f} {c.best_level:6s}  {c.tempo_ours:7.2f}/{c.tempo_librosa:7.2f}"
              f"   {c.mfcc_corr:6.3f}   {c.chroma_corr:6.3f}   {c.chroma_profile_corr:6.3f}     {c.onset_corr:6.3f}")
    if len(results) > 1:
        means = [np.mean([getattr(c, k) for c in results]) for k in
                 ("beats_f_same", "beats_f_best", "mfcc_corr", "chroma_corr", "chroma_profile_corr", "onset_corr")]
        print(f"{'mean':15s} {means[0]:6.3f}  {means[1]:6.3f}{'':27s}{means[2]:6.3f}   {means[3]:6.3f}   {means[4]:6.3f}     {means[5]:6.3f}")
    return results


def test_beats_agree_with_librosa(comparisons: list[Comparison]) -> None:
    # librosa's beat_track assumes one global tempo, so it cannot follow tempo-jump's change
    # (ours does: tests/unit/audio/beats.test.ts checks it against the exact ground truth).
    steady = [c for c in comparisons if not c.tempo_changes]
    for c in steady:
        assert c.beats_f_best >= 0.8, f"{c.name}: beat F vs librosa {c.beats_f_best:.3f} (best level {c.best_level})"
    assert np.mean([c.beats_f_best for c in steady]) >= 0.9


def test_onset_strength_matches_librosa(comparisons: list[Comparison]) -> None:
    # Same definition (librosa's), different resampler and padding: r is 0.999-1.000.
    for c in comparisons:
        assert c.onset_corr >= 0.99, f"{c.name}: onset strength correlation {c.onset_corr:.3f}"


def test_mfcc_and_chroma_correlate_with_librosa(comparisons: list[Comparison]) -> None:
    # Not the same features (see the module docstring), so the bounds are sanity bounds set
    # below what 38 Dance-with-Melody recordings and the project songs give (MFCC r 0.43-0.71,
    # mean 0.57; CENS r mean 0.69, profile r mean 0.78, one song's chroma near 0).
    for c in comparisons:
        assert c.mfcc_corr >= 0.4, f"{c.name}: MFCC correlation {c.mfcc_corr:.3f}"
    assert np.mean([c.mfcc_corr for c in comparisons]) >= 0.45
    assert np.mean([c.chroma_corr for c in comparisons]) >= 0.5
    assert np.mean([c.chroma_profile_corr for c in comparisons]) >= 0.4
