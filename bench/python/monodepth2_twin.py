#!/usr/bin/env python3
"""The same-run peer of bench-depth-forward and bench-train-step: the Monodepth2 depth
network and training step in eager PyTorch, written for scatdepth's benchmarks (Debian's
python3-torch, the way a user of the reference code runs it: same layers, losses and shapes).

  /usr/bin/python3 bench/python/monodepth2_twin.py forward --width 640 --height 192 --batch 1
  /usr/bin/python3 bench/python/monodepth2_twin.py train --width 320 --height 96 --batch 4

Prints one JSON line: forward → ms per frame (median of --iters after 2 warm-up calls);
train → images/s over --steps timed steps after --warmup (frames [0, -1, +1], 4 scales,
auto-masking, min reprojection, edge-aware smoothness 1e-3, Adam 1e-4 over depth and pose).
--precision bf16 (train only): the networks' forwards under torch.autocast("cpu", bfloat16),
their outputs cast back to float32, losses and Adam in float32: what a PyTorch user would do
for mixed precision, the peer of scat-train's train.precision=bf16.
Inputs are random tensors already in memory: the twin pays no data loading, the C++ trainer
does, so the ratio is conservative for scatdepth.

Architecture (REFERENCE §2): ResNet-18 encoder (inputs normalised (x - 0.45) / 0.225), decoder
channels 16-32-64-128-256 with reflection-padded 3x3 convolutions + ELU, nearest upsampling,
skips concatenated, sigmoid disparity heads at scales 0-3; the pose network a ResNet-18 on two
stacked frames and a 1x1-3x3-3x3-1x1 decoder giving axis-angle and translation x 0.01.
"""
import argparse
import json
import statistics
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class BasicBlock(nn.Module):
    def __init__(self, cin, cout, stride):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.down = None
        if stride != 1 or cin != cout:
            self.down = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x):
        y = F.relu(self.bn1(self.conv1(x)))
        y = self.bn2(self.conv2(y))
        return F.relu(y + (x if self.down is None else self.down(x)))


class ResNet18Encoder(nn.Module):
    channels = [64, 64, 128, 256, 512]

    def __init__(self, in_channels=3):
        super().__init__()
        self.conv1 = nn.Conv2d(in_channels, 64, 7, 2, 3, bias=False)
        self.bn1 = nn.BatchNorm2d(64)
        widths = [(64, 64, 1), (64, 128, 2), (128, 256, 2), (256, 512, 2)]
        self.layers = nn.ModuleList(
            nn.Sequential(BasicBlock(cin, cout, stride), BasicBlock(cout, cout, 1)) for cin, cout, stride in widths)

    def forward(self, x):
        x = (x - 0.45) / 0.225
        f = [F.relu(self.bn1(self.conv1(x)))]
        x = F.max_pool2d(f[0], 3, 2, 1)
        for layer in self.layers:
            x = layer(x)
            f.append(x)
        return f


class ConvBlock(nn.Module):  # reflection pad + 3x3 conv (+ ELU)
    def __init__(self, cin, cout, elu=True):
        super().__init__()
        self.conv = nn.Conv2d(cin, cout, 3)
        self.elu = elu

    def forward(self, x):
        x = self.conv(F.pad(x, (1, 1, 1, 1), mode="reflect"))
        return F.elu(x) if self.elu else x


class DepthDecoder(nn.Module):
    def __init__(self, enc=ResNet18Encoder.channels, dec=(16, 32, 64, 128, 256)):
        super().__init__()
        self.up0, self.up1, self.disp = nn.ModuleList(), nn.ModuleList(), nn.ModuleList()
        for i in range(5):
            cin = enc[-1] if i == 4 else dec[i + 1]
            self.up0.append(ConvBlock(cin, dec[i]))
            self.up1.append(ConvBlock(dec[i] + (enc[i - 1] if i > 0 else 0), dec[i]))
        for s in range(4):
            self.disp.append(ConvBlock(dec[s], 1, elu=False))

    def forward(self, f):
        out = {}
        x = f[-1]
        for i in range(4, -1, -1):
            x = F.interpolate(self.up0[i](x), scale_factor=2, mode="nearest")
            if i > 0:
                x = torch.cat([x, f[i - 1]], 1)
            x = self.up1[i](x)
            if i < 4:
                out[i] = torch.sigmoid(self.disp[i](x))
        return [out[s] for s in range(4)]


