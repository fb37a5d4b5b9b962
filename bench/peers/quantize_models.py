#!/usr/bin/env python3
"""Step 2 of the peer benchmark: the peers' own int8 versions of the exported ONNX graph.
  * ONNX Runtime: onnxruntime.quantization.quantize_dynamic (s8 weights per output channel,
    u8 activations quantized per tensor at run time) -> ort_int8/model.onnx
  * OpenVINO: the ONNX graph as OpenVINO IR (f32) -> ov_f32/model.xml, and NNCF post-training
    quantization of that IR (static: activation ranges calibrated on calib.safetensors, a
    different frame set than the timed one; model_type TRANSFORMER) -> ov_int8/model.xml
  quantize_models.py --work DIR [--skip ort,ov,ov_int8]   (ov_int8: the IR only, no NNCF)
"""
import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from peer_common import load_f32  # noqa: E402


def ort_int8(work, log):
    from onnxruntime.quantization import QuantType, quantize_dynamic
    src = os.path.join(work, "onnx_f32", "model.onnx")
    dst_dir = os.path.join(work, "ort_int8")
    os.makedirs(dst_dir, exist_ok=True)
    big = os.path.getsize(src) > 1.8e9 or len(os.listdir(os.path.dirname(src))) > 1
    t0 = time.time()
    # Only MatMul / Gemm: with Conv included the patch embed becomes ConvInteger, which the CPU
    # provider implements for u8 weights only ("Could not find an implementation for
    # ConvInteger(10)" with QInt8), and our int8 blob keeps the patch embed in bf16 anyway.
    quantize_dynamic(src, os.path.join(dst_dir, "model.onnx"), weight_type=QuantType.QInt8,
                     per_channel=True, op_types_to_quantize=["MatMul", "Gemm"],
                     use_external_data_format=big)
    log["ort_int8"] = {"seconds": time.time() - t0,
                       "method": "quantize_dynamic QInt8 per_channel, op_types MatMul+Gemm"}


def ov_models(work, log, calib_frames, int8=True):
    import openvino as ov
    src = os.path.join(work, "onnx_f32", "model.onnx")
    t0 = time.time()
    model = ov.convert_model(src)
    os.makedirs(os.path.join(work, "ov_f32"), exist_ok=True)
    ov.save_model(model, os.path.join(work, "ov_f32", "model.xml"), compress_to_fp16=False)
    log["ov_f32"] = {"seconds": time.time() - t0, "method": "ov.convert_model (ONNX -> IR, f32 weights)"}
    if not int8:
        return
    import nncf
    frames = load_f32(os.path.join(work, "calib.safetensors"))["frames"][None]
    t0 = time.time()
    q = nncf.quantize(model, nncf.Dataset([frames]), subset_size=calib_frames,
                      model_type=nncf.ModelType.TRANSFORMER)
    os.makedirs(os.path.join(work, "ov_int8"), exist_ok=True)
    ov.save_model(q, os.path.join(work, "ov_int8", "model.xml"), compress_to_fp16=False)
    log["ov_int8"] = {"seconds": time.time() - t0,
                      "method": "nncf.quantize (static PTQ, ModelType.TRANSFORMER, 1 calibration chunk)"}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--work", required=True)
    ap.add_argument("--skip", default="")
    a = ap.parse_args()
    skip = set(filter(None, a.skip.split(",")))
    path = os.path.join(a.work, "quantize.json")
    log = json.load(open(path)) if os.path.exists(path) else {}
    steps = (("ort", lambda: ort_int8(a.work, log)),
             ("ov", lambda: ov_models(a.work, log, 1, int8="ov_int8" not in skip)))
    for name, fn in steps:
        if name in skip:
            continue
        try:
            fn()
        except Exception as e:  # a peer that cannot quantize the graph is a result, not a crash
            log[name + "_error"] = f"{type(e).__name__}: {e}"[:2000]
            print(f"{name}: {log[name + '_error']}", file=sys.stderr)
        with open(path, "w") as f:
            json.dump(log, f, indent=2)
    print(json.dumps(log, indent=2))


if __name__ == "__main__":
    main()
