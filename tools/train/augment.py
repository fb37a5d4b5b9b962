"""Clip augmentations that move synthetic training clips towards real dash-camera footage (issue 20 §2).

Two independent pieces, both drawn from the sampler's own numpy generator so a resumed run replays them:

* `warp_indices`: which frames a clip takes. The renderer's drives run at 3-15 m/s at 10 Hz with a
  fixed stride per clip, so the average step is a good guess and the decoder learned just that
  (docs/ablation.md: step-length correlation 0.22). A warped clip walks the sequence at a speed
  factor that starts anywhere in [0.4, 3.2] x and drifts inside the clip (log random walk), with
  steps rounded to whole frames: 0 (standing still), 1, 2, 3 ... So speeds range from standing still
  to highway (3 x 15 m/s) and accelerate inside a clip, and the only way to get the steps right is
  to read the image motion.
* `photometric`: what a real camera adds to a clean render, consistent along the clip where the
  camera would be (one white balance, one vignette) and varying per frame where it would not
  (auto-exposure drift, noise, JPEG): grey frames (KITTI odometry's image_0 is grey), exposure /
  gain / gamma, white balance, lens vignetting, sun glare, defocus or motion blur, sensor noise,
  JPEG artefacts. Geometry (depth, poses) is untouched: every change is per pixel or a blur of a
  pixel or two.
"""
import io

import numpy as np
from PIL import Image


def warp_indices(rng, n_frames, t_len, lo=0.4, hi=3.2, drift=0.18):
    """Frame indices of a speed-warped clip of t_len frames inside a sequence of n_frames."""
    factor = np.exp(rng.uniform(np.log(lo), np.log(hi)))
    steps = np.empty(t_len - 1)
    for k in range(t_len - 1):
        steps[k] = factor
        factor = float(np.clip(factor * np.exp(rng.normal(0.0, drift)), lo * 0.5, hi))
    if rng.random() < 0.1:             # standing still for a part of the clip
        a = int(rng.integers(0, t_len - 1))
        steps[a:a + int(rng.integers(1, t_len))] = 0.0
    pos = np.concatenate([[0.0], np.cumsum(steps)])
    span = pos[-1]
    if span > n_frames - 1:            # too fast for this sequence: slow the whole clip down
        pos *= (n_frames - 1) / span
        span = n_frames - 1
    start = rng.uniform(0.0, n_frames - 1 - span) if span < n_frames - 1 else 0.0
    return np.clip(np.round(start + pos).astype(np.int64), 0, n_frames - 1)


def _blur(img, rng):
    """Defocus (3-tap Gaussian both ways) or a short horizontal / vertical motion smear."""
    if rng.random() < 0.5:
        s = rng.uniform(0.4, 1.1)
        k = np.exp(-0.5 * (np.arange(-2, 3) / s) ** 2)
        k /= k.sum()
        for axis in (0, 1):
            pad = [(0, 0)] * 3
            pad[axis] = (2, 2)
            p = np.pad(img, pad, mode="edge")
            n = img.shape[axis]
            img = sum(k[i] * np.take(p, np.arange(i, i + n), axis=axis) for i in range(5))
        return img
    length = int(rng.integers(2, 4))
    axis = 1 if rng.random() < 0.7 else 0
    pad = [(0, 0)] * 3
    pad[axis] = (0, length - 1)
    p = np.pad(img, pad, mode="edge")
    n = img.shape[axis]
    return sum(np.take(p, np.arange(i, i + n), axis=axis) for i in range(length)) / length


def _jpeg(img_u8, quality):
    buf = io.BytesIO()
    Image.fromarray(img_u8).save(buf, format="JPEG", quality=int(quality))
    buf.seek(0)
    return np.asarray(Image.open(buf).convert("RGB"), dtype=np.uint8)


def photometric(rng, frames, grey_prob=0.4):
    """frames (T, H, W, 3) uint8 -> augmented (T, H, W, 3) uint8."""
    t_len, h, w, _ = frames.shape
    x = frames.astype(np.float32) / 255.0
    grey = rng.random() < grey_prob
    if grey:
        x = np.repeat((x @ np.array([0.299, 0.587, 0.114], np.float32))[..., None], 3, axis=-1)
    else:
        wb = np.exp(rng.normal(0.0, 0.07, 3)).astype(np.float32)
        x = x * (wb / wb.mean())
    gain = np.exp(rng.uniform(np.log(0.55), np.log(1.6)))
    drift = np.exp(np.clip(np.cumsum(rng.normal(0.0, 0.025, t_len)), -0.3, 0.3))
    x = x * (gain * drift).astype(np.float32)[:, None, None, None]
    gamma = rng.uniform(0.8, 1.25)
    x = np.clip(x, 0.0, 1.0) ** gamma
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    r2 = ((xx - (w - 1) / 2) / (w / 2)) ** 2 + ((yy - (h - 1) / 2) / (w / 2)) ** 2
    x = x * (1.0 - rng.uniform(0.0, 0.35) * r2 / r2.max())[None, :, :, None]
    if rng.random() < 0.15:            # sun glare: a bright blob drifting slowly across the clip
        cx, cy = rng.uniform(0, w), rng.uniform(-0.3 * h, 0.5 * h)
        vx = rng.normal(0.0, 0.01 * w)
        sig, amp = rng.uniform(0.08, 0.3) * w, rng.uniform(0.2, 0.6)
        for t in range(t_len):
            g = np.exp(-((xx - cx - vx * t) ** 2 + (yy - cy) ** 2) / (2 * sig * sig))
            x[t] = x[t] + amp * g[..., None]
    blur = rng.random() < 0.3
    noise = rng.uniform(0.0, 0.025)
    jpeg_q = rng.uniform(25, 90) if rng.random() < 0.3 else None
    out = np.empty(frames.shape, np.uint8)
    for t in range(t_len):
        f = _blur(x[t], rng) if blur else x[t]
        f = f + rng.normal(0.0, 1.0, f.shape[:2] + ((1,) if grey else (3,))).astype(np.float32) * \
            (noise * np.sqrt(np.clip(f, 0.02, 1.0)))
        u8 = np.clip(np.round(f * 255.0), 0, 255).astype(np.uint8)
        out[t] = _jpeg(u8, jpeg_q) if jpeg_q is not None else u8
    return out
