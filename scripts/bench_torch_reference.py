#!/usr/bin/env python3
"""The reference for `moretree bench nets`: the same ResNet-FPN + head, run by PyTorch in
Python (torchvision's ResNet body when torchvision is installed), forward passes only.

    python3 scripts/bench_torch_reference.py --device cuda --images 16,64,256,1024,4096 \
        --precision fp32,fp16 --out runs/torch_reference.json
"""
import argparse, json, time

import torch
import torch.nn as nn
import torch.nn.functional as F


def body(depth, channels):
    try:
        import torchvision
        m = getattr(torchvision.models, "resnet%d" % depth)(weights=None)
        src = "torchvision"
    except Exception:  # no torchvision: the same blocks, written out
        m, src = None, "pytorch"
    if m is None:
        class Block(nn.Module):
            def __init__(s, i, o, st):
                super().__init__()
                s.c1, s.b1 = nn.Conv2d(i, o, 3, st, 1, bias=False), nn.BatchNorm2d(o)
                s.c2, s.b2 = nn.Conv2d(o, o, 3, 1, 1, bias=False), nn.BatchNorm2d(o)
                s.d = None if st == 1 and i == o else nn.Sequential(nn.Conv2d(i, o, 1, st, bias=False), nn.BatchNorm2d(o))
            def forward(s, x):
                y = F.relu(s.b1(s.c1(x)))
                return F.relu(s.b2(s.c2(y)) + (x if s.d is None else s.d(x)))
        blocks = {18: [2, 2, 2, 2], 34: [3, 4, 6, 3]}[depth]
        m = nn.Module()
        m.conv1, m.bn1, m.relu = nn.Conv2d(3, 64, 7, 2, 3, bias=False), nn.BatchNorm2d(64), nn.ReLU()
        m.maxpool = nn.MaxPool2d(3, 2, 1)
        i = 64
        for l, (o, n) in enumerate(zip([64, 128, 256, 512], blocks)):
            layers = []
            for b in range(n):
                layers.append(Block(i, o, 2 if b == 0 and l > 0 else 1)); i = o
            setattr(m, "layer%d" % (l + 1), nn.Sequential(*layers))
    m.conv1 = nn.Conv2d(channels, 64, 7, 2, 3, bias=False)
    return m, src


class Net(nn.Module):
    def __init__(s, depth, channels):
        super().__init__()
        s.b, s.src = body(depth, channels)
        s.lat = nn.ModuleList([nn.Conv2d(c, 256, 1) for c in [64, 128, 256, 512]])
        s.smooth = nn.Conv2d(256, 256, 3, 1, 1)
        s.h = nn.Sequential(nn.Conv2d(256, 128, 3, 1, 1, bias=False), nn.BatchNorm2d(128), nn.ReLU(),
                            nn.Conv2d(128, 128, 3, 1, 1, bias=False), nn.BatchNorm2d(128), nn.ReLU(),
                            nn.Upsample(scale_factor=2, mode="bilinear", align_corners=False),
                            nn.Conv2d(128, 64, 1, bias=False), nn.BatchNorm2d(64), nn.ReLU(),
                            nn.Upsample(scale_factor=2, mode="bilinear", align_corners=False),
                            nn.Conv2d(64, 1, 1))

    def forward(s, x):
        b = s.b
        x = b.maxpool(b.relu(b.bn1(b.conv1(x))))
        c2 = b.layer1(x); c3 = b.layer2(c2); c4 = b.layer3(c3); c5 = b.layer4(c4)
        p = s.lat[3](c5)
        for lat, c in ((s.lat[2], c4), (s.lat[1], c3), (s.lat[0], c2)):
            p = lat(c) + F.interpolate(p, size=c.shape[-2:], mode="nearest")
        return s.h(s.smooth(p))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--device", default="cuda")
    ap.add_argument("--images", default="16,64,256,1024")
    ap.add_argument("--precision", default="fp32,fp16")
    ap.add_argument("--iterations", type=int, default=10)
    ap.add_argument("--out", default="runs/torch_reference.json")
    a = ap.parse_args()
    torch.backends.cudnn.benchmark = True
    rows = []
    print("%-4s %-5s %7s %12s" % ("net", "prec", "images", "images/s"))
    for name, depth, ch in (("gpn", 18, 4), ("ppn", 34, 2)):
        net = Net(depth, ch).to(a.device).eval()
        for prec in a.precision.split(","):
            dt = {"fp32": torch.float32, "fp16": torch.float16, "bf16": torch.bfloat16}[prec]
            net = net.to(dt)
            for n in map(int, a.images.split(",")):
                x = torch.rand(n, ch, 320, 320, device=a.device, dtype=dt)
                with torch.inference_mode():
                    for _ in range(3): net(x)
                    torch.cuda.synchronize()
                    t = time.perf_counter()
                    for _ in range(a.iterations): net(x)
                    torch.cuda.synchronize()
                    s = (time.perf_counter() - t) / a.iterations
                rows.append(dict(net=name, precision=prec, images=n, images_per_s=n / s, body=net.src, torch=torch.__version__))
                print("%-4s %-5s %7d %12.1f" % (name, prec, n, n / s), flush=True)
    json.dump({"benchmark": "torch_reference", "rows": rows}, open(a.out, "w"), indent=2)


if __name__ == "__main__":
    main()
