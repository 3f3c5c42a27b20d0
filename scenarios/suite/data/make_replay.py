"""Writes `reach_tremor.csv`, the suite's "recorded-looking" hand (replay_hand.toml).

It is synthetic, not a recording: no human data was available. How it was made:

1. A planned path of two minimum-jerk segments (Flash and Hogan 1985: position
   p(τ) = p0 + (p1 − p0)(10τ³ − 15τ⁴ + 6τ⁵), τ = t/T, the smooth bell-shaped speed profile of
   reaching movements): a reach from the start (0.06, 0.205) m onto the wall y = 0.225 m, aimed
   5 mm beyond it at (0.085, 0.230) m over 0.9 s; a 0.2 s pause; a slide along the wall to
   (0.165, 0.230) m over 2.4 s; then the hand holds still until 4 s.
2. Tremor added to x and y: 1/f ("pink") noise, white Gaussian noise shaped in the frequency
   domain by 1/√f between 0.5 and 15 Hz (power ∝ 1/f), scaled to 0.3 mm RMS per axis, plus a
   weak physiological tremor: a 9 Hz oscillation of 0.05 mm amplitude with a slowly drifting
   phase. Both from numpy's default_rng(SEED).
3. Sampled at 200 Hz (a typical motion-capture rate) and rounded to 1 µm, like a recording.

Rerun `python scenarios/suite/data/make_replay.py` to reproduce the file byte for byte.
"""

from __future__ import annotations

import pathlib

import numpy as np

SEED = 11
RATE_HZ = 200.0
DURATION_S = 4.0
START_M = (0.06, 0.205)
REACH_TARGET_M = (0.085, 0.230)
SLIDE_TARGET_M = (0.165, 0.230)
REACH_S, PAUSE_S, SLIDE_S = 0.9, 0.2, 2.4
PINK_RMS_M = 3e-4
PINK_BAND_HZ = (0.5, 15.0)
TREMOR_HZ, TREMOR_AMPLITUDE_M = 9.0, 5e-5


def minimum_jerk(t, t0, duration, p0, p1):
    tau = np.clip((t - t0) / duration, 0.0, 1.0)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    return np.asarray(p0)[None, :] + s[:, None] * (np.asarray(p1) - np.asarray(p0))[None, :]


def pink_noise(rng, n, rate_hz, band_hz, rms):
    white = rng.normal(size=(2, n))
    spectrum = np.fft.rfft(white, axis=1)
    f = np.fft.rfftfreq(n, 1.0 / rate_hz)
    shape = np.zeros_like(f)
    inside = (f >= band_hz[0]) & (f <= band_hz[1])
    shape[inside] = 1.0 / np.sqrt(f[inside])
    noise = np.fft.irfft(spectrum * shape, n=n, axis=1)
    noise -= noise.mean(axis=1, keepdims=True)
    return (noise / noise.std(axis=1, keepdims=True) * rms).T


def make(seed: int = SEED) -> np.ndarray:
    """Rows (t_s, x_m, y_m)."""
    rng = np.random.default_rng(seed)
    n = int(round(DURATION_S * RATE_HZ)) + 1
    t = np.arange(n) / RATE_HZ
    reach = minimum_jerk(t, 0.0, REACH_S, START_M, REACH_TARGET_M)
    slide = minimum_jerk(t, REACH_S + PAUSE_S, SLIDE_S, REACH_TARGET_M, SLIDE_TARGET_M)
    path = reach + slide - np.asarray(REACH_TARGET_M)[None, :]
    drift = np.cumsum(rng.normal(scale=0.05, size=(n, 2)), axis=0)  # phase random walk, rad
    tremor = TREMOR_AMPLITUDE_M * np.sin(2 * np.pi * TREMOR_HZ * t[:, None] + drift)
    path = path + pink_noise(rng, n, RATE_HZ, PINK_BAND_HZ, PINK_RMS_M) + tremor
    # Fade the tremor in over the first 0.1 s so the path starts at the start point.
    fade = np.clip(t / 0.1, 0.0, 1.0)[:, None]
    path = np.asarray(START_M)[None, :] * (1 - fade) + path * fade
    return np.column_stack((t, np.round(path, 6)))


def main() -> None:
    out = pathlib.Path(__file__).with_name("reach_tremor.csv")
    rows = make()
    lines = ["# Synthetic recorded-looking hand path for replay_hand.toml; made by make_replay.py "
             f"(seed {SEED}): minimum-jerk reach and slide plus 1/f tremor. Not human data.",
             "t_s, x_m, y_m"]
    lines += [f"{t:.3f}, {x:.6f}, {y:.6f}" for t, x, y in rows]
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"wrote {out} ({len(rows)} rows)")


if __name__ == "__main__":
    main()
