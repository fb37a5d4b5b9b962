#!/usr/bin/python3
"""Run the reference on real frames (e.g. with a trained checkpoint) and write its outputs, so the C++
engine can be compared on the same input.

  /usr/bin/python3 tools/reference/run_reference.py --model models/train_ckpt/ffvo_small.safetensors \
      --images out/synth_test/seq_000/image_2 --frames 12 --size 224x70 --out /tmp/ref_out.safetensors \
      [--stages] [--poses-txt /tmp/ffvo_poses.txt]

Frames: the first --frames PNG/JPEG files of --images in sorted order, resized with PIL bilinear to
--size (WxH, multiples of the patch size) unless they already have it. Output tensors: imgs (1,N,3,H,W),
local_points, points, conf, camera_poses, and ffvo_poses / aux when the model has a pose decoder; with
--stages also every stage (names: docs/reference.md section 4). --poses-txt writes KITTI 3x4 lines of
the FFVO poses (pi3's camera head when there is no pose decoder).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import numpy as np  # noqa: E402
import torch  # noqa: E402

from checkpoint import load_model  # noqa: E402
from safetensors_io import save_file  # noqa: E402


def load_frames(folder, n, width, height):
    from PIL import Image
    names = sorted(f for f in os.listdir(folder) if f.lower().endswith((".png", ".jpg", ".jpeg")))
    if len(names) < n:
        raise SystemExit(f"{folder}: {len(names)} images, {n} requested")
    out = []
    for f in names[:n]:
        im = Image.open(os.path.join(folder, f)).convert("RGB")
        if im.size != (width, height):
            im = im.resize((width, height), Image.BILINEAR)
        out.append(torch.from_numpy(np.asarray(im, dtype=np.uint8).copy()).permute(2, 0, 1).float() / 255.0)
    return torch.stack(out)[None]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--model", required=True)
    ap.add_argument("--pose-model", help="separate pose-decoder safetensors")
    ap.add_argument("--images", required=True)
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--size", default="224x70", help="WxH")
    ap.add_argument("--out", required=True)
    ap.add_argument("--stages", action="store_true")
    ap.add_argument("--poses-txt")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    w, h = (int(v) for v in a.size.lower().split("x"))
    model = load_model(a.model, a.pose_model)
    imgs = load_frames(a.images, a.frames, w, h)
    with torch.no_grad():
        out = model(imgs, return_stages=a.stages)
    tensors = {"imgs": imgs}
    for k in ("local_points", "points", "conf", "camera_poses", "ffvo_poses", "aux"):
        if k in out:
            tensors[k] = out[k]
    if a.stages:
        tensors.update({k: v for k, v in out["stages"].items()})
    save_file({k: v.float().contiguous() for k, v in tensors.items()}, a.out)
    print(f"wrote {a.out}: {len(tensors)} tensors")
    if a.poses_txt:
        poses = out.get("ffvo_poses", out["camera_poses"])[0]
        with open(a.poses_txt, "w") as f:
            for p in poses:
                f.write(" ".join(f"{v:.9e}" for v in p[:3].reshape(-1).tolist()) + "\n")
        print(f"wrote {a.poses_txt}")


if __name__ == "__main__":
    main()
