#!/usr/bin/python3
"""Golden data for the C++ fidelity tests (tests/data/golden/), from the tiny random-weight FFVO.

  /usr/bin/python3 tools/reference/make_golden.py [--out tests/data/golden]

Writes
  tiny_ffvo.safetensors           f32 checkpoint: pi3 (tiny config) + pose_decoder (w = 2), config in metadata
  tiny_frames.safetensors         imgs (1, 3, 3, 42, 112) f32 RGB in [0,1] (values k/255)
  tiny_stages.safetensors         every stage of pi3 + pose decoder on those frames (names: docs/reference.md)
  tiny_window_stages.safetensors  pose decoder alone on T = 7 frames (> 2w+1, so the local window clips):
                                  input.features (7, 29, 128) and the pd.* camera-token stages

The reference runs in float64 on weights/inputs that are exactly f32, then stores f32: the goldens are the
exact answer to f32 precision, so the C++ tolerance measures only the engine's own rounding.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

from checkpoint import load_model  # noqa: E402
from make_random_checkpoint import build_configs, pose_decoder_spec, write  # noqa: E402
from pi3_ref import Pi3, config_json, describe_state_dict  # noqa: E402
from safetensors_io import save_file  # noqa: E402

SEED = 1
T_MAIN, T_WINDOW, HEIGHT, WIDTH = 3, 7, 42, 112
# Stages not stored (derivable exactly from stored ones, or a pure re-layout) to keep the data small.
SKIP = {"point_head.raw"}


def make_frames(t_len, seed):
    """Smooth, moving colour patterns with some noise, quantised to k/255 (exact in f32 and in PNG)."""
    g = torch.Generator().manual_seed(seed)
    yy, xx = torch.meshgrid(torch.arange(HEIGHT, dtype=torch.float64),
                            torch.arange(WIDTH, dtype=torch.float64), indexing="ij")
    freq = torch.rand(3, 2, generator=g, dtype=torch.float64) * 0.3 + 0.05
    phase = torch.rand(3, generator=g, dtype=torch.float64) * 6.28
    frames = []
    for t in range(t_len):
        ch = [0.5 + 0.35 * torch.sin(freq[c, 0] * yy + freq[c, 1] * (xx + 3.0 * t) + phase[c])
              for c in range(3)]
        img = torch.stack(ch) + 0.08 * torch.randn(3, HEIGHT, WIDTH, generator=g, dtype=torch.float64)
        frames.append(torch.round(img.clamp(0, 1) * 255) / 255)
    return torch.stack(frames)[None].float()


def to_f32(d):
    return {k: v.detach().float().contiguous() for k, v in d.items() if k not in SKIP}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data", "golden"))
    a = ap.parse_args()
    torch.set_num_threads(1)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)

    cfg, pd = build_configs("tiny", {})
    ckpt = os.path.join(out, "tiny_ffvo.safetensors")
    write(ckpt, describe_state_dict(Pi3, cfg) + pose_decoder_spec(cfg, pd), "F32", SEED,
          config_json([cfg.to_dict(), pd.to_dict()]))
    model = load_model(ckpt, dtype=torch.float64)
    p = cfg.patch_size
    info = {"T": T_MAIN, "H": HEIGHT, "W": WIDTH, "h": HEIGHT // p, "w": WIDTH // p,
            "reference_dtype": "float64", "batch": 1}

    imgs = make_frames(T_MAIN, SEED)
    save_file({"imgs": imgs}, os.path.join(out, "tiny_frames.safetensors"),
              {"golden_info": json.dumps(info)})
    with torch.no_grad():
        res = model(imgs.double(), return_stages=True)
    save_file(to_f32(res["stages"]), os.path.join(out, "tiny_stages.safetensors"),
              {"golden_info": json.dumps(info)})

    # Window golden: features of 7 frames, rounded to f32, then the pose decoder alone.
    imgs7 = make_frames(T_WINDOW, SEED + 1)
    with torch.no_grad():
        feat, h, w = model.backbone(imgs7.double())
        feat = feat.float().double()
        st = {}
        model.pose_decoder(feat, 1, T_WINDOW, h, w, st)
    # Only the camera-token path: the X stages are the same code as in tiny_stages (size budget).
    st = {k: v for k, v in st.items() if not (k.endswith("_x") or k.endswith(".x") or k == "pd.projects")}
    st["input.features"] = feat
    info7 = dict(info, T=T_WINDOW, pd_window=pd.pd_window)
    save_file(to_f32(st), os.path.join(out, "tiny_window_stages.safetensors"),
              {"golden_info": json.dumps(info7)})
    total = 0
    for f in sorted(os.listdir(out)):
        size = os.path.getsize(os.path.join(out, f))
        total += size
        print(f"{f}: {size / 1024:.0f} KiB")
    print(f"total {total / 1024:.0f} KiB")


if __name__ == "__main__":
    main()