class DepthNet(nn.Module):
    def __init__(self):
        super().__init__()
        self.encoder, self.decoder = ResNet18Encoder(), DepthDecoder()

    def forward(self, x):
        return self.decoder(self.encoder(x))


class PoseNet(nn.Module):
    def __init__(self):
        super().__init__()
        self.encoder = ResNet18Encoder(6)
        self.squeeze = nn.Conv2d(512, 256, 1)
        self.p0, self.p1, self.p2 = nn.Conv2d(256, 256, 3, 1, 1), nn.Conv2d(256, 256, 3, 1, 1), nn.Conv2d(256, 6, 1)

    def forward(self, a, b):
        x = F.relu(self.squeeze(self.encoder(torch.cat([a, b], 1))[-1]))
        x = self.p2(F.relu(self.p1(F.relu(self.p0(x)))))
        x = 0.01 * x.mean(3).mean(2)
        return x[:, :3], x[:, 3:]


def rotation(axisangle):
    angle = axisangle.norm(dim=1, keepdim=True)
    axis = axisangle / (angle + 1e-7)
    c, s = torch.cos(angle), torch.sin(angle)
    C = 1 - c
    x, y, z = axis[:, 0:1], axis[:, 1:2], axis[:, 2:3]
    rows = [x * x * C + c, x * y * C - z * s, z * x * C + y * s,
            x * y * C + z * s, y * y * C + c, y * z * C - x * s,
            z * x * C - y * s, y * z * C + x * s, z * z * C + c]
    return torch.cat(rows, 1).view(-1, 3, 3)


def transform(axisangle, translation, invert):
    R = rotation(axisangle)
    t = translation.unsqueeze(2)
    if invert:
        R = R.transpose(1, 2)
        t = -torch.bmm(R, t)
    T = torch.eye(4, dtype=R.dtype).repeat(R.shape[0], 1, 1)
    T[:, :3, :3] = R
    T[:, :3, 3:] = t
    return T


def ssim(x, y):
    x, y = F.pad(x, (1, 1, 1, 1), mode="reflect"), F.pad(y, (1, 1, 1, 1), mode="reflect")
    mx, my = F.avg_pool2d(x, 3, 1), F.avg_pool2d(y, 3, 1)
    sx = F.avg_pool2d(x * x, 3, 1) - mx * mx
    sy = F.avg_pool2d(y * y, 3, 1) - my * my
    sxy = F.avg_pool2d(x * y, 3, 1) - mx * my
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    n = (2 * mx * my + c1) * (2 * sxy + c2)
    d = (mx * mx + my * my + c1) * (sx + sy + c2)
    return torch.clamp((1 - n / d) / 2, 0, 1)


def reprojection(pred, target):
    return 0.85 * ssim(pred, target).mean(1, True) + 0.15 * (pred - target).abs().mean(1, True)


def smoothness(disp, img):
    dx = (disp[:, :, :, :-1] - disp[:, :, :, 1:]).abs()
    dy = (disp[:, :, :-1, :] - disp[:, :, 1:, :]).abs()
    ix = (img[:, :, :, :-1] - img[:, :, :, 1:]).abs().mean(1, True)
    iy = (img[:, :, :-1, :] - img[:, :, 1:, :]).abs().mean(1, True)
    return (dx * torch.exp(-ix)).mean() + (dy * torch.exp(-iy)).mean()


