#!/usr/bin/env python3
"""One runtime, one thread count, in its own process (so the peak RSS is that runtime's): load,
warm-up runs, timed runs, dump the last outputs in the canonical form, print one JSON line.

  worker.py --runtime ort_f32 --work DIR --threads 2 --warmup 1 --iters 3 --dump OUT.safetensors
  runtimes: torch_f32 ort_f32 ort_int8 ov_f32 ov_int8 ffvo_f32 ffvo_int8 ffvo_int8_noamx
  (ffvo_* need --ffvo BIN; ffvo_int8 = the product default, AMX where the CPU has it;
  ffvo_int8_noamx = the same blob with FFVO_AMX=0: VNNI GEMM, vdpbf16ps or f32 attention)
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

from peer_common import canonical_outputs, load_f32, peak_rss_mib, save_f32  # noqa: E402


def make_torch(work, threads):
    import torch
    import graph
    torch.set_num_threads(threads)
    torch.set_num_interop_threads(1)
    setup = json.load(open(os.path.join(work, "setup.json")))
    g = graph.build_graph(setup["ckpt"], setup["pose_ckpt"], setup["frames"], setup["height"],
                          setup["width"])

    def run(x):
        with torch.no_grad():
            return [o.numpy() for o in g(torch.from_numpy(x))]
    return run, {"version": torch.__version__}


def make_ort(path, threads):
    import onnxruntime as ort
    so = ort.SessionOptions()
    so.intra_op_num_threads = threads
    so.inter_op_num_threads = 1
    so.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    so.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
    s = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])
    names = [o.name for o in s.get_outputs()]

    def run(x):
        return s.run(names, {"frames": x})
    return run, {"version": ort.__version__, "provider": "CPUExecutionProvider"}


def make_ov(path, threads, int8):
    import openvino as ov
    core = ov.Core()
    cfg = {"INFERENCE_NUM_THREADS": str(threads), "PERFORMANCE_HINT": "LATENCY", "NUM_STREAMS": "1"}
    # f32 means f32: on CPUs with AVX512-BF16 OpenVINO would otherwise run f32 models in bf16.
    # The int8 model keeps OpenVINO's default for its non-quantized ops (bf16 here), as our int8
    # blob computes attention in bf16.
    if not int8:
        cfg["INFERENCE_PRECISION_HINT"] = "f32"
    c = core.compile_model(path, "CPU", cfg)
    req = c.create_infer_request()
    outs = c.outputs

    def run(x):
        r = req.infer({0: x})
        return [r[o] for o in outs]
    info = {"version": ov.__version__,
            "inference_precision": str(c.get_property("INFERENCE_PRECISION_HINT")),
            "threads": str(c.get_property("INFERENCE_NUM_THREADS"))}
    return run, info


def run_ffvo(a, variant):
    """variant: f32, int8 (the defaults), or int8_noamx (the int8 blob with FFVO_AMX=0)."""
    precision = variant.split("_")[0]
    env = dict(os.environ)
    env.pop("FFVO_AMX", None)
    if variant.endswith("_noamx"):
        env["FFVO_AMX"] = "0"
    blob = os.path.join(a.work, f"ffvo_{precision}.ffvo")
    cmd = [a.ffvo, "bench", blob, "--input", os.path.join(a.work, "frames.safetensors"),
           "--threads", str(a.threads), "--warmup", str(a.warmup), "--iters", str(a.iters),
           "--json", "--dump", a.dump]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
    j = json.loads(p.stdout)
    t = j["frames"]
    return {"load_s": j["load_s"], "chunk_s": [ms / 1e3 for ms in j["chunk_ms_runs"]],
            "per_frame_ms": [ms / t for ms in j["chunk_ms_runs"]], "peak_rss_mib": j["peak_rss_mib"],
            "per_frame_cpu_ms": [1e3 * j["cpu_s_per_chunk"] / t] * len(j["chunk_ms_runs"]),
            "info": {"isa": j["isa"], "attention": j["attention"], "gemm_kernel_s8": j["gemm_kernel_s8"],
                     "gemm_peak": j["gemm_peak"], "stage_ms_median": j["stage_ms_median"],
                     "command": " ".join(cmd)}}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runtime", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--threads", type=int, required=True)
    ap.add_argument("--warmup", type=int, default=1)
    ap.add_argument("--iters", type=int, default=3)
    ap.add_argument("--dump", required=True)
    ap.add_argument("--ffvo", default="")
    a = ap.parse_args()
    res = {"runtime": a.runtime, "threads": a.threads, "loadavg_start": os.getloadavg()}
    try:
        if a.runtime.startswith("ffvo_"):
            res.update(run_ffvo(a, a.runtime.split("_", 1)[1]))
        else:
            x = load_f32(os.path.join(a.work, "frames.safetensors"))["frames"][None]
            t0 = time.time()
            if a.runtime == "torch_f32":
                run, info = make_torch(a.work, a.threads)
            elif a.runtime in ("ort_f32", "ort_int8"):
                sub = "onnx_f32" if a.runtime == "ort_f32" else "ort_int8"
                run, info = make_ort(os.path.join(a.work, sub, "model.onnx"), a.threads)
            elif a.runtime in ("ov_f32", "ov_int8"):
                run, info = make_ov(os.path.join(a.work, a.runtime, "model.xml"), a.threads,
                                    a.runtime == "ov_int8")
            else:
                raise SystemExit(f"unknown runtime {a.runtime}")
            res["load_s"] = time.time() - t0
            for _ in range(a.warmup):
                run(x)
            times, cpu = [], []
            for _ in range(a.iters):
                c0, t0 = time.process_time(), time.perf_counter()
                raw = run(x)
                times.append(time.perf_counter() - t0)
                cpu.append(time.process_time() - c0)
            t = x.shape[1]
            res["chunk_s"] = times
            res["per_frame_ms"] = [1e3 * s / t for s in times]
            res["per_frame_cpu_ms"] = [1e3 * s / t for s in cpu]
            save_f32(a.dump, canonical_outputs([np.asarray(r) for r in raw]))
            res["peak_rss_mib"] = peak_rss_mib()
            res["info"] = info
    except Exception as e:  # reported as this runtime's failure, the next one still runs
        res["error"] = f"{type(e).__name__}: {e}"[:3000]
    res["loadavg_end"] = os.getloadavg()
    print(json.dumps(res))


if __name__ == "__main__":
    main()
