"""Independent PyTorch reference of the pi3 network, written from spec/pi3.md (no upstream code).

One config dataclass builds both the released full-size model and small pi3-shaped models; module and
parameter names reproduce the released state-dict names (spec/pi3_state_dict.tsv) for every config.
Attention runs in query blocks, so global attention over many frames fits in memory.
"""
import contextlib
import dataclasses
import json
import math

import torch
import torch.nn as nn
import torch.nn.functional as F

# Device used when modules allocate parameters; 'meta' lets the full-size model be described
# (names, shapes) without allocating its 3.8 GB.
_DEVICE = None


@contextlib.contextmanager
def meta_device():
    global _DEVICE
    old = _DEVICE
    _DEVICE = torch.device("meta")
    try:
        yield
    finally:
        _DEVICE = old


def _linear(i, o):
    return nn.Linear(i, o, bias=True, device=_DEVICE)


def _layernorm(d, eps):
    return nn.LayerNorm(d, eps=eps, device=_DEVICE)


def _param(*shape):
    return nn.Parameter(torch.zeros(*shape, device=_DEVICE))


@dataclasses.dataclass
class Pi3Config:
    patch_size: int = 14
    pos_grid: int = 37
    enc_dim: int = 1024
    enc_depth: int = 24
    enc_heads: int = 16
    enc_mlp_dim: int = 4096
    enc_registers: int = 4
    dec_dim: int = 1024
    dec_depth: int = 36
    dec_heads: int = 16
    dec_mlp_dim: int = 4096
    dec_registers: int = 5
    head_dim: int = 1024
    head_depth: int = 5
    head_heads: int = 16
    head_mlp_dim: int = 4096
    cam_dim: int = 512
    ln_eps: float = 1e-6
    qk_norm_eps: float = 1e-5
    rope_base: float = 100.0

    FORMAT_VERSION = 1

    def validate(self):
        if self.enc_dim != self.dec_dim:
            raise ValueError("enc_dim must equal dec_dim (pi3 has no projection between them)")
        if self.dec_depth < 2 or self.dec_depth % 2:
            raise ValueError("dec_depth must be even and >= 2 (alternating frame/global blocks)")
        for name, dim, heads in (("enc", self.enc_dim, self.enc_heads), ("dec", self.dec_dim, self.dec_heads),
                                 ("head", self.head_dim, self.head_heads)):
            if dim % heads:
                raise ValueError(f"{name}_dim {dim} not divisible by {name}_heads {heads}")
        for name, dim, heads in (("dec", self.dec_dim, self.dec_heads), ("head", self.head_dim, self.head_heads)):
            if (dim // heads) % 4:
                raise ValueError(f"{name} head dim {dim // heads} must be divisible by 4 for RoPE2D")
        return self

    def to_dict(self):
        d = {"format_version": self.FORMAT_VERSION}
        d.update(dataclasses.asdict(self))
        return d

    @classmethod
    def from_dict(cls, d):
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names}).validate()

    @classmethod
    def full(cls):
        return cls()

    @classmethod
    def tiny(cls):
        """Golden-test size: 2 encoder blocks of 64 (2 heads of 32), 4 decoder blocks, head decoders of
        width 32 with 1 block, pos grid 6 (so a 3x8 patch grid exercises both down- and up-sampling)."""
        return cls(pos_grid=6, enc_dim=64, enc_depth=2, enc_heads=2, enc_mlp_dim=128,
                   dec_dim=64, dec_depth=4, dec_heads=2, dec_mlp_dim=128,
                   head_dim=32, head_depth=1, head_heads=1, head_mlp_dim=64, cam_dim=32)


def config_json(cfg_dicts):
    """Flat JSON string of one or more config dicts (stored as __metadata__['ffvo_config'])."""
    merged = {}
    for d in cfg_dicts:
        merged.update(d)
    return json.dumps(merged, sort_keys=True)


# ----------------------------------------------------------------------------------------------
# Attention primitives


