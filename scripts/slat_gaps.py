"""How wide the gaps between the vertical slats of the synthetic chairs are, in the unit frame
the models see (MODELS.md, "IGR's normal term: the slats of sixteen chairs open").

    python3 scripts/slat_gaps.py runs/long/synth [ID ...]
    python3 scripts/slat_gaps.py runs/long/test chair-test-s0-00000 chair-test-s0-00002

The folder is a `ggl data synth` output (`index.json` and the meshes). For each chair with a
vertically slatted back the gap is computed from the generator's parameters as
`crates/ggl-core/src/synth/chair.rs` places the slats (`seat_width`, `post_width`, `slats`,
`slat_width`), and brought into the unit frame by the mesh's scale: the width (z extent) of its
top 3 % in height, where only the back's top rail is, which spans `seat_width`. With
IDs it prints those chairs, without them every slatted chair and the quartiles. For
comparison: the 16^3 latent's cells are 0.125 wide, its feature grid's 0.0625. Plain Python,
no packages.
"""
import json
import struct
import sys


def top_width(path):
    """Extent along z of the top 3 % (in y) of a binary little-endian PLY written by ggl."""
    data = open(path, "rb").read()
    body = data.index(b"end_header\n") + len(b"end_header\n")
    count = int(data.split(b"element vertex ")[1].split(b"\n")[0])
    header = data[:body].decode("ascii")
    stride = 4 * header.split("element face")[0].count("property float")
    yz = [struct.unpack_from("<2f", data, body + stride * k + 4) for k in range(count)]
    y0, y1 = min(y for y, _ in yz), max(y for y, _ in yz)
    zs = [z for y, z in yz if y > y1 - 0.03 * (y1 - y0)]
    return max(zs) - min(zs)


def gap_in_mesh_frame(p):
    inner = p["seat_width"] / 2.0 - p["post_width"]
    n = p["slats"]
    spacing = 2.0 * inner / (n + 1)
    return spacing - min(p["slat_width"], spacing)


def main(folder, ids):
    index = json.load(open(f"{folder}/index.json"))
    rows = []
    for s in index["shapes"]:
        p = s["params"]
        if s["category"] != "chair" or p.get("back") != "vertical_slats":
            continue
        if ids and s["id"] not in ids:
            continue
        scale = top_width(f"{folder}/{s['file']}") / p["seat_width"]
        rows.append((s["id"], p["slats"], gap_in_mesh_frame(p) * scale))
    for sid, n, gap in rows:
        print(f"{sid}  {n} slats  gap {gap:.3f}")
    if not ids and rows:
        g = sorted(r[2] for r in rows)
        q = lambda f: g[min(len(g) - 1, int(f * len(g)))]
        print(
            f"{len(g)} slatted chairs: gap min {g[0]:.3f}, quartiles {q(0.25):.3f} "
            f"{q(0.5):.3f} {q(0.75):.3f}, max {g[-1]:.3f}; "
            f"{sum(x < 0.0625 for x in g)} under 0.0625, {sum(x > 0.125 for x in g)} over 0.125"
        )


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], set(sys.argv[2:]))
