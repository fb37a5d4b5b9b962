#!/usr/bin/env python3
"""Compares two `ffvo bench --dump` outputs of the same blob and frames, e.g. INT8 attention
against F32 attention (docs/perf_attention.md): point-map correlation (Pearson, over all
local-point coordinates), relative point-map and confidence errors, and the rotation angle and
relative translation error of the FFVO and pi3 poses. numpy only.

  python3 bench/compare_dumps.py REF.safetensors OTHER.safetensors [--json OUT.json]
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "peers"))
from peer_common import load_f32, output_errors  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ref")
    ap.add_argument("other")
    ap.add_argument("--json", default="")
    args = ap.parse_args()
    ref, other = load_f32(args.ref), load_f32(args.other)
    for name in ("local_points", "conf"):
        for path, d in ((args.ref, ref), (args.other, other)):
            if name not in d:
                sys.exit(f"{path}: no tensor {name} (not an `ffvo bench --dump` file?)")
        if ref[name].shape != other[name].shape:
            sys.exit(f"{args.other}: {name} has shape {other[name].shape}, {args.ref} {ref[name].shape}")
    e = output_errors(ref, other)
    a = ref["local_points"].astype(np.float64).ravel()
    b = other["local_points"].astype(np.float64).ravel()
    e["points_corr"] = float(np.corrcoef(a, b)[0, 1])
    for k in sorted(e):
        print(f"{k:24s} {e[k]:.6g}")
    if args.json:
        tmp = args.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(e, f, indent=1)
        os.replace(tmp, args.json)


if __name__ == "__main__":
    main()
