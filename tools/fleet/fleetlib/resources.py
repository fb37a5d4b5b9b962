"""What one drive's task declares to the scheduler.

CPUs: the --threads the task passes to ffvo (ffvo's default 0 = all cores would oversubscribe a
node shared by several tasks). Memory: the model's own estimate of one chunk's peak
(`ffvo inspect MODEL --estimate`: mapped weights + the Arena the network reserves + the chunk's
input and outputs, model/memory_estimate.h) plus a fixed allowance for the CLI's backend (chunk
store, Sim(3) post-optimization, map fusion, the top-down render), which the summary checks
against each run's measured peak RSS.
"""
import json
import os
import struct
import subprocess

DEFAULT_SOURCE_SIZE = "1241x376"  # KITTI's camera 2, the estimate's fallback for images
IMAGE_EXT = (".png", ".jpg", ".jpeg")


def _png_size(head):
    if head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR":
        return struct.unpack(">II", head[16:24])
    return None


def _jpeg_size(f):
    if f.read(2) != b"\xff\xd8":
        return None
    while True:
        b = f.read(1)
        while b and b != b"\xff":
            b = f.read(1)
        marker = f.read(1)
        while marker == b"\xff":
            marker = f.read(1)
        if not marker:
            return None
        m = marker[0]
        if m in (0xD8, 0x01) or 0xD0 <= m <= 0xD7:
            continue
        seg = f.read(2)
        if len(seg) < 2:
            return None
        n = struct.unpack(">H", seg)[0]
        if 0xC0 <= m <= 0xCF and m not in (0xC4, 0xC8, 0xCC):
            data = f.read(5)
            if len(data) < 5:
                return None
            h, w = struct.unpack(">HH", data[1:5])
            return w, h
        f.seek(n - 2, 1)


def _image_size(path):
    try:
        with open(path, "rb") as f:
            head = f.read(24)
            if _png_size(head):
                return _png_size(head)
            f.seek(0)
            return _jpeg_size(f)
    except OSError:
        return None


def _first_image(drive_json):
    path, camera = drive_json["path"], drive_json["camera"]
    folder = os.path.join(path, "image_2") if camera == "kitti" else path
    if camera == "tum":
        try:
            with open(os.path.join(path, "rgb.txt")) as f:
                for line in f:
                    parts = line.split()
                    if len(parts) >= 2 and not line.startswith("#"):
                        return os.path.join(path, parts[1])
        except OSError:
            return None
        return None
    try:
        names = sorted(n for n in os.listdir(folder) if n.lower().endswith(IMAGE_EXT))
    except OSError:
        return None
    return os.path.join(folder, names[0]) if names else None


def source_size(drive_json):
    """(WxH, basis): the manifest's source_size, else the first frame's header; videos and
    unreadable frames fall back to a size whose estimate is an upper bound for driving
    footage. A corrupt input is not reported here: ffvo reports it, with its own message."""
    if drive_json["source_size"]:
        return drive_json["source_size"], "manifest"
    if drive_json["camera"] != "video":
        first = _first_image(drive_json)
        size = _image_size(first) if first else None
        if size:
            return f"{size[0]}x{size[1]}", "first frame"
        return DEFAULT_SOURCE_SIZE, "default (first frame unreadable)"
    # Video: no decoder here; a square frame bounds any landscape video's token count.
    return "1000x1000", "square bound (video)"


class Estimator:
    """Caches `ffvo inspect --estimate` per (chunk, size, width): drives mostly share them."""

    def __init__(self, ffvo, model, overhead_mib):
        self.ffvo, self.model, self.overhead = ffvo, model, int(overhead_mib) << 20
        self.cache = {}

    def network_bytes(self, frames, size, width):
        key = (frames, size, width)
        if key not in self.cache:
            cmd = [self.ffvo, "inspect", self.model, "--json", "--estimate", "--frames", str(frames),
                   "--source-size", size, "--width", str(width)]
            p = subprocess.run(cmd, capture_output=True, text=True)
            if p.returncode != 0:
                raise RuntimeError(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()}")
            self.cache[key] = json.loads(p.stdout)["memory_estimate"]
        return self.cache[key]

    def declare(self, drive_json, threads):
        opts = drive_json["options"]
        frames = int(opts.get("chunk", 120))
        width = int(opts.get("width", 518))
        size, basis = source_size(drive_json)
        est = self.network_bytes(frames, size, width)
        return {"num_cpus": threads, "memory": int(est["peak_bytes"]) + self.overhead,
                "network_peak_bytes": int(est["peak_bytes"]), "overhead_bytes": self.overhead,
                "network_input": est["network_input"], "source_size": size, "source_basis": basis}
