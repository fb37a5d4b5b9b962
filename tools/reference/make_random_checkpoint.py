#!/usr/bin/python3
"""Write a random-weight checkpoint in the released pi3 key layout, at any config size.

  make_random_checkpoint.py --config full --dtype bf16 --out pi3_random_full.safetensors
  make_random_checkpoint.py --config tiny --out pi3.safetensors --pose-out pose.safetensors
  make_random_checkpoint.py --config tiny --set enc_depth=3 --combined --out ffvo.safetensors

Tensors are generated and written one at a time (the full size is 3.8 GB in f32), so memory stays low.
The config is stored as flat JSON in __metadata__["ffvo_config"] (keys: docs/reference.md section 1).
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import torch  # noqa: E402

from ffvo_ref import PoseDecoder, PoseDecoderConfig  # noqa: E402
from pi3_ref import Pi3, Pi3Config, config_json, describe_state_dict, meta_device  # noqa: E402
from random_init import random_tensor  # noqa: E402
from safetensors_io import StreamWriter  # noqa: E402

_DTYPES = {"f32": "F32", "bf16": "BF16", "f16": "F16"}


def parse_overrides(pairs):
    out = {}
    for p in pairs or []:
        if "=" not in p:
            raise SystemExit(f"--set expects key=value, got {p!r}")
        k, v = p.split("=", 1)
        out[k] = json.loads(v)
    return out


def build_configs(name, overrides):
    if name == "full":
        cfg, pd = Pi3Config.full(), PoseDecoderConfig.full()
    elif name == "tiny":
        cfg = Pi3Config.tiny()
        pd = PoseDecoderConfig.tiny(2 * cfg.dec_dim)
    elif os.path.isfile(name):
        with open(name) as f:
            d = json.load(f)
        cfg, pd = Pi3Config.from_dict(d), PoseDecoderConfig.from_dict(d)
    else:
        raise SystemExit(f"--config must be full, tiny or a JSON file, got {name!r}")
    cd, pdd = cfg.to_dict(), pd.to_dict()
    for k, v in overrides.items():
        if k in cd:
            cd[k] = v
        elif k in pdd:
            pdd[k] = v
        else:
            raise SystemExit(f"--set: unknown config key {k!r}")
    if "pd_in_dim" not in overrides:
        pdd["pd_in_dim"] = 2 * cd["dec_dim"]
    return Pi3Config.from_dict(cd), PoseDecoderConfig.from_dict(pdd)


def pose_decoder_spec(cfg, pd):
    with meta_device():
        m = PoseDecoder(pd, cfg.dec_registers, cfg.rope_base)
    return [("pose_decoder." + k, tuple(v.shape)) for k, v in m.state_dict().items()]


def write(path, spec, dtype, seed, meta):
    # image_mean/std stay F32 (they are buffers; exact values matter for the input normalisation).
    specs = [(n, s, "F32" if n.startswith("image_") else dtype) for n, s in spec]
    w = StreamWriter(path, specs, {"ffvo_config": meta, "format": "pt"})
    for n, s in spec:
        w.write(n, random_tensor(n, s, seed))
    w.close()
    print(f"wrote {path}: {len(spec)} tensors, {os.path.getsize(path) / 1e6:.1f} MB")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--config", default="tiny", help="full | tiny | path of a JSON file with config keys")
    ap.add_argument("--set", action="append", help="override one config key, key=value (JSON value)")
    ap.add_argument("--dtype", choices=sorted(_DTYPES), default="f32")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", required=True, help="pi3 checkpoint path")
    ap.add_argument("--pose-out", help="also write a pose-decoder checkpoint (pose_decoder.* keys) here")
    ap.add_argument("--combined", action="store_true", help="put pi3 and pose_decoder tensors in --out")
    a = ap.parse_args()
    torch.set_num_threads(1)
    cfg, pd = build_configs(a.config, parse_overrides(a.set))
    pi3_spec = describe_state_dict(Pi3, cfg)
    dt = _DTYPES[a.dtype]
    if a.combined:
        write(a.out, pi3_spec + pose_decoder_spec(cfg, pd), dt, a.seed,
              config_json([cfg.to_dict(), pd.to_dict()]))
    else:
        write(a.out, pi3_spec, dt, a.seed, config_json([cfg.to_dict()]))
    if a.pose_out:
        write(a.pose_out, pose_decoder_spec(cfg, pd), dt, a.seed, config_json([pd.to_dict()]))


if __name__ == "__main__":
    main()