def blocked_attention(q, k, v, block=1024):
    """softmax(q k^T / sqrt(d)) v over (B, H, L, d), computed in query blocks of `block` rows."""
    scale = 1.0 / math.sqrt(q.shape[-1])
    lq = q.shape[2]
    if lq <= block:
        return torch.softmax((q @ k.transpose(-1, -2)) * scale, dim=-1) @ v
    outs = []
    for i in range(0, lq, block):
        s = (q[:, :, i:i + block] @ k.transpose(-1, -2)) * scale
        outs.append(torch.softmax(s, dim=-1) @ v)
    return torch.cat(outs, dim=2)


def _rotate_half(x):
    n = x.shape[-1] // 2
    return torch.cat([-x[..., n:], x[..., :n]], dim=-1)


def rope_1d(x, pos, base):
    """Rotate-half RoPE over the last dim of x (..., L, d) with positions pos (L,): pair (k, k+d/2)
    rotates by pos * base^(-2k/d)."""
    d = x.shape[-1]
    k = torch.arange(0, d // 2, dtype=torch.float64 if x.dtype == torch.float64 else torch.float32,
                     device=x.device)
    omega = 1.0 / (base ** (2.0 * k / d))
    ang = pos.to(omega.dtype)[:, None] * omega[None, :]           # (L, d/2)
    ang = torch.cat([ang, ang], dim=-1).to(x.dtype)               # angles cast before cos/sin (spec 4.5)
    return x * torch.cos(ang) + _rotate_half(x) * torch.sin(ang)


def rope_2d(x, pos, base):
    """pi3 RoPE2D: first half of the head dims rotated by the row y, second half by the column x."""
    n = x.shape[-1] // 2
    return torch.cat([rope_1d(x[..., :n], pos[:, 0], base), rope_1d(x[..., n:], pos[:, 1], base)], dim=-1)


def patch_positions(h, w, n_before, n_after=0, device=None):
    """(n_before + h*w + n_after, 2) RoPE positions: (r+1, c+1) for patches, (0, 0) for the rest."""
    r = torch.arange(h, device=device).repeat_interleave(w) + 1
    c = torch.arange(w, device=device).repeat(h) + 1
    grid = torch.stack([r, c], dim=1)
    zeros = torch.zeros
    return torch.cat([zeros(n_before, 2, dtype=grid.dtype, device=device), grid,
                      zeros(n_after, 2, dtype=grid.dtype, device=device)], dim=0)


# ----------------------------------------------------------------------------------------------
# Building blocks (names follow the released state dict)


