"""librosa doing what bench/audio.bench.ts times our analysis doing, for comparison.

Reads a WAV path on argv, loads it once (at its own rate), prints "ready", then for every
"run" line on stdin resamples to 22050 Hz and computes MFCC (20), chroma CENS and
beat_track, printing "done <seconds>". Kept alive between runs so that Python's and
librosa's start-up (seconds) are not timed.
"""

import sys
import time

import librosa
import soundfile


def main() -> None:
    y, sr = soundfile.read(sys.argv[1], dtype="float32", always_2d=True)
    mono = y.mean(axis=1)
    # Warm-up: numba compiles the beat tracker on first use.
    short = librosa.resample(mono[: sr * 10], orig_sr=sr, target_sr=22050)
    librosa.beat.beat_track(y=short, sr=22050)
    librosa.feature.chroma_cens(y=short, sr=22050)
    print("ready", flush=True)
    for line in sys.stdin:
        if line.strip() != "run":
            break
        start = time.perf_counter()
        x = librosa.resample(mono, orig_sr=sr, target_sr=22050)
        librosa.feature.mfcc(y=x, sr=22050, n_mfcc=20)
        librosa.feature.chroma_cens(y=x, sr=22050)
        librosa.beat.beat_track(y=x, sr=22050)
        print(f"done {time.perf_counter() - start:.6f}", flush=True)


if __name__ == "__main__":
    main()
