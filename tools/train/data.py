"""Training data: KITTI-like synthetic sequences (written by `ffvo synth`), and random clips for smoke runs.

Sequence layout (one folder per sequence):
  image_2/NNNNNN.png  RGB8            calib.txt  KITTI style, line "P2: fx 0 cx 0 0 fy cy 0 0 0 1 0"
  depth/NNNNNN.png    16-bit, m*256   (0 = invalid or sky)          (P0 accepted when P2 is missing)
  sky/NNNNNN.png      8-bit, 255=sky  poses.txt  one 3x4 camera-to-world matrix per line (row-major)
Pixel centres are at integer coordinates (OpenCV), camera axes x right, y down, z forward.

Each frame is resized once to the training size and cached in memory (and in a .npz next to the
training checkpoints, so a resumed run does not decode PNGs again). Ground-truth local points are
built from the depth of the nearest source pixel and that pixel's exact ray, so they stay exact 3-D
points of the scene.
"""
import glob
import os
import zlib

import numpy as np
import torch

from augment import photometric, warp_indices

try:
    from PIL import Image
except ImportError as e:  # pragma: no cover - Debian: apt-get install -y python3-pil
    raise SystemExit(f"tools/train needs PIL (apt-get install -y python3-pil): {e}")


class DataError(RuntimeError):
    pass


def read_calib(path):
    rows = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if ":" not in line:
                continue
            key, vals = line.split(":", 1)
            try:
                rows[key.strip()] = [float(v) for v in vals.split()]
            except ValueError:
                raise DataError(f"{path}:{n}: non-numeric value in calibration line")
    p = rows.get("P2") or rows.get("P0")
    if p is None or len(p) != 12:
        raise DataError(f"{path}: no 12-value P2 (or P0) line")
    return p[0], p[5], p[2], p[6]  # fx, fy, cx, cy


def read_poses(path):
    out = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            v = line.split()
            if len(v) != 12:
                raise DataError(f"{path}:{n}: expected 12 values, got {len(v)}")
            m = np.eye(4)
            m[:3, :4] = np.array([float(x) for x in v]).reshape(3, 4)
            out.append(m)
    return np.stack(out)


def _load_png(path, mode=None):
    if not os.path.isfile(path):
        raise DataError(f"{path}: missing")
    try:
        im = Image.open(path)
        im.load()
    except OSError as e:
        raise DataError(f"{path}: cannot decode PNG: {e}")
    return im.convert(mode) if mode else im


class Sequence:
    """One sequence resized to (height, width): uint8 images, float32 local points, masks, poses."""

    def __init__(self, root, height, width, cache_dir=None):
        self.root = root
        self.name = os.path.basename(os.path.normpath(root))
        # The cache name includes a hash of the folder path: synth_train/seq_000 != synth_test/seq_000.
        tag = zlib.crc32(os.path.abspath(root).encode()) & 0xFFFFFFFF
        cache = os.path.join(cache_dir, f"{self.name}_{tag:08x}_{width}x{height}.npz") if cache_dir else None
        if cache and os.path.isfile(cache):
            z = np.load(cache)
            self.images, self.points, self.valid, self.sky, self.poses = (
                z["images"], z["points"], z["valid"], z["sky"], z["poses"])
            return
        frames = sorted(glob.glob(os.path.join(root, "image_2", "*.png")))
        if not frames:
            raise DataError(f"{root}: no image_2/*.png")
        self.poses = read_poses(os.path.join(root, "poses.txt"))
        if len(self.poses) < len(frames):
            raise DataError(f"{root}/poses.txt: {len(self.poses)} poses for {len(frames)} images")
        self.poses = self.poses[:len(frames)]
        fx, fy, cx, cy = read_calib(os.path.join(root, "calib.txt"))
        imgs, pts, valid, sky = [], [], [], []
        for fpath in frames:
            stem = os.path.splitext(os.path.basename(fpath))[0]
            rgb = _load_png(fpath, "RGB")
            w0, h0 = rgb.size
            imgs.append(np.asarray(rgb.resize((width, height), Image.BILINEAR), dtype=np.uint8))
            # Nearest source pixel of each target pixel centre.
            us = np.clip(np.round((np.arange(width) + 0.5) * w0 / width - 0.5), 0, w0 - 1).astype(int)
            vs = np.clip(np.round((np.arange(height) + 0.5) * h0 / height - 0.5), 0, h0 - 1).astype(int)
            dimg = _load_png(os.path.join(root, "depth", stem + ".png"))
            d = np.asarray(dimg, dtype=np.float64)
            if d.shape != (h0, w0):
                raise DataError(f"{root}/depth/{stem}.png: size {d.shape[::-1]} != image {w0}x{h0}")
            d = d[vs][:, us] / 256.0
            s = np.asarray(_load_png(os.path.join(root, "sky", stem + ".png"), "L"))[vs][:, us] > 127
            ray_x = (us[None, :] - cx) / fx
            ray_y = (vs[:, None] - cy) / fy
            p = np.stack([ray_x * d, np.broadcast_to(ray_y, d.shape) * d, d], axis=-1)
            pts.append(p.astype(np.float32))
            valid.append(d > 0)
            sky.append(s & ~(d > 0))
        self.images, self.points = np.stack(imgs), np.stack(pts)
        self.valid, self.sky = np.stack(valid), np.stack(sky)
        if cache:
            os.makedirs(cache_dir, exist_ok=True)
            tmp = cache + ".tmp.npz"
            np.savez(tmp, images=self.images, points=self.points, valid=self.valid, sky=self.sky,
                     poses=self.poses)
            os.replace(tmp, cache)

    def __len__(self):
        return len(self.images)


