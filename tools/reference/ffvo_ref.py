"""Independent PyTorch reference of the FFVO pose decoder (spec/ffvo.md), state-dict prefix pose_decoder.

FFVO = pi3 backbone (its own camera branch kept as the baseline) + PoseDecoder on the decoder features.
"""
import dataclasses

import torch
import torch.nn as nn

from pi3_ref import (Block, CameraHead, LayerScale, Mlp, Pi3, _layernorm, _linear, _param,
                     blocked_attention, make_pose, patch_positions, rope_1d)


@dataclasses.dataclass
class PoseDecoderConfig:
    pd_in_dim: int = 2048
    pd_dim: int = 1024
    pd_heads: int = 16
    pd_mlp_dim: int = 4096
    pd_window: int = 20
    pd_cam_grid_h: int = 2
    pd_cam_grid_w: int = 7
    pd_local_stages: int = 2
    pd_global_stages: int = 1
    pd_frame_blocks: int = 2
    pd_head_width: int = 512
    pd_rope_base: float = 1000.0
    pd_ln_eps: float = 1e-6
    pd_qk_norm_eps: float = 1e-5
    # Training experiments only (docs/ablation.md "Session 10"): 1 = the 1-D temporal RoPE in every
    # temporal block (the spec), 0 = in none, 2 = only in the local (windowed) stages. Written to a
    # checkpoint's config only when not 1, and the C++ runtime knows no such key, so `ffvo convert`
    # refuses such a checkpoint instead of running it with RoPE everywhere.
    pd_temporal_rope: int = 1

    @property
    def num_cam(self):
        return self.pd_cam_grid_h * self.pd_cam_grid_w

    def validate(self):
        if self.pd_dim % self.pd_heads or (self.pd_dim // self.pd_heads) % 4:
            raise ValueError("pd_dim / pd_heads must be an integer divisible by 4")
        if self.pd_local_stages < 1:
            raise ValueError("pd_local_stages must be >= 1 (the aux head reads the last local stage)")
        if self.pd_temporal_rope not in (0, 1, 2):
            raise ValueError("pd_temporal_rope must be 0 (none), 1 (every stage) or 2 (local stages only)")
        return self

    def to_dict(self):
        d = dataclasses.asdict(self)
        if d["pd_temporal_rope"] == 1:
            del d["pd_temporal_rope"]
        return d

    @classmethod
    def from_dict(cls, d):
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names}).validate()

    @classmethod
    def full(cls):
        return cls()

    @classmethod
    def tiny(cls, in_dim=128, window=2):
        return cls(pd_in_dim=in_dim, pd_dim=32, pd_heads=1, pd_mlp_dim=64, pd_window=window,
                   pd_head_width=32)


