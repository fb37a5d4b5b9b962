#!/usr/bin/env python3
"""Real frames for `ffvo bench --input`: T consecutive KITTI frames from a folder of PNGs (the
KITTI 07 clip in ../shared/data/real/), grey replicated to RGB, area-resized to W x H and
written as tensor 'frames' (T, 3, H, W) in [0, 1]. Used for the precision A/B runs of
docs/perf_attention.md (a trained network on synthetic patterns says little about real input).
numpy + OpenCV.

  python3 bench/kitti_frames.py IMAGE_DIR OUT.safetensors --frames 24 --width 224 --height 70
"""
import argparse
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "peers"))
from peer_common import save_f32  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("image_dir")
    ap.add_argument("out")
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--stride", type=int, default=1)
    ap.add_argument("--width", type=int, required=True)
    ap.add_argument("--height", type=int, required=True)
    args = ap.parse_args()
    if args.frames < 1 or args.stride < 1 or args.width < 1 or args.height < 1:
        sys.exit("--frames, --stride, --width and --height must be positive")
    names = sorted(n for n in os.listdir(args.image_dir) if n.lower().endswith(".png"))
    pick = names[args.first::args.stride][: args.frames]
    if len(pick) < args.frames:
        sys.exit(f"{args.image_dir}: {len(names)} PNG frames, {args.frames} asked from {args.first} "
                 f"with stride {args.stride}")
    out = np.empty((args.frames, 3, args.height, args.width), np.float32)
    for t, n in enumerate(pick):
        path = os.path.join(args.image_dir, n)
        img = cv2.imread(path, cv2.IMREAD_COLOR)
        if img is None:
            sys.exit(f"{path}: not a readable image")
        img = cv2.resize(img, (args.width, args.height), interpolation=cv2.INTER_AREA)
        out[t] = img[:, :, ::-1].transpose(2, 0, 1).astype(np.float32) / 255.0
    save_f32(args.out, {"frames": out})
    print(f"{args.out}: {args.frames} frames {pick[0]} .. {pick[-1]}, {args.width}x{args.height}")


if __name__ == "__main__":
    main()
