"""Minimal safetensors reader/writer (F32, F16, BF16; also I32/I64/U8 for small aux data).

Written here so the tools need no pip package. Layout: 8-byte little-endian header length N, N bytes of
JSON {name: {dtype, shape, data_offsets: [begin, end]}, "__metadata__": {str: str}}, then the raw
little-endian tensor bytes; offsets are relative to the end of the header.
"""
import json
import os
import struct

import numpy as np
import torch

_TORCH_TO_ST = {
    torch.float32: "F32",
    torch.float16: "F16",
    torch.bfloat16: "BF16",
    torch.int32: "I32",
    torch.int64: "I64",
    torch.uint8: "U8",
}
_ST_BYTES = {"F32": 4, "F16": 2, "BF16": 2, "I32": 4, "I64": 8, "U8": 1}
_ST_NUMPY = {"F32": "<f4", "F16": "<f2", "I32": "<i4", "I64": "<i8", "U8": "u1"}


class SafetensorsError(RuntimeError):
    pass


def _tensor_bytes(t):
    t = t.detach().contiguous().cpu()
    if t.dtype == torch.bfloat16:
        # numpy has no bf16: reinterpret the 16-bit pattern.
        return t.view(torch.int16).numpy().astype("<i2").tobytes()
    return t.numpy().astype(_ST_NUMPY[_TORCH_TO_ST[t.dtype]]).tobytes()


def save_file(tensors, path, metadata=None):
    """Write {name: tensor} to path atomically (temp name, then rename). Names are sorted."""
    header = {}
    offset = 0
    names = sorted(tensors)
    for name in names:
        t = tensors[name]
        if t.dtype not in _TORCH_TO_ST:
            raise SafetensorsError(f"{path}: tensor {name}: unsupported dtype {t.dtype}")
        nbytes = t.numel() * _ST_BYTES[_TORCH_TO_ST[t.dtype]]
        header[name] = {"dtype": _TORCH_TO_ST[t.dtype], "shape": list(t.shape),
                        "data_offsets": [offset, offset + nbytes]}
        offset += nbytes
    if metadata:
        header["__metadata__"] = {str(k): str(v) for k, v in metadata.items()}
    hjson = json.dumps(header, separators=(",", ":")).encode("utf-8")
    hjson += b" " * ((8 - len(hjson) % 8) % 8)  # keep the data 8-byte aligned
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<Q", len(hjson)))
        f.write(hjson)
        for name in names:
            f.write(_tensor_bytes(tensors[name]))
    os.replace(tmp, path)


def read_header(path):
    with open(path, "rb") as f:
        raw = f.read(8)
        if len(raw) != 8:
            raise SafetensorsError(f"{path}: file too short for a safetensors header")
        (n,) = struct.unpack("<Q", raw)
        size = os.path.getsize(path)
        if n > size - 8 or n > 100 * 1024 * 1024:
            raise SafetensorsError(f"{path}: header length {n} exceeds the file size {size}")
        try:
            header = json.loads(f.read(n).decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise SafetensorsError(f"{path}: header is not valid JSON: {e}")
    return header, 8 + n


def load_metadata(path):
    header, _ = read_header(path)
    return header.get("__metadata__", {}) or {}


def load_file(path, names=None, to_float32=False):
    """Read tensors (all, or the given names). BF16/F16 are widened to F32 if to_float32."""
    header, data_start = read_header(path)
    size = os.path.getsize(path)
    out = {}
    with open(path, "rb") as f:
        for name, info in header.items():
            if name == "__metadata__" or (names is not None and name not in names):
                continue
            dt = info.get("dtype")
            if dt not in _ST_BYTES:
                raise SafetensorsError(f"{path}: tensor {name}: unsupported dtype {dt}")
            shape = info["shape"]
            b, e = info["data_offsets"]
            numel = 1
            for s in shape:
                numel *= s
            if e - b != numel * _ST_BYTES[dt] or data_start + e > size or b < 0:
                raise SafetensorsError(f"{path}: tensor {name}: data_offsets {b},{e} do not match "
                                       f"shape {shape} ({dt}) or the file size")
            f.seek(data_start + b)
            buf = f.read(e - b)
            if dt == "BF16":
                bits = np.frombuffer(buf, dtype="<u2").astype(np.uint32) << 16
                arr = torch.from_numpy(bits.view(np.float32).copy()).reshape(shape)
                t = arr if to_float32 else arr.to(torch.bfloat16)
            else:
                t = torch.from_numpy(np.frombuffer(buf, dtype=_ST_NUMPY[dt]).copy()).reshape(shape)
                if to_float32 and dt == "F16":
                    t = t.float()
            out[name] = t
    if names is not None:
        missing = [n for n in names if n not in out]
        if missing:
            raise SafetensorsError(f"{path}: missing tensors {missing[:5]}")
    return out


class StreamWriter:
    """Writes a safetensors file tensor by tensor (for the 3.8 GB full-size random checkpoint, so the
    whole model never has to be in memory). Shapes/dtypes must be declared up front."""

    def __init__(self, path, specs, metadata=None):
        # specs: list of (name, shape, st_dtype) in file order.
        self.path = path
        self.tmp = f"{path}.tmp.{os.getpid()}"
        self.order = [s[0] for s in specs]
        self.specs = {n: (list(sh), dt) for n, sh, dt in specs}
        header = {}
        offset = 0
        for name, shape, dt in specs:
            numel = 1
            for s in shape:
                numel *= s
            nbytes = numel * _ST_BYTES[dt]
            header[name] = {"dtype": dt, "shape": list(shape), "data_offsets": [offset, offset + nbytes]}
            offset += nbytes
        if metadata:
            header["__metadata__"] = {str(k): str(v) for k, v in metadata.items()}
        hjson = json.dumps(header, separators=(",", ":")).encode("utf-8")
        hjson += b" " * ((8 - len(hjson) % 8) % 8)
        self.f = open(self.tmp, "wb")
        self.f.write(struct.pack("<Q", len(hjson)))
        self.f.write(hjson)
        self.next = 0

    def write(self, name, tensor):
        if self.next >= len(self.order) or self.order[self.next] != name:
            raise SafetensorsError(f"{self.path}: tensor {name} written out of order")
        shape, dt = self.specs[name]
        if list(tensor.shape) != shape:
            raise SafetensorsError(f"{self.path}: tensor {name}: shape {list(tensor.shape)} != {shape}")
        want = {"F32": torch.float32, "F16": torch.float16, "BF16": torch.bfloat16}[dt]
        self.f.write(_tensor_bytes(tensor.to(want)))
        self.next += 1

    def close(self):
        if self.next != len(self.order):
            raise SafetensorsError(f"{self.path}: only {self.next} of {len(self.order)} tensors written")
        self.f.close()
        os.replace(self.tmp, self.path)