class LayerScale(nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.gamma = _param(dim)

    def forward(self, x):
        return x * self.gamma


class Mlp(nn.Module):
    def __init__(self, dim, hidden):
        super().__init__()
        self.fc1 = _linear(dim, hidden)
        self.fc2 = _linear(hidden, dim)

    def forward(self, x):
        return self.fc2(F.gelu(self.fc1(x)))


class Attention(nn.Module):
    """Self-attention with optional per-head QK LayerNorm (shared across heads) and RoPE2D."""

    def __init__(self, dim, heads, qk_norm_eps=None, rope_base=None):
        super().__init__()
        self.heads = heads
        self.head_dim = dim // heads
        self.rope_base = rope_base
        self.qkv = _linear(dim, 3 * dim)
        if qk_norm_eps is not None:
            self.q_norm = _layernorm(self.head_dim, qk_norm_eps)
            self.k_norm = _layernorm(self.head_dim, qk_norm_eps)
        else:
            self.q_norm = self.k_norm = None
        self.proj = _linear(dim, dim)

    def forward(self, x, pos=None):
        b, l, d = x.shape
        qkv = self.qkv(x).reshape(b, l, 3, self.heads, self.head_dim).permute(2, 0, 3, 1, 4)
        q, k, v = qkv[0], qkv[1], qkv[2]
        if self.q_norm is not None:
            q, k = self.q_norm(q), self.k_norm(k)
        if self.rope_base is not None and pos is not None:
            q, k = rope_2d(q, pos, self.rope_base), rope_2d(k, pos, self.rope_base)
        o = blocked_attention(q, k, v)
        return self.proj(o.transpose(1, 2).reshape(b, l, d))


class Block(nn.Module):
    """Pre-norm transformer block; LayerScale optional (absent in the head decoders)."""

    def __init__(self, dim, heads, mlp_dim, ln_eps, layerscale, qk_norm_eps=None, rope_base=None):
        super().__init__()
        self.norm1 = _layernorm(dim, ln_eps)
        self.attn = Attention(dim, heads, qk_norm_eps, rope_base)
        self.ls1 = LayerScale(dim) if layerscale else nn.Identity()
        self.norm2 = _layernorm(dim, ln_eps)
        self.mlp = Mlp(dim, mlp_dim)
        self.ls2 = LayerScale(dim) if layerscale else nn.Identity()

    def forward(self, x, pos=None):
        x = x + self.ls1(self.attn(self.norm1(x), pos))
        return x + self.ls2(self.mlp(self.norm2(x)))


class PatchEmbed(nn.Module):
    def __init__(self, patch, dim):
        super().__init__()
        self.proj = nn.Conv2d(3, dim, kernel_size=patch, stride=patch, bias=True, device=_DEVICE)

    def forward(self, x):
        return self.proj(x).flatten(2).transpose(1, 2)   # (BN, P, D), token r*w + c


class Encoder(nn.Module):
    """DINOv2-style ViT with registers; returns the normed patch tokens."""

    def __init__(self, cfg):
        super().__init__()
        self.cfg = cfg
        d = cfg.enc_dim
        self.cls_token = _param(1, 1, d)
        self.pos_embed = _param(1, 1 + cfg.pos_grid ** 2, d)
        self.register_tokens = _param(1, cfg.enc_registers, d)
        self.patch_embed = PatchEmbed(cfg.patch_size, d)
        self.blocks = nn.ModuleList([Block(d, cfg.enc_heads, cfg.enc_mlp_dim, cfg.ln_eps, True)
                                     for _ in range(cfg.enc_depth)])
        self.norm = _layernorm(d, cfg.ln_eps)

    def patch_pos_embed(self, h, w, dtype):
        g = self.cfg.pos_grid
        grid = self.pos_embed[:, 1:]
        if h * w == g * g and h == w:
            return grid.to(dtype)
        src = grid.reshape(1, g, g, -1).permute(0, 3, 1, 2)
        src = src if src.dtype == torch.float64 else src.float()
        out = F.interpolate(src, size=(h, w), mode="bicubic", antialias=True, align_corners=False)
        return out.permute(0, 2, 3, 1).reshape(1, h * w, -1).to(dtype)

    def forward(self, x, stages=None):
        bn, _, hh, ww = x.shape
        p = self.cfg.patch_size
        h, w = hh // p, ww // p
        t = self.patch_embed(x)
        if stages is not None:
            stages["enc.patch_embed"] = t
        t = t + self.patch_pos_embed(h, w, t.dtype)
        cls = (self.cls_token + self.pos_embed[:, :1]).expand(bn, -1, -1)
        reg = self.register_tokens.expand(bn, -1, -1)
        t = torch.cat([cls, reg, t], dim=1)
        if stages is not None:
            stages["enc.tokens"] = t
        for i, blk in enumerate(self.blocks):
            t = blk(t)
            if stages is not None:
                stages[f"enc.block.{i}"] = t
        t = self.norm(t)
        if stages is not None:
            stages["enc.norm"] = t
        return t[:, 1 + self.cfg.enc_registers:]


class HeadDecoder(nn.Module):
    """projects -> blocks (RoPE2D, no QK-norm, no LayerScale) -> linear_out; registers dropped."""

    def __init__(self, in_dim, dim, depth, heads, mlp_dim, out_dim, ln_eps, rope_base, n_reg):
        super().__init__()
        self.n_reg = n_reg
        self.projects = _linear(in_dim, dim)
        self.blocks = nn.ModuleList([Block(dim, heads, mlp_dim, ln_eps, False, None, rope_base)
                                     for _ in range(depth)])
        self.linear_out = _linear(dim, out_dim)

    def forward(self, x, pos):
        x = self.projects(x)
        for blk in self.blocks:
            x = blk(x, pos)
        return self.linear_out(x)[:, self.n_reg:]


class LinearHead(nn.Module):
    """Linear to channels*p*p per patch token, then pixel shuffle to (BN, H, W, channels)."""

    def __init__(self, dim, channels, patch):
        super().__init__()
        self.channels, self.patch = channels, patch
        self.proj = _linear(dim, channels * patch * patch)

    def forward(self, x, h, w):
        bn = x.shape[0]
        p, c = self.patch, self.channels
        y = self.proj(x).reshape(bn, h, w, c, p, p)      # o[ch*p*p + i*p + j]
        return y.permute(0, 1, 4, 2, 5, 3).reshape(bn, h * p, w * p, c)


class ResBlock(nn.Module):
    def __init__(self, dim):
        super().__init__()
        self.res_conv1 = _linear(dim, dim)
        self.res_conv2 = _linear(dim, dim)
        self.res_conv3 = _linear(dim, dim)

    def forward(self, g):
        return g + F.relu(self.res_conv3(F.relu(self.res_conv2(F.relu(self.res_conv1(g))))))


class CameraHead(nn.Module):
    """pi3 camera head (rot_dim 9, pooled over tokens) and the FFVO pose head (rot_dim 6, one token)."""

    def __init__(self, dim, rot_dim):
        super().__init__()
        self.res_conv = nn.ModuleList([ResBlock(dim), ResBlock(dim)])
        self.more_mlps = nn.Sequential(_linear(dim, dim), nn.ReLU(), _linear(dim, dim), nn.ReLU())
        self.fc_t = _linear(dim, 3)
        self.fc_rot = _linear(dim, rot_dim)

    def forward(self, g):
        """g: (BN, P, dim) tokens (mean-pooled after the residual blocks) or (BN, dim)."""
        for blk in self.res_conv:
            g = blk(g)
        if g.dim() == 3:
            g = g.mean(dim=1)
        h = self.more_mlps(g)
        return self.fc_t(h), self.fc_rot(h)


def rot9_to_so3(r9):
    """Row-normalise the 3x3 (row-major) matrix and project to SO(3) by SVD."""
    m = r9.reshape(-1, 3, 3)
    m = m / m.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    u, _, vh = torch.linalg.svd(m)
    det = torch.det(u @ vh)
    d = torch.ones_like(m[:, 0])
    d = torch.stack([d[:, 0], d[:, 1], det], dim=-1)
    return u @ torch.diag_embed(d) @ vh


def make_pose(rot, t):
    pose = torch.zeros(rot.shape[0], 4, 4, dtype=rot.dtype, device=rot.device)
    pose[:, :3, :3] = rot
    pose[:, :3, 3] = t
    pose[:, 3, 3] = 1.0
    return pose


# ----------------------------------------------------------------------------------------------


class Pi3(nn.Module):
    def __init__(self, cfg):
        super().__init__()
        cfg.validate()
        self.cfg = cfg
        self.encoder = Encoder(cfg)
        dd = cfg.dec_dim
        self.decoder = nn.ModuleList([Block(dd, cfg.dec_heads, cfg.dec_mlp_dim, cfg.ln_eps, True,
                                            cfg.qk_norm_eps, cfg.rope_base) for _ in range(cfg.dec_depth)])
        self.register_token = _param(1, 1, cfg.dec_registers, dd)

        def head_decoder(out_dim):
            return HeadDecoder(2 * dd, cfg.head_dim, cfg.head_depth, cfg.head_heads, cfg.head_mlp_dim,
                               out_dim, cfg.ln_eps, cfg.rope_base, cfg.dec_registers)

        self.point_decoder = head_decoder(cfg.head_dim)
        self.point_head = LinearHead(cfg.head_dim, 3, cfg.patch_size)
        self.conf_decoder = head_decoder(cfg.head_dim)
        self.conf_head = LinearHead(cfg.head_dim, 1, cfg.patch_size)
        self.camera_decoder = head_decoder(cfg.cam_dim)
        self.camera_head = CameraHead(cfg.cam_dim, 9)
        self.register_buffer("image_mean", torch.tensor([0.485, 0.456, 0.406], device=_DEVICE).view(1, 3, 1, 1))
        self.register_buffer("image_std", torch.tensor([0.229, 0.224, 0.225], device=_DEVICE).view(1, 3, 1, 1))

    def backbone(self, imgs, stages=None):
        """Encoder + decoder. imgs (B, N, 3, H, W) in [0,1]. Returns (features (BN, S, 2*dec_dim), h, w)."""
        b, n, _, hh, ww = imgs.shape
        p = self.cfg.patch_size
        if hh % p or ww % p:
            raise ValueError(f"input {hh}x{ww} is not a multiple of the patch size {p}")
        h, w = hh // p, ww // p
        x = (imgs.reshape(b * n, 3, hh, ww) - self.image_mean) / self.image_std
        tok = self.encoder(x, stages)
        reg = self.register_token.reshape(1, self.cfg.dec_registers, -1).expand(b * n, -1, -1)
        x = torch.cat([reg.to(tok.dtype), tok], dim=1)
        if stages is not None:
            stages["dec.tokens"] = x
        s = x.shape[1]
        pos = patch_positions(h, w, self.cfg.dec_registers, device=x.device)
        keep = []
        depth = len(self.decoder)
        for i, blk in enumerate(self.decoder):
            if i % 2 == 0:
                x = blk(x, pos)                                    # frame attention
            else:
                x = blk(x.reshape(b, n * s, -1), pos.repeat(n, 1)).reshape(b * n, s, -1)   # global
            if stages is not None:
                stages[f"dec.block.{i}"] = x
            if i >= depth - 2:
                keep.append(x)
        feat = torch.cat(keep, dim=-1)
        if stages is not None:
            stages["dec.concat"] = feat
        return feat, h, w

    def point_branch(self, feat, h, w):
        """Point decoder and head: (decoder output, raw head output, local points (x z, y z, z))."""
        pos = patch_positions(h, w, self.cfg.dec_registers, device=feat.device)
        pt = self.point_decoder(feat, pos)
        raw = self.point_head(pt, h, w)
        z = torch.exp(raw[..., 2:3])
        return pt, raw, torch.cat([raw[..., :2] * z, z], dim=-1)

    def heads(self, feat, b, n, h, w, stages=None):
        cfg = self.cfg
        pos = patch_positions(h, w, cfg.dec_registers, device=feat.device)
        pt, raw, local = self.point_branch(feat, h, w)
        cf = self.conf_decoder(feat, pos)
        cm = self.camera_decoder(feat, pos)
        conf = self.conf_head(cf, h, w)
        t, r9 = self.camera_head(cm)
        rot = rot9_to_so3(r9)
        pose = make_pose(rot, t)
        points = torch.einsum("nij,nhwj->nhwi", rot, local) + t[:, None, None, :]
        if stages is not None:
            stages.update({"point_decoder.out": pt, "conf_decoder.out": cf, "camera_decoder.out": cm,
                           "point_head.raw": raw, "local_points": local, "conf": conf,
                           "camera_head.t": t, "camera_head.rot9": r9, "camera_poses": pose,
                           "points": points})
        hh, ww = h * cfg.patch_size, w * cfg.patch_size
        return {"points": points.reshape(b, n, hh, ww, 3), "local_points": local.reshape(b, n, hh, ww, 3),
                "conf": conf.reshape(b, n, hh, ww, 1), "camera_poses": pose.reshape(b, n, 4, 4)}

    def forward(self, imgs, return_stages=False):
        stages = {} if return_stages else None
        b, n = imgs.shape[:2]
        feat, h, w = self.backbone(imgs, stages)
        out = self.heads(feat, b, n, h, w, stages)
        out["features"] = feat
        if return_stages:
            out["stages"] = stages
        return out


def describe_state_dict(model_cls, cfg, *args):
    """[(name, shape)] of the state dict of model_cls(cfg, *args), built on the meta device."""
    with meta_device():
        m = model_cls(cfg, *args)
    return [(k, tuple(v.shape)) for k, v in m.state_dict().items()]
