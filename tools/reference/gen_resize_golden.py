#!/usr/bin/python3
"""Golden outputs for the runtime's resize kernels (tests/runtime/test_resize.cpp).

Writes tests/data/runtime/resize_golden.bin:
  torch F.interpolate(mode=bicubic|bilinear, antialias=True, align_corners=False) of small
  deterministic grids, and PIL Image.resize(LANCZOS) of deterministic RGB8 images.
The inputs come from a integer hash that the C++ test recomputes exactly, so only outputs are
stored. Record layout (little-endian): int32 kind (0 = aa float, 1 = PIL lanczos), int32 filter
(0 bilinear, 1 bicubic; -1 for PIL), int32 h_in, w_in, channels, h_out, w_out, then the output:
float32 [h_out][w_out][channels] (kind 0) or uint8 [h_out][w_out][3] (kind 1).
Run with Debian's /usr/bin/python3 (torch 1.13, python3-pil).
"""
import struct
import sys

import numpy as np
import torch
import torch.nn.functional as F
from PIL import Image


def hash_u32(i):
    # Must match the C++ test: x = (i * 2654435761 + 12345) mod 2^32, xorshift mix.
    x = (i.astype(np.uint64) * np.uint64(2654435761) + np.uint64(12345)) & np.uint64(0xFFFFFFFF)
    x ^= x >> np.uint64(15)
    x = (x * np.uint64(0x2C1B3C6D)) & np.uint64(0xFFFFFFFF)
    x ^= x >> np.uint64(12)
    return x


def float_grid(h, w, c):
    i = np.arange(h * w * c, dtype=np.uint64)
    v = hash_u32(i).astype(np.float64) / 4294967296.0 - 0.5
    return v.astype(np.float32).reshape(h, w, c)


def rgb_image(h, w):
    i = np.arange(h * w * 3, dtype=np.uint64)
    return (hash_u32(i) >> np.uint64(24)).astype(np.uint8).reshape(h, w, 3)


def main(out_path):
    records = []
    aa_cases = [
        (1, 37, 37, 2, 19, 66), (1, 37, 37, 2, 11, 37), (1, 37, 37, 2, 5, 7),
        (1, 37, 37, 2, 40, 50), (1, 37, 37, 2, 27, 36), (1, 37, 37, 2, 37, 37),
        (0, 37, 37, 2, 19, 66), (0, 31, 45, 3, 14, 28), (0, 20, 13, 1, 41, 9),
    ]
    for filt, hi, wi, c, ho, wo in aa_cases:
        g = float_grid(hi, wi, c)
        t = torch.from_numpy(g).permute(2, 0, 1)[None]
        mode = "bicubic" if filt == 1 else "bilinear"
        y = F.interpolate(t, size=(ho, wo), mode=mode, antialias=True, align_corners=False)
        y = y[0].permute(1, 2, 0).contiguous().numpy().astype("<f4")
        records.append(struct.pack("<7i", 0, filt, hi, wi, c, ho, wo) + y.tobytes())
    pil_cases = [(97, 131, 48, 64), (97, 131, 120, 140), (97, 131, 97, 50), (97, 131, 40, 131),
                 (97, 131, 37, 51), (47, 155, 33, 115), (5, 3, 17, 11)]
    for hi, wi, ho, wo in pil_cases:
        img = Image.fromarray(rgb_image(hi, wi), "RGB")
        y = np.asarray(img.resize((wo, ho), Image.LANCZOS), dtype=np.uint8)
        records.append(struct.pack("<7i", 1, -1, hi, wi, 3, ho, wo) + y.tobytes())
    with open(out_path, "wb") as f:
        for r in records:
            f.write(r)
    print(f"wrote {len(records)} records to {out_path} (torch {torch.__version__}, "
          f"Pillow {Image.__version__})")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "tests/data/runtime/resize_golden.bin")
