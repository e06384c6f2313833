"""Directional albedo of glTF 2.0's metallic-roughness BSDF (Appendix B), in f64 by quadrature.

Independent of illum's code: written from the specification's formulas, integrated with
Gauss-Legendre rules (numpy), and checked in as albedo.csv for src/trace/bsdf/gltf_tests.rs.
Run: python3 tests/data/gltf-bsdf-albedo/albedo.py > tests/data/gltf-bsdf-albedo/albedo.csv

albedo(wo) = ∫ f(wo, wi) cos θi dωi, split in its two parts:
- diffuse (1 − m)(1 − F_d(v·h)) base/π: over wi, in (cos²θi, φi), where the cosine-weighted
  measure is uniform (cos θi dωi = ½ d(cos²θi) dφi);
- specular F(v·h) D(h) V(l, v): over half vectors h, in (ξ, φh) with tan²θh = α² ξ / (1 − ξ),
  where GGX's projected distribution is uniform (D cos θh dωh = dξ dφh / 2π), and
  dωi = 4 (v·h) dωh. For each φh the ξ range stops where the reflected direction reaches the
  horizon (found by bisection), so no discontinuity lies inside a rule.
"""

import numpy as np

BASE = np.array([1.0, 0.5, 0.0])
METALLIC = [0.0, 0.5, 1.0]
ROUGHNESS = [0.1, 0.3, 0.6, 1.0]
COS_O = [1.0, 0.7, 0.4, 0.15]
N = 256


def rule(n, a, b):
    x, w = np.polynomial.legendre.leggauss(n)
    return 0.5 * (b - a) * x + 0.5 * (b + a), 0.5 * (b - a) * w


def schlick(f0, c):
    return f0 + (1.0 - f0) * (1.0 - c) ** 5


def visibility(a2, ci, co):
    return 0.5 / (ci * np.sqrt(co * co * (1 - a2) + a2) + co * np.sqrt(ci * ci * (1 - a2) + a2))


def albedo(metallic, roughness, cos_o):
    a = roughness * roughness
    a2 = a * a
    wo = np.array([np.sqrt(1 - cos_o * cos_o), 0.0, cos_o])
    f0 = 0.04 * (1 - metallic) + BASE * metallic

    # Diffuse: s = cos²θi, φi.
    total = np.zeros(3)
    phis, wphi = rule(N, 0.0, 2 * np.pi)
    ss, ws = rule(N, 0.0, 1.0)
    for s, w1 in zip(ss, ws):
        ci = np.sqrt(s)
        si = np.sqrt(1 - s)
        wi = np.stack([si * np.cos(phis), si * np.sin(phis), np.full_like(phis, ci)])
        h = wi + wo[:, None]
        h /= np.linalg.norm(h, axis=0)
        vh = wo @ h
        fd = (1 - schlick(0.04, vh)) / np.pi
        total += (1 - metallic) * BASE * np.sum(fd * wphi) * 0.5 * w1

    # Specular: ξ, φh (vectorised over φh; the bisection runs on every φh at once).
    def h_of(xi, phi):
        t2 = a2 * xi / (1 - xi)
        ch = 1 / np.sqrt(1 + t2)
        sh = np.sqrt(1 - ch * ch)
        return np.array([sh * np.cos(phi), sh * np.sin(phi), ch])

    def wi_z(xi, phi):
        h = h_of(xi, phi)
        return 2 * (wo @ h) * h[2] - wo[2]

    top = np.full_like(phis, 1.0 - 1e-15)
    below = wi_z(top, phis) < 0
    lo, hi = np.zeros_like(phis), top.copy()
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        up = wi_z(mid, phis) > 0
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    end = np.where(below, lo, top)
    x, w = np.polynomial.legendre.leggauss(N)
    xi = 0.5 * end[:, None] * (x[None, :] + 1)  # [φ, ξ]
    wx = 0.5 * end[:, None] * w[None, :]
    phi = np.broadcast_to(phis[:, None], xi.shape)
    h = h_of(xi, phi)  # [3, φ, ξ]
    vh = np.einsum("k,kij->ij", wo, h)
    wiz = 2 * vh * h[2] - wo[2]
    ok = (wiz > 0) & (vh > 0)
    # f cos θi dωi = F D V cos θi 4 (v·h) dωh and dωh = dξ dφ / (2π D cos θh).
    vis = visibility(a2, np.where(ok, wiz, 1.0), wo[2])
    g = np.where(ok, vis * wiz * 4 * vh / h[2], 0.0) * wx * wphi[:, None] / (2 * np.pi)
    for c in range(3):
        total[c] += np.sum(schlick(f0[c], vh) * g)
    return total


print("# metallic,roughness,cos_o,albedo_r,albedo_g,albedo_b  (base colour 1, 0.5, 0)")
for m in METALLIC:
    for r in ROUGHNESS:
        for c in COS_O:
            al = albedo(m, r, c)
            print(f"{m},{r},{c},{al[0]:.6f},{al[1]:.6f},{al[2]:.6f}")
