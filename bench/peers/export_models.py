#!/usr/bin/python3
"""Step 1 of the peer benchmark (torch side): the checkpoint, the input frames, the PyTorch f32
reference outputs and the ONNX export of bench/peers/graph.py, into one work folder.

  export_models.py --arch small --work DIR --frames 8      # the shipped (training) architecture
  export_models.py --arch full --work DIR --frames 1 --ckpt PI3.safetensors --pose-ckpt POSE.safetensors

Random weights (tools/reference/random_init.py via make_random_checkpoint.py) unless --ckpt is
given. Run with the peers venv (python3 -m venv --system-site-packages over /usr/bin/python3).
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import torch  # noqa: E402

import graph  # noqa: E402
from peer_common import canonical_outputs, save_f32, synthetic_frames  # noqa: E402

sys.path.insert(0, os.path.join(graph.REPO, "tools", "train"))
import train_common  # noqa: E402

# Input size of each architecture: the training size for the small network, the product's
# 518x154 (KITTI-like aspect) for the full one.
SIZES = {"small": (train_common.HEIGHT, train_common.WIDTH), "full": (154, 518)}


def random_checkpoint(arch, work):
    path = os.path.join(work, "ckpt.safetensors")
    if os.path.exists(path):
        return path, ""
    tool = os.path.join(graph.REPO, "tools", "reference", "make_random_checkpoint.py")
    cmd = [sys.executable, tool, "--combined", "--out", path]
    if arch == "small":
        cfg = dict(train_common.TRAIN_PI3)
        cfg.update(train_common.TRAIN_PD)
        cfg_path = os.path.join(work, "config.json")
        with open(cfg_path, "w") as f:
            json.dump(cfg, f)
        cmd += ["--config", cfg_path]
    else:
        cmd += ["--config", "full", "--dtype", "bf16"]
    subprocess.run(cmd, check=True)
    return path, ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--arch", choices=sorted(SIZES), required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--ckpt", default="")
    ap.add_argument("--pose-ckpt", default="")
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    torch.set_num_threads(a.threads)
    height, width = SIZES[a.arch]
    ckpt, pose = (a.ckpt, a.pose_ckpt) if a.ckpt else random_checkpoint(a.arch, a.work)

    frames = synthetic_frames(a.frames, height, width, seed=1)
    save_f32(os.path.join(a.work, "frames.safetensors"), {"frames": frames})
    save_f32(os.path.join(a.work, "calib.safetensors"),
             {"frames": synthetic_frames(a.frames, height, width, seed=2)})

    t0 = time.time()
    g = graph.build_graph(ckpt, pose, a.frames, height, width)
    x = torch.from_numpy(frames)[None]
    with torch.no_grad():
        raw = [o.numpy() for o in g(x)]
    ref = canonical_outputs(raw)
    save_f32(os.path.join(a.work, "ref_torch_f32.safetensors"), ref)
    print(f"reference outputs in {time.time() - t0:.1f} s")

    onnx_dir = os.path.join(a.work, "onnx_f32")
    os.makedirs(onnx_dir, exist_ok=True)
    t0 = time.time()
    with torch.no_grad():
        torch.onnx.export(g, (x,), os.path.join(onnx_dir, "model.onnx"), opset_version=17,
                          input_names=["frames"], output_names=graph.OUTPUT_NAMES,
                          do_constant_folding=True)
    print(f"ONNX export in {time.time() - t0:.1f} s")
    with open(os.path.join(a.work, "setup.json"), "w") as f:
        json.dump({"arch": a.arch, "frames": a.frames, "height": height, "width": width,
                   "ckpt": os.path.abspath(ckpt), "pose_ckpt": os.path.abspath(pose) if pose else "",
                   "weights": "given checkpoint" if a.ckpt else "random (tools/reference/random_init.py)",
                   "torch": torch.__version__}, f, indent=2)


if __name__ == "__main__":
    main()
