"""Where a prepared chair's back has gaps between its slats, and what the training samples say
there (MODELS.md, "What limits the slats").

    python scripts/back_gaps.py runs/long/test-prepared/chair/chair-test-s0-00000.npz

The `.npz` is one shape of `ggl data prepare` (model frame, y up). The back is taken to be the
top quarter of the chair's height, its thickness the extent of its surface points along the
thinner horizontal axis. For bands across the back at five heights it prints, in bins of 0.01
along the back's width: `S` the surface points (`#` some, `.` none: a gap), `N`, `V`, `G` and `T` the
near-surface, volume, gap and thin-part samples' signs (the last two when the file has them,
`ggl data prepare --gap --thin`; `+` all outside, `-` all inside, `*` both, blank
none). Then the share of each kind of sample that falls in the gaps of the
back's middle (60-85 % of the height), and how many of a training step's 512 that makes.
Needs numpy; ggl itself does not use it.
"""
import sys

import numpy as np


def main(path):
    d = np.load(path)
    s = d["surface_points"]
    y0, y1 = s[:, 1].min(), s[:, 1].max()
    top = s[s[:, 1] > y0 + 0.75 * (y1 - y0)]
    ext = top.max(0) - top.min(0)
    thin = 0 if ext[0] < ext[2] else 2
    wide = 2 - thin
    lo, hi = top[:, thin].min(), top[:, thin].max()
    bins = np.arange(top[:, wide].min(), top[:, wide].max() + 0.01, 0.01)

    def in_band(p, fa, fb, margin=0.0):
        ya, yb = y0 + fa * (y1 - y0), y0 + fb * (y1 - y0)
        return (
            (p[:, 1] > ya)
            & (p[:, 1] < yb)
            & (p[:, thin] > lo - margin)
            & (p[:, thin] < hi + margin)
        )

    def occupancy(fa, fb):
        band = s[in_band(s, fa, fb, 0.01)]
        h, _ = np.histogram(band[:, wide], bins)
        return h > 0

    kinds = ["near", "volume"] + [k for k in ["gap", "thin"] if k + "_points" in d]
    for fa, fb in [(0.60, 0.65), (0.70, 0.75), (0.78, 0.82), (0.85, 0.88), (0.90, 0.93)]:
        print(f"band {fa:.2f}-{fb:.2f} of the height")
        print("S " + "".join("#" if o else "." for o in occupancy(fa, fb)))
        for name in kinds:
            p, f = d[name + "_points"], d[name + "_sdf"]
            m = in_band(p, fa, fb)
            idx = np.digitize(p[m][:, wide], bins) - 1
            line = ""
            for b in range(len(bins) - 1):
                sel = f[m][idx == b]
                if len(sel) == 0:
                    line += " "
                elif (sel < 0).all():
                    line += "-"
                elif (sel > 0).all():
                    line += "+"
                else:
                    line += "*"
            print(name[0].upper() + " " + line)

    gap = ~occupancy(0.60, 0.85)
    for name in kinds:
        p = d[name + "_points"]
        idx = np.digitize(p[:, wide], bins) - 1
        ok = in_band(p, 0.60, 0.85) & (idx >= 0) & (idx < len(gap))
        n = int(gap[idx[ok]].sum())
        print(
            f"{name} samples in the gaps: {n} of {len(p)} ({n / len(p):.4f}),"
            f" {512 * n / len(p):.1f} of a step's 512"
        )


if __name__ == "__main__":
    main(sys.argv[1])