def find_sequences(root):
    """Complete sequence folders under root (`ffvo synth` writes NAME.partial and renames when done)."""
    seqs = sorted(d for d in glob.glob(os.path.join(root, "*"))
                  if os.path.isdir(os.path.join(d, "image_2")) and not d.endswith(".partial")
                  and os.path.isfile(os.path.join(d, "poses.txt")))
    if not seqs:
        raise DataError(f"{root}: no sequence folders (with image_2/) found")
    return seqs


class ClipSampler:
    """Random clips of T frames with a random stride; optionally played backwards, speed-warped
    (a share warp_prob of the clips, augment.warp_indices) and photometrically augmented (a share
    photo_prob, augment.photometric)."""

    def __init__(self, sequences, t_len, max_stride=2, seed=0, reverse_prob=0.0, warp_prob=0.0,
                 photo_prob=0.0):
        self.seqs = [s for s in sequences if len(s) >= t_len]
        if not self.seqs:
            raise DataError(f"no sequence has >= {t_len} frames")
        self.t_len, self.max_stride, self.reverse_prob = t_len, max_stride, reverse_prob
        self.warp_prob, self.photo_prob = warp_prob, photo_prob
        self.rng = np.random.default_rng(seed)

    def add(self, seq):
        if len(seq) >= self.t_len:
            self.seqs.append(seq)

    def sample(self, batch):
        out = {k: [] for k in ("imgs", "points", "valid", "sky", "poses")}
        for _ in range(batch):
            s = self.seqs[self.rng.integers(len(self.seqs))]
            # The draws of the original sampler come first and unconditionally, so that with both
            # probabilities at 0 a seed gives the same clips as before augmentation existed.
            stride = int(self.rng.integers(1, self.max_stride + 1))
            while stride > 1 and (self.t_len - 1) * stride >= len(s):
                stride -= 1
            start = int(self.rng.integers(0, len(s) - (self.t_len - 1) * stride))
            idx = start + stride * np.arange(self.t_len)
            if self.warp_prob > 0 and self.rng.random() < self.warp_prob:
                idx = warp_indices(self.rng, len(s), self.t_len)
            if self.rng.random() < self.reverse_prob:
                idx = idx[::-1].copy()
            imgs = s.images[idx]
            if self.photo_prob > 0 and self.rng.random() < self.photo_prob:
                imgs = photometric(self.rng, imgs)
            out["imgs"].append(torch.from_numpy(np.ascontiguousarray(imgs)).permute(0, 3, 1, 2).float() / 255.0)
            out["points"].append(torch.from_numpy(s.points[idx]))
            out["valid"].append(torch.from_numpy(s.valid[idx]))
            out["sky"].append(torch.from_numpy(s.sky[idx]))
            out["poses"].append(torch.from_numpy(s.poses[idx]).float())
        return {k: torch.stack(v) for k, v in out.items()}


class RandomClips:
    """Random tensors with a consistent geometry (smoke runs when no synthetic data exists yet):
    a plane-and-wall scene seen by a camera moving forward with small random turns."""

    def __init__(self, t_len, height, width, seed=0):
        self.t_len, self.h, self.w = t_len, height, width
        self.g = torch.Generator().manual_seed(seed)

    def sample(self, batch):
        t, h, w = self.t_len, self.h, self.w
        f = 0.9 * w
        v, u = torch.meshgrid(torch.arange(h, dtype=torch.float32), torch.arange(w, dtype=torch.float32),
                              indexing="ij")
        ray = torch.stack([(u - w / 2) / f, (v - h / 2) / f, torch.ones_like(u)], -1)
        depth = torch.where(ray[..., 1] > 0.02, 1.5 / ray[..., 1].clamp_min(0.02), torch.zeros_like(u))
        depth = depth.clamp(max=40.0)
        sky = depth == 0
        poses = torch.eye(4).repeat(batch, t, 1, 1)
        yaw = torch.cumsum(torch.randn(batch, t, generator=self.g) * 0.02, dim=1)
        poses[..., 0, 0], poses[..., 0, 2] = torch.cos(yaw), torch.sin(yaw)
        poses[..., 2, 0], poses[..., 2, 2] = -torch.sin(yaw), torch.cos(yaw)
        poses[..., 2, 3] = torch.arange(t, dtype=torch.float32) * 0.8
        pts = (ray * depth[..., None]).expand(batch, t, h, w, 3).clone()
        imgs = torch.rand(batch, t, 3, h, w, generator=self.g)
        return {"imgs": imgs, "points": pts, "valid": (depth > 0).expand(batch, t, h, w).clone(),
                "sky": sky.expand(batch, t, h, w).clone(), "poses": poses}
