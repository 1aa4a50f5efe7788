"""The generation noise of the web app (web/generation/prng.ts), vectorized with numpy.

mulberry32 uniforms and Box–Muller normals, both values of each pair used in order and
the stream continued across calls, so that a seed gives the Python reference the same
noise, bit for bit, as the browser. mulberry32's state only advances by a constant
(state_n = seed + n · 0x6D2B79F5 mod 2³²), so a whole block of uniforms is one array
expression; the 32-bit products are exact in uint64 (only their low 32 bits are kept).
"""
from __future__ import annotations

import numpy as np

_M32 = np.uint64(0xFFFFFFFF)
_STEP = 0x6D2B79F5


def mulberry32(seed: int, start: int, count: int) -> np.ndarray:
    """Uniforms number start … start + count − 1 (0-based) of the stream of `seed`, float64 in [0, 1)."""
    n = np.arange(start + 1, start + count + 1, dtype=np.uint64)
    state = (np.uint64(seed & 0xFFFFFFFF) + n * np.uint64(_STEP)) & _M32
    t = ((state ^ (state >> np.uint64(15))) * (state | np.uint64(1))) & _M32
    t = t ^ ((t + (((t ^ (t >> np.uint64(7))) * (t | np.uint64(61))) & _M32)) & _M32)
    return ((t ^ (t >> np.uint64(14))) & _M32).astype(np.float64) / 4294967296.0


class GaussianNoise:
    """Standard normals in the order web/generation/prng.ts GaussianNoise.next() gives them."""

    def __init__(self, seed: int) -> None:
        self.seed = int(seed)
        self.used = 0  # uniforms consumed
        self.spare: float | None = None

    def array(self, shape: tuple[int, ...]) -> np.ndarray:
        count = int(np.prod(shape))
        head = [] if self.spare is None or count == 0 else [self.spare]
        if head:
            self.spare = None
        pairs = -(-(count - len(head)) // 2)
        u = mulberry32(self.seed, self.used, 2 * pairs).reshape(pairs, 2)
        self.used += 2 * pairs
        radius = np.sqrt(-2.0 * np.log(1.0 - u[:, 0]))
        angle = 2.0 * np.pi * u[:, 1]
        values = np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1).reshape(-1)
        out = np.concatenate([np.asarray(head, dtype=np.float64), values])
        if len(out) > count:
            self.spare = float(out[count])
        return out[:count].astype(np.float32).reshape(shape)
