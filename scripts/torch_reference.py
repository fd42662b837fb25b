#!/usr/bin/env python3
"""ggl's two hot loops written in PyTorch, for timing them side by side with ggl on one machine.

The models have the shapes and the layers of ggl's own (random weights; timing only):

- ``grid``: the 8^3 grid VAE of `configs/long-vae.json` (8^3 latent cells of 8 channels,
  width 64, a 16^3 feature grid of 32 channels read trilinearly, a 64-wide read-out MLP,
  4 Fourier frequencies) with the built-in prior (64 patch tokens of 2^3 cells, width 128,
  4 heads, 4 blocks, adaLN, GEGLU feed-forward, EDM preconditioning);
- ``grid-bspline``: the same with the feature grid read by the quadratic B-spline over the
  3^3 cells around each query, as the built-in VAE reads it
  (`crates/ggl-model/models/default/vae/config.json`, `"interpolation": "bspline"`);
- ``grid16``: the same on a 16^3 latent grid (`configs/long-vae16.json`: a 32^3 feature grid)
  with its prior's shape (`configs/long-prior16.json`: 64 patch tokens of 4^3 cells);
- ``vecset``: the VecSet VAE at `VaeConfig::default()` (128 tokens of 16 channels, width 128,
  4 heads, 2 decoder blocks) with the prior at `DenoiserConfig::default()`.

Loops:

- ``step``: one GG-Langevin step as `ggl reconstruct --mode sparse` takes it: 1024 scan points,
  500 uniform and 1024 jittered eikonal points, IGR loss (Eqs. 5-6) with the exact spatial
  gradient (double backward), dL/dz, noise, the denoiser's eps_hat, half-denoising, Adam;
- ``train``: one VAE training step as `ggl train vae` takes it on the built-in config: batch 16,
  1024 input points, 1536 query points with L1 to a target, eikonal on 256 of them, KL,
  backward, AdamW (for ``vecset``, its encoder too: a cross-attention block from 128 token
  positions to the input points and 4 self-attention blocks).

Usage: ``python scripts/torch_reference.py --model grid --loop step --json out.json``
(scripts/compare_torch.sh runs it next to ggl's benches and prints the ratios).
"""

import argparse
import json
import math
import os
import statistics
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class PointEmbed(nn.Module):
    """Linear([sin(2^k pi x), cos(2^k pi x), x]) for k < frequencies, per axis."""

    def __init__(self, frequencies, width):
        super().__init__()
        self.register_buffer("freqs", (2.0 ** torch.arange(frequencies)) * math.pi)
        self.linear = nn.Linear(6 * frequencies + 3, width)

    def forward(self, x):
        arg = (x.unsqueeze(-1) * self.freqs).flatten(-2)
        return self.linear(torch.cat([arg.sin(), arg.cos(), x], -1))


