#!/usr/bin/env python3
"""Pack a training state (stage_*_last.pt) small enough to commit, and unpack it again.

Training spans sessions, and a session's machine may not keep untracked files, so the state
that lets the next session resume is committed. The packed form keeps the model weights in f32
and the step / RNG state exactly, stores Adam's second moment in bf16 and drops the first moment
(about a third of the file each). A resume from it continues the same schedule; the first moment
restarts at zero and, with beta1 = 0.9, is rebuilt within ~10 steps, while the second moment
(which sets the per-weight step size and takes ~1000 steps to rebuild) is kept.

  /usr/bin/python3 tools/train/pack_state.py pack   models/train_ckpt/stage_a_last.pt models/train_state/stage_a.pt
  /usr/bin/python3 tools/train/pack_state.py unpack models/train_state/stage_a.pt models/train_ckpt/stage_a_last.pt
"""
import argparse
import os
import sys

import torch


def pack_moments(opt_state):
    for s in opt_state["state"].values():
        s["exp_avg_sq"] = s["exp_avg_sq"].to(torch.bfloat16)
        s.pop("exp_avg", None)
    return opt_state


def unpack_moments(opt_state):
    for s in opt_state["state"].values():
        s["exp_avg_sq"] = s["exp_avg_sq"].to(torch.float32)
        if "exp_avg" not in s:
            s["exp_avg"] = torch.zeros_like(s["exp_avg_sq"])
    return opt_state


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mode", choices=["pack", "unpack"])
    ap.add_argument("src")
    ap.add_argument("dst")
    a = ap.parse_args(argv)
    try:
        st = torch.load(a.src, map_location="cpu")
    except Exception as e:  # unreadable or not a torch file
        sys.exit(f"{a.src}: cannot read training state: {e}")
    # stage A saves the whole model as "model"; stage B only its trainable "pose_decoder"
    # (the frozen backbone is pi3_small.safetensors).
    if "model" not in st and "pose_decoder" not in st:
        sys.exit(f"{a.src}: not a training state (no 'model' or 'pose_decoder')")
    for key in ("opt", "step"):
        if key not in st:
            sys.exit(f"{a.src}: not a training state (no '{key}')")
    st["opt"] = pack_moments(st["opt"]) if a.mode == "pack" else unpack_moments(st["opt"])
    os.makedirs(os.path.dirname(os.path.abspath(a.dst)), exist_ok=True)
    tmp = a.dst + ".tmp"
    torch.save(st, tmp)
    os.replace(tmp, a.dst)
    print(f"{a.mode}ed {a.src} (step {st['step']}) -> {a.dst} ({os.path.getsize(a.dst) / 1e6:.1f} MB)")


if __name__ == "__main__":
    main()
