#!/usr/bin/env python3
"""Summarizes the JSON lines of `ffvo run --online` (one per chunk, then a "finished" line):
chunks, sustained frames/s, network and back-end (store + align) seconds per chunk, latency (chunk's last frame in -> its
poses out) median / max. Used by bench/bench_online.sh; standard library only.

usage: summarize_online.py LINES.jsonl LABEL  ->  one markdown table row on stdout
"""
import json
import statistics
import sys


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    path, label = sys.argv[1], sys.argv[2]
    chunks, done = [], None
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                j = json.loads(line)
            except json.JSONDecodeError as e:
                sys.exit(f"{path}:{n}: not JSON ({e})")
            if j.get("finished"):
                done = j
            elif "chunk" in j:
                chunks.append(j)  # (loop_update lines: mid-drive loop passes, not chunks)
    if done is None or not chunks:
        sys.exit(f"{path}: no chunk lines or no final 'finished' line (did the run fail?)")
    lat = [c["latency_s"] for c in chunks]
    net = [c["network_s"] for c in chunks]
    back = [c["store_s"] + c["align_s"] for c in chunks]
    print(f"| {label} | {done['frames']} | {len(chunks)} | {done['frames_per_s']:.2f} | "
          f"{statistics.median(net):.2f} | {statistics.median(back):.2f} | "
          f"{statistics.median(lat):.2f} | {max(lat):.2f} |")


if __name__ == "__main__":
    main()
