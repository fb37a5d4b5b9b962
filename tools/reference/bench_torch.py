#!/usr/bin/env python3
"""The full-size network in PyTorch (tools/reference), one forward of T random frames at 518x154 on
2 threads: wall, CPU seconds and peak RSS, the PyTorch column of docs/perf_model.md.

  /usr/bin/python3 tools/reference/bench_torch.py T   (after make_random_checkpoint.py wrote out/*.safetensors)
"""
import resource, sys, time
sys.path.insert(0, __import__("os").path.dirname(__import__("os").path.abspath(__file__)))
import torch
from checkpoint import load_model
t_frames = int(sys.argv[1]) if len(sys.argv) > 1 else 1
torch.set_num_threads(2)
t0 = time.time()
m = load_model("out/pi3_random.safetensors", "out/pose_random.safetensors")
load = time.time() - t0
x = torch.rand(1, t_frames, 3, 154, 518)
with torch.no_grad():
    t0 = time.time(); c0 = time.process_time()
    out = m(x)
    run = time.time() - t0; cpu = time.process_time() - c0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"torch {torch.__version__} f32 T={t_frames} load_s={load:.1f} chunk_s={run:.1f} "
      f"per_frame_s={run / t_frames:.2f} cpu_s={cpu:.1f} peak_rss_mib={rss:.0f}")