class GridVae(nn.Module):
    def __init__(self, cells=8, channels=8, width=64, features=32, hidden=64, frequencies=4, bspline=False):
        super().__init__()
        self.cells, self.channels, self.bspline = cells, channels, bspline
        self.point_embed = PointEmbed(frequencies, width)
        self.point_mlp = nn.ModuleList([nn.Linear(width, width), nn.Linear(width, width)])
        self.encoder_convs = nn.ModuleList([nn.Conv3d(width, width, 3, padding=1) for _ in range(2)])
        self.to_mean = nn.Conv3d(width, channels, 1)
        self.to_log_var = nn.Conv3d(width, channels, 1)
        self.from_latent = nn.Conv3d(channels, width, 3, padding=1)
        self.upsample = nn.ConvTranspose3d(width, features, 2, stride=2)
        self.feature_conv = nn.Conv3d(features, features, 3, padding=1)
        self.query_embed = PointEmbed(frequencies, features)
        self.mlp = nn.ModuleList([nn.Linear(2 * features, hidden), nn.Linear(hidden, hidden)])
        self.to_sdf = nn.Linear(hidden, 1)

    def latent_shape(self, b):
        return (b, self.cells ** 3, self.channels)

    def encode(self, points):
        b, n, _ = points.shape
        r = self.cells
        h = F.relu(self.point_embed(points))
        h = F.relu(self.point_mlp[0](h))
        h = self.point_mlp[1](h)
        cell = ((points + 1) * 0.5 * r).floor().clamp(0, r - 1).long()
        idx = (cell[..., 0] * r + cell[..., 1]) * r + cell[..., 2]
        idx = idx + torch.arange(b).unsqueeze(1) * r ** 3
        w = h.shape[-1]
        pooled = torch.zeros(b * r ** 3, w).index_add(0, idx.flatten(), h.reshape(-1, w))
        counts = torch.zeros(b * r ** 3).index_add(0, idx.flatten(), torch.ones(b * n))
        pooled = (pooled / counts.clamp(min=1).unsqueeze(1)).reshape(b, r, r, r, w)
        v = pooled.permute(0, 4, 1, 2, 3)
        for c in self.encoder_convs:
            v = F.relu(c(v))
        rows = lambda t: t.flatten(2).transpose(1, 2)
        return rows(self.to_mean(v)), rows(self.to_log_var(v)).clamp(-30, 20)

    def decode_tokens(self, z):
        b = z.shape[0]
        r = self.cells
        v = F.relu(self.from_latent(z.transpose(1, 2).reshape(b, self.channels, r, r, r)))
        v = self.feature_conv(F.relu(self.upsample(v)))
        return v.flatten(2).transpose(1, 2).reshape(-1, v.shape[1]), 2 * r  # [B S^3, F]

    def sdf(self, grid, x):
        rows, s = grid
        b, n, _ = x.shape
        u = (x + 1) * 0.5 * s - 0.5
        if self.bspline:
            # quadratic B-spline over the 3 cells around the nearest centre, per axis
            i = u.detach().round().clamp(1, s - 2)
            f = u - i
            weights = [0.5 * (0.5 - f) ** 2, 0.75 - f * f, 0.5 * (0.5 + f) ** 2]
            i0, m = i.long() - 1, 3
        else:
            i = u.detach().floor().clamp(0, s - 2)
            t = u - i
            weights = [1 - t, t]
            i0, m = i.long(), 2
        base = (torch.arange(b) * s ** 3).view(b, 1)
        feats = 0
        for k in range(m ** 3):
            d = [k // (m * m), (k // m) % m, k % m]
            cell = ((i0[..., 0] + d[0]) * s + i0[..., 1] + d[1]) * s + i0[..., 2] + d[2]
            w = 1
            for a in range(3):
                w = w * weights[d[a]][..., a]
            feats = feats + rows[(cell + base).flatten()].view(b, n, -1) * w.unsqueeze(-1)
        h = torch.cat([feats, self.query_embed(x)], -1)
        for l in self.mlp:
            h = F.relu(l(h))
        return self.to_sdf(h).squeeze(-1)


class Attention(nn.Module):
    def __init__(self, width, heads):
        super().__init__()
        self.heads = heads
        self.q, self.k, self.v, self.o = (nn.Linear(width, width) for _ in range(4))

    def forward(self, x, context):
        b, n, w = x.shape
        split = lambda t: t.view(b, -1, self.heads, w // self.heads).transpose(1, 2)
        q, k, v = split(self.q(x)), split(self.k(context)), split(self.v(context))
        a = torch.softmax(q @ k.transpose(-1, -2) / math.sqrt(w // self.heads), -1) @ v
        return self.o(a.transpose(1, 2).reshape(b, n, w))


class Geglu(nn.Module):
    def __init__(self, width, mult):
        super().__init__()
        self.up = nn.Linear(width, 2 * mult * width)
        self.down = nn.Linear(mult * width, width)

    def forward(self, x):
        a, g = self.up(x).chunk(2, -1)
        return self.down(a * F.gelu(g))


class Block(nn.Module):
    """Pre-norm transformer block (the VecSet's decoder blocks)."""

    def __init__(self, width, heads, mult=4):
        super().__init__()
        self.norm1, self.norm2 = nn.LayerNorm(width), nn.LayerNorm(width)
        self.attn, self.ff = Attention(width, heads), Geglu(width, mult)

    def forward(self, x):
        h = self.norm1(x)
        x = x + self.attn(h, h)
        return x + self.ff(self.norm2(x))


class VecSetVae(nn.Module):
    def __init__(self, tokens=128, channels=16, width=128, heads=4, blocks=2, frequencies=8, encoder_blocks=4):
        super().__init__()
        self.tokens, self.channels = tokens, channels
        self.from_latent = nn.Linear(channels, width)
        self.blocks = nn.ModuleList([Block(width, heads) for _ in range(blocks)])
        self.context_norm = nn.LayerNorm(width)
        self.embed = PointEmbed(frequencies, width)
        self.query_attn = Attention(width, heads)
        self.out_norm = nn.LayerNorm(width)
        self.to_sdf = nn.Linear(width, 1)
        # The encoder: a cross-attention block from the query points to the input points
        # (pre-norm on the queries), self-attention blocks, the posterior's two heads.
        self.cross_norm_q, self.cross_norm2 = nn.LayerNorm(width), nn.LayerNorm(width)
        self.cross_attn, self.cross_ff = Attention(width, heads), Geglu(width, 4)
        self.encoder_blocks = nn.ModuleList([Block(width, heads) for _ in range(encoder_blocks)])
        self.to_mean, self.to_log_var = nn.Linear(width, channels), nn.Linear(width, channels)

    def latent_shape(self, b):
        return (b, self.tokens, self.channels)

    def encode(self, points, queries):
        context = self.embed(points)
        q = self.embed(queries)
        q = q + self.cross_attn(self.cross_norm_q(q), context)
        x = q + self.cross_ff(self.cross_norm2(q))
        for b in self.encoder_blocks:
            x = b(x)
        return self.to_mean(x), self.to_log_var(x).clamp(-30, 20)

    def decode_tokens(self, z):
        x = self.from_latent(z)
        for b in self.blocks:
            x = b(x)
        return self.context_norm(x)

    def sdf(self, context, x):
        h = self.query_attn(self.embed(x), context)
        return self.to_sdf(self.out_norm(h)).squeeze(-1)


class AdaNorm(nn.Module):
    def __init__(self, width):
        super().__init__()
        self.norm = nn.LayerNorm(width, elementwise_affine=False)
        self.modulation = nn.Linear(width, 2 * width)

    def forward(self, x, t):
        scale, shift = self.modulation(t).unsqueeze(1).chunk(2, -1)
        return self.norm(x) * (1 + scale) + shift


class DenoiserBlock(nn.Module):
    def __init__(self, width, heads, mult=4):
        super().__init__()
        self.norm1, self.norm2 = AdaNorm(width), AdaNorm(width)
        self.attn, self.ff = Attention(width, heads), Geglu(width, mult)

    def forward(self, x, t):
        h = self.norm1(x, t)
        x = x + self.attn(h, h)
        return x + self.ff(self.norm2(x, t))


class Denoiser(nn.Module):
    """EDM-preconditioned transformer over the latent (in patches of p^3 cells for a grid)."""

    def __init__(self, tokens, channels, width, heads=4, blocks=4, noise_embedding=128, patch=1):
        super().__init__()
        self.patch = patch
        self.side = round(tokens ** (1 / 3)) if patch > 1 else 1
        patched = tokens // patch ** 3
        self.noise_channels = noise_embedding
        self.input = nn.Linear(channels * patch ** 3, width)
        self.noise_mlp1 = nn.Linear(noise_embedding, width)
        self.noise_mlp2 = nn.Linear(width, width)
        self.positions = nn.Parameter(torch.randn(patched, width) * 0.02)
        self.blocks = nn.ModuleList([DenoiserBlock(width, heads) for _ in range(blocks)])
        self.out_norm = nn.LayerNorm(width)
        self.output = nn.Linear(width, channels * patch ** 3)

    def patches(self, x, inverse=False):
        if self.patch == 1:
            return x
        b, m, c = x.shape
        n, p = self.side, self.patch
        q = n // p
        if not inverse:
            return x.reshape(b * q, p, q, p, q, p * c).permute(0, 2, 4, 1, 3, 5).reshape(b, q ** 3, -1)
        c = c // p ** 3
        return x.reshape(b * q, q, q, p, p, p * c).permute(0, 3, 1, 4, 2, 5).reshape(b, n ** 3, c)

    def eps_hat(self, z, sigma):
        half = self.noise_channels // 2
        freqs = torch.exp(-math.log(10000.0) * torch.arange(half) / half)
        arg = (sigma.log() / 4).unsqueeze(1) * freqs
        t = F.silu(self.noise_mlp2(F.silu(self.noise_mlp1(torch.cat([arg.cos(), arg.sin()], 1)))))
        s2 = 1 + sigma ** 2
        c_in, c_skip = (s2.rsqrt()).view(-1, 1, 1), (sigma / s2).view(-1, 1, 1)
        h = self.input(self.patches(z * c_in)) + self.positions
        for blk in self.blocks:
            h = blk(h, t)
        return c_skip * z + c_in * self.patches(self.output(self.out_norm(h)), inverse=True)


def models(name):
    if name in ("grid", "grid-bspline"):
        return GridVae(bspline=name == "grid-bspline"), Denoiser(512, 8, 128, patch=2)
    if name == "grid16":
        return GridVae(cells=16), Denoiser(4096, 8, 128, patch=4)
    vae = VecSetVae()
    return vae, Denoiser(128, 16, 128, noise_embedding=256)


def gg_langevin_step(vae, den, z, adam, scan, sigma=0.05, lam=0.1, lr=0.01):
    """One step of the sparse setting, as ggl's sampler takes it."""
    surface = scan[torch.randperm(scan.shape[0])[:1024]].unsqueeze(0)
    eik = torch.cat([torch.rand(1, 500, 3) * 2 - 1, surface + 0.01 * torch.randn_like(surface)], 1)
    z = z.detach().requires_grad_(True)
    eik.requires_grad_(True)
    tokens = vae.decode_tokens(z)
    f_surf = vae.sdf(tokens, surface)
    f_eik = vae.sdf(tokens, eik)
    (g,) = torch.autograd.grad(f_eik.sum(), eik, create_graph=True)
    loss = f_surf.abs().mean() + lam * ((g.pow(2).sum(-1) + 1e-12).sqrt() - 1).pow(2).mean()
    (dz,) = torch.autograd.grad(loss, z)
    with torch.no_grad():
        noisy = z + sigma * torch.randn_like(z)
        eps = den.eps_hat(noisy, torch.full((1,), sigma))
        half = noisy - 0.5 * sigma * eps
        adam.param.data.copy_(half)
        adam.param.grad = dz
        adam.opt.step()
        return adam.param.detach().clone()


class LatentAdam:
    def __init__(self, shape, lr):
        self.param = nn.Parameter(torch.zeros(shape))
        self.opt = torch.optim.Adam([self.param], lr=lr)


def vae_train_step(vae, opt, batch=16, inputs=1024, queries=1536, eikonal=256):
    x = torch.rand(batch, inputs, 3) * 1.6 - 0.8
    q = torch.rand(batch, queries, 3) * 2 - 1
    target = torch.rand(batch, queries) * 0.2 - 0.1
    if isinstance(vae, GridVae):
        mean, log_var = vae.encode(x)
    else:
        # ggl draws the token positions by farthest-point sampling of each input (about 2 ms
        # of its step); the first points of a random cloud stand in for them here.
        mean, log_var = vae.encode(x, x[:, : vae.tokens])
    z = mean + (0.5 * log_var).exp() * torch.randn_like(mean)
    tokens = vae.decode_tokens(z)
    q = q.requires_grad_(True)
    f = vae.sdf(tokens, q)
    (g,) = torch.autograd.grad(f[:, :eikonal].sum(), q, create_graph=True)
    g = g[:, :eikonal]
    kl = 0.5 * (mean.pow(2) + log_var.exp() - 1 - log_var).mean()
    loss = (f - target).abs().mean() + 1e-3 * ((g.pow(2).sum(-1) + 1e-12).sqrt() - 1).pow(2).mean() + 1e-3 * kl
    opt.zero_grad(set_to_none=True)
    loss.backward()
    opt.step()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", choices=["grid", "grid-bspline", "grid16", "vecset"], default="grid")
    ap.add_argument("--loop", choices=["step", "train"], default="step")
    ap.add_argument("--iters", type=int, default=0, help="timed iterations (default: 60 steps, 12 training steps)")
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", help="write the timings here")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    vae, den = models(args.model)
    for m in (vae, den):
        for p in m.parameters():
            p.data.normal_(0, 0.05)
    times = []
    if args.loop == "step":
        for p in list(vae.parameters()) + list(den.parameters()):
            p.requires_grad_(False)
        a = torch.rand(8192, 2) * math.pi
        scan = 0.6 * torch.stack([a[:, 0].sin() * a[:, 1].cos(), a[:, 0].sin() * a[:, 1].sin(), a[:, 0].cos()], 1)
        z = torch.randn(vae.latent_shape(1)) * 0.5
        adam = LatentAdam(z.shape, 0.01)
        n = args.iters or 60
        for i in range(args.warmup + n):
            t = time.perf_counter()
            z = gg_langevin_step(vae, den, z, adam, scan)
            if i >= args.warmup:
                times.append(time.perf_counter() - t)
    else:
        opt = torch.optim.AdamW(vae.parameters(), lr=1e-4)
        n = args.iters or 12
        for i in range(args.warmup + n):
            t = time.perf_counter()
            vae_train_step(vae, opt)
            if i >= args.warmup:
                times.append(time.perf_counter() - t)
    out = {
        "model": args.model,
        "loop": args.loop,
        "median_s": statistics.median(times),
        "min_s": min(times),
        "iters": len(times),
        "threads": args.threads,
        "torch": torch.__version__,
        "cpus": os.cpu_count(),
    }
    print(json.dumps(out))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
