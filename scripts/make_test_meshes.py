"""Regenerate the textured test meshes in ``assets/meshes/`` (ours, AGPL-3.0).

Three small products drawn from numbers only, so anyone can rebuild them bit for bit:

- ``carton``: a 45 x 65 x 150 mm drink carton, written in millimetres (catalogue
  ``scale: 0.001``), each face mapped to its own cell of a photo-like label atlas;
- ``bottle``: a 64 x 215 mm PET bottle revolved from a profile (metres), label band,
  shoulder and cap in one wrap-around texture;
- ``pouch``: a 150 x 55 x 165 mm stand-up snack pouch (metres): super-elliptic cross
  sections that flatten into a sealed top seam.

Each is an OBJ with its MTL and PNG texture. Usage: ``python scripts/make_test_meshes.py
[--out assets/meshes]``.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import cv2
import numpy as np

OUT = Path(__file__).resolve().parents[1] / "assets" / "meshes"


# ----------------------------------------------------------------------- textures
def _gradient(h: int, w: int, top: tuple[int, ...], bottom: tuple[int, ...]) -> np.ndarray:
    t = np.linspace(0.0, 1.0, h)[:, None, None]
    img = (1 - t) * np.array(top, float) + t * np.array(bottom, float)
    return np.repeat(img, w, axis=1)


def _fruit(img: np.ndarray, cx: int, cy: int, r: int, color: tuple[int, ...]) -> None:
    """A shaded sphere with a highlight: reads like a photo of a fruit."""
    h, w = img.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w].astype(float)
    d = np.hypot(xx - cx, yy - cy) / r
    inside = d < 1.0
    light = np.clip(1.0 - np.hypot(xx - cx + 0.35 * r, yy - cy + 0.4 * r) / (1.6 * r), 0, 1)
    shade = (0.35 + 0.75 * light)[..., None] * np.array(color, float)
    spec = np.clip(1.0 - np.hypot(xx - cx + 0.4 * r, yy - cy + 0.45 * r) / (0.25 * r), 0, 1) ** 2
    shade = shade + 255.0 * spec[..., None] * 0.8
    img[inside] = np.clip(shade[inside], 0, 255)


def _text(img: np.ndarray, text: str, org: tuple[int, int], scale: float, color: tuple) -> None:
    thick = max(1, int(round(2.2 * scale)))
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_DUPLEX, scale, color, thick, cv2.LINE_AA)


def _barcode(img: np.ndarray, x0: int, y0: int, w: int, h: int, rng: np.random.Generator) -> None:
    cv2.rectangle(img, (x0, y0), (x0 + w, y0 + h), (255, 255, 255), -1)
    x = x0 + 4
    while x < x0 + w - 6:
        bw = int(rng.integers(1, 4))
        if rng.random() < 0.55:
            cv2.rectangle(img, (x, y0 + 3), (x + bw - 1, y0 + h - 3), (20, 20, 20), -1)
        x += bw


def _finish(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Camera-like softness and a low-frequency grain (small PNGs), then 8 bits (RGB)."""
    img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), 0.8)
    grain = cv2.resize(rng.normal(0.0, 3.0, (img.shape[0] // 8, img.shape[1] // 8, 3)),
                       (img.shape[1], img.shape[0]), interpolation=cv2.INTER_LINEAR)  # fmt: skip
    return np.clip(img + grain, 0, 255).astype(np.uint8)


def _label_panel(
    h: int, w: int, brand: str, fruit: tuple[int, ...], seed: int, claim: str = "100% JUICE"
) -> np.ndarray:
    """The front of a product: gradient, two fruits, a brand and a claim band (RGB)."""
    rng = np.random.default_rng(seed)
    img = _gradient(h, w, (250, 236, 190), (236, 140, 40))
    r = int(0.22 * min(w, h * 0.6))
    _fruit(img, int(0.38 * w), int(0.62 * h), r, fruit)
    _fruit(img, int(0.66 * w), int(0.70 * h), int(0.8 * r), tuple(int(0.8 * c) for c in fruit))
    img = img.astype(np.uint8)
    cv2.rectangle(img, (0, int(0.08 * h)), (w, int(0.26 * h)), (180, 20, 40), -1)
    _text(img, brand, (int(0.08 * w), int(0.21 * h)), w / 260.0, (255, 255, 255))
    _text(img, claim, (int(0.1 * w), int(0.9 * h)), w / 420.0, (60, 20, 10))
    return _finish(img, rng)


# ----------------------------------------------------------------------- OBJ writer
def write_obj(out: Path, name: str, V: np.ndarray, UV: np.ndarray, F: np.ndarray, tex: np.ndarray):
    """``name``.obj / .mtl / .png; V (n, 3), UV (n, 2) with v up, F (m, 3) counter-clockwise
    seen from outside."""
    out.mkdir(parents=True, exist_ok=True)
    lines = [f"# {name}: lightgrasp test mesh (AGPL-3.0), scripts/make_test_meshes.py",
             f"mtllib {name}.mtl", f"o {name}"]  # fmt: skip
    lines += [f"v {x:.6g} {y:.6g} {z:.6g}" for x, y, z in V]
    lines += [f"vt {u:.5f} {v:.5f}" for u, v in UV]
    lines.append(f"usemtl {name}")
    lines += [f"f {a + 1}/{a + 1} {b + 1}/{b + 1} {c + 1}/{c + 1}" for a, b, c in F]
    (out / f"{name}.obj").write_text("\n".join(lines) + "\n", encoding="utf-8")
    mtl = f"newmtl {name}\nKa 1 1 1\nKd 1 1 1\nKs 0.2 0.2 0.2\nNs 20\nmap_Kd {name}.png\n"
    (out / f"{name}.mtl").write_text(mtl, encoding="utf-8")
    ok, buf = cv2.imencode(
        ".png", cv2.cvtColor(tex, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_PNG_COMPRESSION, 9]
    )
    assert ok
    (out / f"{name}.png").write_bytes(buf.tobytes())


# ----------------------------------------------------------------------- carton
def carton() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """45 x 65 x 150 mm box (millimetres), origin at the bottom centre."""
    dx, dy, dz = 45.0, 65.0, 150.0
    # cells of a 4 x 2 atlas: (col, row) per face, row 0 at the bottom of the image
    faces = {  # outward normal: corners (counter-clockwise seen from outside)
        "front": ((-1, 1, 0), (-1, -1, 0), (-1, -1, 1), (-1, 1, 1)),  # -x, the camera side
        "back": ((1, -1, 0), (1, 1, 0), (1, 1, 1), (1, -1, 1)),
        "left": ((1, 1, 0), (-1, 1, 0), (-1, 1, 1), (1, 1, 1)),  # +y
        "right": ((-1, -1, 0), (1, -1, 0), (1, -1, 1), (-1, -1, 1)),  # -y
        "top": ((-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)),
        "bottom": ((-1, 1, 0), (1, 1, 0), (1, -1, 0), (-1, -1, 0)),
    }
    cells = {"front": (0, 0), "back": (1, 0), "left": (2, 0), "right": (3, 0),
             "top": (0, 1), "bottom": (1, 1)}  # fmt: skip
    V, UV, F = [], [], []
    for face, corners in faces.items():
        c, r = cells[face]
        k = len(V)
        for sx, sy, sz in corners:
            V.append((sx * dx / 2, sy * dy / 2, sz * dz))
        u0, v0 = c / 4.0, (0.0 if r == 0 else 0.8)
        hgt = 0.8 if r == 0 else 0.2
        wid = 0.25
        UV += [(u0 + 0.005, v0 + 0.005), (u0 + wid - 0.005, v0 + 0.005),
               (u0 + wid - 0.005, v0 + hgt - 0.005), (u0 + 0.005, v0 + hgt - 0.005)]  # fmt: skip
        F += [(k, k + 1, k + 2), (k, k + 2, k + 3)]
    W, H, cw = 512, 320, 128
    rng = np.random.default_rng(11)
    tex = np.full((H, W, 3), 235, np.uint8)
    ch = int(0.8 * H)  # the four side cells span the bottom 80 % of the image
    tex[H - ch :, 0:cw] = _label_panel(ch, cw, "SUNNY", (255, 150, 20), 1)
    tex[H - ch :, cw : 2 * cw] = _label_panel(ch, cw, "SUNNY", (120, 200, 40), 2)
    for x0, seed in ((2 * cw, 3), (3 * cw, 4)):
        side = _finish(_gradient(ch, cw, (245, 240, 220), (230, 200, 150)), rng)
        _text(side, "Orange", (15, 60), 0.5, (120, 40, 10))
        for k in range(6):
            y = 85 + 20 * k
            cv2.line(side, (12, y), (116, y), (150, 110, 80), 1)
        _barcode(side, 20, ch - 65, 85, 40, np.random.default_rng(seed))
        tex[H - ch :, x0 : x0 + cw] = side
    tex[: H - ch, : 2 * cw] = (250, 250, 245)
    cv2.circle(tex, (cw // 2, (H - ch) // 2), 20, (90, 90, 200), -1, cv2.LINE_AA)  # the cap
    return np.array(V), np.array(UV), np.array(F), tex


# ----------------------------------------------------------------------- revolved
def revolve(
    profile: list[tuple[float, float, float]], sections: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rings of a surface of revolution / super-elliptic sections.

    ``profile`` rows are (half depth a, half width b, z) from bottom to top, each ring
    ``|x/a|^p + |y/b|^p = 1`` with p = 2 when a == b. The seam is at the back (+x) so
    the front (-x) is the middle of the texture (u = 0.5); the bottom and top are
    closed by fans around the axis.
    """
    z = np.array([p[2] for p in profile])
    ab = np.array([(p[0], p[1]) for p in profile])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(z), np.diff(ab[:, 0])))])
    v = arc / arc[-1]
    th = np.linspace(0.0, 2.0 * math.pi, sections + 1)
    c, s = np.cos(th), np.sin(th)
    p = 2.0
    if not np.allclose(ab[:, 0], ab[:, 1]):
        p = 2.6
    cx = np.sign(c) * np.abs(c) ** (2.0 / p)
    sy = np.sign(s) * np.abs(s) ** (2.0 / p)
    V, UV = [], []
    for (a, b), zz, vv in zip(ab, z, v, strict=True):
        for k in range(sections + 1):
            V.append((a * cx[k], b * sy[k], zz))
            UV.append((k / sections, 0.02 + 0.96 * vv))
    n = sections + 1
    F = []
    for i in range(len(profile) - 1):
        for k in range(sections):
            a0, a1 = i * n + k, i * n + k + 1
            b0, b1 = a0 + n, a1 + n
            F += [(a0, a1, b1), (a0, b1, b0)]
    for ring, zz, vv, up in ((0, z[0], 0.0, False), (len(profile) - 1, z[-1], 1.0, True)):
        centre = len(V)
        V.append((0.0, 0.0, zz))
        UV.append((0.5, vv))
        for k in range(sections):
            a0, a1 = ring * n + k, ring * n + k + 1
            F.append((centre, a0, a1) if up else (centre, a1, a0))
    return np.array(V), np.array(UV), np.array(F)


def bottle() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """64 x 215 mm PET bottle (metres)."""
    r, prof = 0.032, []
    for zz in np.linspace(0.0, 0.14, 8):
        rr = r * (0.93 if zz in (0.0,) else 1.0)
        prof.append((rr, rr, float(zz)))
    for t in np.linspace(0.0, 1.0, 9)[1:]:  # shoulder: a quarter cosine to the neck
        rr = 0.013 + (r - 0.013) * 0.5 * (1 + math.cos(math.pi * t))
        prof.append((rr, rr, 0.14 + 0.045 * t))
    prof += [(0.013, 0.013, 0.195), (0.0155, 0.0155, 0.196), (0.0155, 0.0155, 0.215)]
    V, UV, F = revolve(prof, 48)
    W, H = 512, 256
    rng = np.random.default_rng(5)
    tex = _gradient(H, W, (40, 90, 170), (150, 205, 235))  # top of the image = cap end
    z = np.array([p[2] for p in prof])
    a = np.array([p[0] for p in prof])
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(z), np.diff(a)))])

    def row(zz: float) -> int:  # image row of a height on the body
        vv = 0.02 + 0.96 * np.interp(zz, z, arc) / arc[-1]
        return int(round((1.0 - vv) * H))

    band = _label_panel(row(0.03) - row(0.125), W // 2, "AQUA", (90, 190, 250), 7)
    band = np.concatenate([band, band], axis=1)  # twice around the bottle
    tex[row(0.125) : row(0.125) + band.shape[0]] = band
    tex[: row(0.1955)] = (20, 60, 150)  # cap
    return V, UV, F, _finish(tex, rng)


def pouch() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """150 x 55 x 165 mm stand-up pouch (metres): a flat gusset bottom, a sealed top."""
    prof = []
    for t in np.linspace(0.0, 1.0, 14):
        zz = 0.165 * t
        a = 0.0275 * (1.0 - t**2.2) ** 0.6 + 0.0015  # half depth: flat at the seam
        b = 0.075 * (0.96 + 0.04 * math.sin(math.pi * t))
        prof.append((a, b, float(zz)))
    V, UV, F = revolve(prof, 64)
    W, H = 512, 256
    front = _label_panel(H, W // 2, "CRISPS", (240, 200, 60), 9, claim="SEA SALT")
    back = _finish(_gradient(H, W // 2, (250, 230, 120), (220, 160, 30)), np.random.default_rng(3))
    _barcode(back, 100, 150, 60, 35, np.random.default_rng(8))
    tex = np.concatenate([back[:, W // 4 :], front, back[:, : W // 4]], axis=1)
    return V, UV, F, tex


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    for name, make in (("carton", carton), ("bottle", bottle), ("pouch", pouch)):
        V, UV, F, tex = make()
        write_obj(args.out, name, V, UV, F, tex)
        size = sum((args.out / f"{name}.{e}").stat().st_size for e in ("obj", "mtl", "png"))
        print(f"{name}: {len(V)} vertices, {len(F)} faces, {size / 1024:.0f} KB")


if __name__ == "__main__":
    main()