def training_step(depth, pose, opt, frames, K, invK, bf16=False):
    """frames: {0, -1, 1} -> (B, 3, H, W). One Monodepth2 step (mono, 4 scales)."""
    B, _, H, W = frames[0].shape
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        disps = depth(frames[0])
    disps = [d.float() for d in disps]
    Ts = {}
    for o in (-1, 1):
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            a, t = pose(frames[o], frames[0]) if o < 0 else pose(frames[0], frames[o])
        Ts[o] = transform(a.float(), t.float(), invert=o < 0)
    ys, xs = torch.meshgrid(torch.arange(H, dtype=torch.float32), torch.arange(W, dtype=torch.float32), indexing="ij")
    pix = torch.stack([xs.flatten(), ys.flatten(), torch.ones(H * W)], 0).unsqueeze(0).repeat(B, 1, 1)
    identity = torch.cat([reprojection(frames[o], frames[0]) for o in (-1, 1)], 1)
    identity = identity + torch.randn_like(identity) * 1e-5
    total = 0
    for s, disp in enumerate(disps):
        d = F.interpolate(disp, [H, W], mode="bilinear", align_corners=False)
        min_d, max_d = 1 / 100.0, 1 / 0.1
        depth_map = 1 / (min_d + (max_d - min_d) * d)
        cam = torch.bmm(invK[:, :3, :3], pix) * depth_map.view(B, 1, -1)
        cam = torch.cat([cam, torch.ones(B, 1, H * W)], 1)
        losses = []
        for o in (-1, 1):
            P = torch.bmm(K, Ts[o])[:, :3, :]
            p = torch.bmm(P, cam)
            p = p[:, :2] / (p[:, 2:3] + 1e-7)
            grid = p.view(B, 2, H, W).permute(0, 2, 3, 1)
            grid = torch.stack([grid[..., 0] / (W - 1), grid[..., 1] / (H - 1)], -1) * 2 - 1
            warped = F.grid_sample(frames[o], grid, padding_mode="border", align_corners=False)
            losses.append(reprojection(warped, frames[0]))
        combined = torch.cat([identity, torch.cat(losses, 1)], 1)
        loss = combined.min(1)[0].mean()
        img = F.interpolate(frames[0], size=disp.shape[2:], mode="bilinear", align_corners=False) if s else frames[0]
        norm = disp / (disp.mean(2, True).mean(3, True) + 1e-7)
        total = total + loss + 1e-3 * smoothness(norm, img) / (2 ** s)
    total = total / len(disps)
    opt.zero_grad()
    total.backward()
    opt.step()
    return float(total)


def intrinsics(B, W, H):
    K = torch.tensor([[0.58 * W, 0, 0.5 * W, 0], [0, 1.92 * H, 0.5 * H, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    K = K.unsqueeze(0).repeat(B, 1, 1)
    return K, torch.inverse(K)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("job", choices=["forward", "train"])
    ap.add_argument("--width", type=int, default=640)
    ap.add_argument("--height", type=int, default=192)
    ap.add_argument("--batch", type=int, default=1)
    ap.add_argument("--iters", type=int, default=10, help="forward: timed calls (median)")
    ap.add_argument("--steps", type=int, default=6, help="train: timed steps")
    ap.add_argument("--warmup", type=int, default=2, help="train: untimed steps first")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--precision", choices=["fp32", "bf16"], default="fp32", help="train: mixed precision (autocast)")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    depth = DepthNet()
    result = {"job": a.job, "width": a.width, "height": a.height, "batch": a.batch, "threads": a.threads,
              "torch": torch.__version__, "precision": a.precision}
    if a.job == "forward":
        depth.eval()
        x = torch.rand(a.batch, 3, a.height, a.width)
        times = []
        with torch.inference_mode():
            for i in range(2 + a.iters):
                t0 = time.perf_counter()
                depth(x)
                if i >= 2:
                    times.append((time.perf_counter() - t0) * 1e3)
        result["ms_per_frame"] = statistics.median(times) / a.batch
        result["iters"] = a.iters
    else:
        pose = PoseNet()
        depth.train()
        pose.train()
        opt = torch.optim.Adam(list(depth.parameters()) + list(pose.parameters()), lr=1e-4)
        frames = {o: torch.rand(a.batch, 3, a.height, a.width) for o in (0, -1, 1)}
        K, invK = intrinsics(a.batch, a.width, a.height)
        for _ in range(a.warmup):
            training_step(depth, pose, opt, frames, K, invK, a.precision == "bf16")
        t0 = time.perf_counter()
        for _ in range(a.steps):
            training_step(depth, pose, opt, frames, K, invK, a.precision == "bf16")
        result["images_per_s"] = a.batch * a.steps / (time.perf_counter() - t0)
        result["steps"] = a.steps
    print(json.dumps(result))


if __name__ == "__main__":
    main()