def camera_regions(h, w, mh, mw):
    """Row-major list of (r0, r1, c0, c1) regions of the h x w patch grid (spec/ffvo.md 2.2)."""
    if h < mh or w < mw:
        raise ValueError(f"patch grid {h}x{w} is smaller than the camera-token grid {mh}x{mw}")
    return [((a * h) // mh, ((a + 1) * h) // mh, (b * w) // mw, ((b + 1) * w) // mw)
            for a in range(mh) for b in range(mw)]


def gram_schmidt(r6):
    """(N, 6) = [a1, a2] (first two columns) -> (N, 3, 3) rotation with columns b1, b2, b3."""
    a1, a2 = r6[:, 0:3], r6[:, 3:6]
    b1 = a1 / a1.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    u = a2 - (b1 * a2).sum(-1, keepdim=True) * b1
    b2 = u / u.norm(dim=-1, keepdim=True).clamp_min(1e-12)
    b3 = torch.cross(b1, b2, dim=-1)
    return torch.stack([b1, b2, b3], dim=-1)


class TemporalAttention(nn.Module):
    """Parameter holder of the temporal cross-attention (names attn.q/kv/q_norm/k_norm/proj)."""

    def __init__(self, dim, heads, qk_eps):
        super().__init__()
        self.heads, self.head_dim = heads, dim // heads
        self.q = _linear(dim, dim)
        self.kv = _linear(dim, 2 * dim)
        self.q_norm = _layernorm(self.head_dim, qk_eps)
        self.k_norm = _layernorm(self.head_dim, qk_eps)
        self.proj = _linear(dim, dim)


class TemporalBlock(nn.Module):
    """Cross-attention: camera tokens of frame t query [X~; C~] of the frames in N(t)."""

    def __init__(self, cfg):
        super().__init__()
        d = cfg.pd_dim
        self.rope_base = cfg.pd_rope_base
        self.temporal_rope = cfg.pd_temporal_rope
        self.norm_q = _layernorm(d, cfg.pd_ln_eps)
        self.norm_kv = _layernorm(d, cfg.pd_ln_eps)
        self.attn = TemporalAttention(d, cfg.pd_heads, cfg.pd_qk_norm_eps)
        self.ls1 = LayerScale(d)
        self.norm2 = _layernorm(d, cfg.pd_ln_eps)
        self.mlp = Mlp(d, cfg.pd_mlp_dim)
        self.ls2 = LayerScale(d)

    def forward(self, x, c, window):
        """x (B, T, S, D), c (B, T, M, D); window None = global. Returns the new c."""
        b, t_len, s, d = x.shape
        m = c.shape[2]
        a = self.attn
        hd, nh = a.head_dim, a.heads
        frame_idx = torch.arange(t_len, device=x.device)
        use_rope = self.temporal_rope == 1 or (self.temporal_rope == 2 and window is not None)
        q = a.q(self.norm_q(c)).reshape(b, t_len, m, nh, hd)
        q = a.q_norm(q).permute(0, 3, 1, 2, 4)                      # (B, H, T, M, hd)
        if use_rope:
            q = rope_1d(q.reshape(b, nh, t_len * m, hd), frame_idx.repeat_interleave(m), self.rope_base)
        q = q.reshape(b, nh, t_len, m, hd)
        y = torch.cat([x, c], dim=2)                                # (B, T, S+M, D)
        kv = a.kv(self.norm_kv(y)).reshape(b, t_len, s + m, 2, nh, hd)
        k = a.k_norm(kv[:, :, :, 0]).permute(0, 3, 1, 2, 4)         # (B, H, T, S+M, hd)
        v = kv[:, :, :, 1].permute(0, 3, 1, 2, 4)
        if use_rope:
            k = rope_1d(k.reshape(b, nh, t_len * (s + m), hd), frame_idx.repeat_interleave(s + m),
                        self.rope_base).reshape(b, nh, t_len, s + m, hd)
        outs = []
        for t in range(t_len):
            lo, hi = (0, t_len) if window is None else (max(0, t - window), min(t_len, t + window + 1))
            kk = k[:, :, lo:hi].reshape(b, nh, -1, hd)
            vv = v[:, :, lo:hi].reshape(b, nh, -1, hd)
            outs.append(blocked_attention(q[:, :, t], kk, vv))       # (B, H, M, hd)
        o = torch.stack(outs, dim=2).permute(0, 2, 3, 1, 4).reshape(b, t_len, m, d)
        c = c + self.ls1(a.proj(o))
        return c + self.ls2(self.mlp(self.norm2(c)))


class Stage(nn.Module):
    """One temporal stage: a pi3-style frame block over [X; C], then the temporal block."""

    def __init__(self, cfg, rope2d_base):
        super().__init__()
        self.frame = Block(cfg.pd_dim, cfg.pd_heads, cfg.pd_mlp_dim, cfg.pd_ln_eps, True,
                           cfg.pd_qk_norm_eps, rope2d_base)
        self.temporal = TemporalBlock(cfg)


class PoseDecoder(nn.Module):
    def __init__(self, cfg, n_reg=5, rope2d_base=100.0):
        super().__init__()
        cfg.validate()
        self.cfg = cfg
        self.n_reg = n_reg
        d = cfg.pd_dim
        self.projects = _linear(cfg.pd_in_dim, d)
        self.cam_embed = _param(cfg.num_cam, d)
        n_stages = cfg.pd_local_stages + cfg.pd_global_stages
        self.stages = nn.ModuleList([Stage(cfg, rope2d_base) for _ in range(n_stages)])
        self.frame_blocks = nn.ModuleList([
            Block(d, cfg.pd_heads, cfg.pd_mlp_dim, cfg.pd_ln_eps, True, cfg.pd_qk_norm_eps, rope2d_base)
            for _ in range(cfg.pd_frame_blocks)])
        self.linear_out = _linear(d, cfg.pd_head_width)
        self.head = CameraHead(cfg.pd_head_width, 6)
        self.aux_head = _linear(d, (2 * cfg.pd_window + 1) * 9)

    def _frame(self, blk, x, c, pos):
        b, t, s, d = x.shape
        m = c.shape[2]
        y = blk(torch.cat([x, c], dim=2).reshape(b * t, s + m, d), pos).reshape(b, t, s + m, d)
        return y[:, :, :s], y[:, :, s:]

    def forward(self, feat, b, t_len, h, w, stages=None):
        """feat (B*T, S, pd_in_dim) from Pi3.backbone. Returns dict with poses (B, T, 4, 4), aux."""
        cfg = self.cfg
        x = self.projects(feat)
        s, d = x.shape[1], x.shape[2]
        if s != self.n_reg + h * w:
            raise ValueError(f"features have {s} tokens, expected {self.n_reg} + {h}x{w}")
        grid = x[:, self.n_reg:].reshape(b * t_len, h, w, d)
        regions = camera_regions(h, w, cfg.pd_cam_grid_h, cfg.pd_cam_grid_w)
        c = torch.stack([grid[:, r0:r1, c0:c1].mean(dim=(1, 2)) for r0, r1, c0, c1 in regions], dim=1)
        c = c + self.cam_embed
        x = x.reshape(b, t_len, s, d)
        c = c.reshape(b, t_len, -1, d)
        if stages is not None:
            stages["pd.projects"] = x.reshape(b * t_len, s, d)
            stages["pd.cam_init"] = c.reshape(b * t_len, -1, d)
        pos = patch_positions(h, w, self.n_reg, cfg.num_cam, device=x.device)
        aux = None
        for i, st in enumerate(self.stages):
            x, c = self._frame(st.frame, x, c, pos)
            if stages is not None:
                stages[f"pd.stages.{i}.frame_x"] = x.reshape(b * t_len, s, d)
                stages[f"pd.stages.{i}.frame_c"] = c.reshape(b * t_len, -1, d)
            local = i < cfg.pd_local_stages
            c = st.temporal(x, c, cfg.pd_window if local else None)
            if stages is not None:
                stages[f"pd.stages.{i}.temporal_c"] = c.reshape(b * t_len, -1, d)
            if i == cfg.pd_local_stages - 1:
                aux = self.aux_head(c.mean(dim=2)).reshape(b * t_len, -1)
        for j, blk in enumerate(self.frame_blocks):
            x, c = self._frame(blk, x, c, pos)
            if stages is not None:
                stages[f"pd.frame_blocks.{j}.x"] = x.reshape(b * t_len, s, d)
                stages[f"pd.frame_blocks.{j}.c"] = c.reshape(b * t_len, -1, d)
        cbar = c.mean(dim=2).reshape(b * t_len, d)
        g = self.linear_out(cbar)
        tr, r6 = self.head(g)
        rot = gram_schmidt(r6)
        pose = make_pose(rot, tr)
        if stages is not None:
            stages.update({"pd.cbar": cbar, "pd.linear_out": g, "pd.trans": tr, "pd.rot6": r6,
                           "pd.poses": pose, "pd.aux": aux})
        return {"poses": pose.reshape(b, t_len, 4, 4), "aux": aux.reshape(b, t_len, -1)}


def aux_to_poses(aux, window):
    """(B, T, (2w+1)*9) -> (B, T, 2w+1, 4, 4) relative poses T^aux_{t+k <- t}, k = -w..w."""
    b, t = aux.shape[:2]
    v = aux.reshape(b * t * (2 * window + 1), 9)
    return make_pose(gram_schmidt(v[:, 3:9]), v[:, 0:3]).reshape(b, t, 2 * window + 1, 4, 4)


class FFVO(Pi3):
    """pi3 (encoder, decoder, point/conf heads, and its camera branch as the baseline) + pose_decoder."""

    def __init__(self, cfg, pd_cfg):
        super().__init__(cfg)
        if pd_cfg.pd_in_dim != 2 * cfg.dec_dim:
            raise ValueError(f"pd_in_dim {pd_cfg.pd_in_dim} != 2 * dec_dim {2 * cfg.dec_dim}")
        self.pose_decoder = PoseDecoder(pd_cfg, cfg.dec_registers, cfg.rope_base)

    def forward(self, imgs, return_stages=False):
        stages = {} if return_stages else None
        b, n = imgs.shape[:2]
        feat, h, w = self.backbone(imgs, stages)
        out = self.heads(feat, b, n, h, w, stages)
        pd = self.pose_decoder(feat, b, n, h, w, stages)
        out["features"] = feat
        out["ffvo_poses"] = pd["poses"]
        out["aux"] = pd["aux"]
        if return_stages:
            out["stages"] = stages
        return out
