"""The illumination model, evaluated at one point (per vertex, per face or per pixel).

Materials come as tables (shade.lighting.Materials: one row per material, ka, ks, ns) and a
material index m per point; kd comes per point, since vertex colours, face colours and textures
vary it within a material. The lights and the viewer come as shade.lighting.Lights, whose table
holds one LIGHT record per light (kind, position, direction, Il, atten, cos_cutoff, exponent).

    I = ka Ia + sum_l fatt_l spot_l Il ( kd max(N.L, 0) + ks max(V.R, 0)^ns )

Specular only where N.L > 0; R = 2 (N.L) N - L (phong) or N.H, H = normalize(L + V) (blinn).
A zero normal gives ambient only. The result is clamped to [0, 1] per channel.
"""
import math

from ..lighting import DIRECTIONAL, SPOT
from . import jit


@jit(inline="always")
def _clamp01(x):
    return min(max(x, 0.0), 1.0)


@jit(inline="always")
def power(x, ns):
    """x^ns for x >= 0, with x^0 = 1: by repeated squaring when ns is a whole number up to 1024
    (a handful of multiplies instead of pow's exp/log), else pow."""
    n = int(ns)
    if n != ns or n > 1024:
        return x ** ns
    r = 1.0
    while n > 0:
        if n & 1:
            r *= x
        x *= x
        n >>= 1
    return r


@jit(inline="always")  # a call per pixel would pay reference counting on its array arguments
def _light(px, py, pz, nx, ny, nz, kdr, kdg, kdb, m, mat, lights, split):
    """The model at P with normal N, diffuse reflectance kd and material m of the tables mat
    (Materials), lit by lights (Lights), unclamped: (r, g, b) and, when split (a compile-time
    constant), the specular part apart: (ambient + diffuse, specular); else (all, 0)."""
    ka, ks, ns, Ia = mat.ka, mat.ks, mat.ns, lights.Ia
    table = lights.table
    r = ka[m, 0] * Ia[0]
    g = ka[m, 1] * Ia[1]
    b = ka[m, 2] * Ia[2]
    sr = sg = sb = 0.0
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nn > 0.0:
        nx /= nn
        ny /= nn
        nz /= nn
        # V: toward the viewer; the "distant viewer" uses one constant direction Vd
        vx, vy, vz = lights.Vd[0], lights.Vd[1], lights.Vd[2]
        if not lights.infinite:
            ex, ey, ez = lights.eye[0] - px, lights.eye[1] - py, lights.eye[2] - pz
            el = math.sqrt(ex * ex + ey * ey + ez * ez)
            if el > 0.0:
                vx, vy, vz = ex / el, ey / el, ez / el
        if lights.two_sided and nx * vx + ny * vy + nz * vz < 0.0:
            nx, ny, nz = -nx, -ny, -nz
        for l in range(table.shape[0]):
            light = table[l]
            kind = light.kind
            fatt = 1.0
            spot = 1.0
            if kind == DIRECTIONAL:  # L = -direction, toward the light
                lx, ly, lz = -light.direction[0], -light.direction[1], -light.direction[2]
            else:
                lx, ly, lz = light.position[0] - px, light.position[1] - py, light.position[2] - pz
                d = math.sqrt(lx * lx + ly * ly + lz * lz)
                if d == 0.0:
                    continue  # the light sits on the surface point: L is undefined
                lx, ly, lz = lx / d, ly / d, lz / d
                att = light.atten
                fatt = min(1.0, 1.0 / (att[0] + att[1] * d + att[2] * d * d))
                if kind == SPOT:
                    D = light.direction
                    c = -(lx * D[0] + ly * D[1] + lz * D[2])
                    if c < light.cos_cutoff:
                        continue  # outside the cone
                    spot = power(max(c, 0.0), light.exponent)
            NL = nx * lx + ny * ly + nz * lz
            if NL <= 0.0:
                continue
            if lights.blinn:
                hx, hy, hz = lx + vx, ly + vy, lz + vz
                hl = math.sqrt(hx * hx + hy * hy + hz * hz)
                NH = (nx * hx + ny * hy + nz * hz) / hl if hl > 0.0 else 0.0
                s = power(max(NH, 0.0), ns[m])
            else:
                Rx, Ry, Rz = 2.0 * NL * nx - lx, 2.0 * NL * ny - ly, 2.0 * NL * nz - lz
                s = power(max(Rx * vx + Ry * vy + Rz * vz, 0.0), ns[m])
            f = fatt * spot
            Il = light.Il
            if split:
                r += f * Il[0] * kdr * NL
                g += f * Il[1] * kdg * NL
                b += f * Il[2] * kdb * NL
                sr += f * Il[0] * ks[m, 0] * s
                sg += f * Il[1] * ks[m, 1] * s
                sb += f * Il[2] * ks[m, 2] * s
            else:
                r += f * Il[0] * (kdr * NL + ks[m, 0] * s)
                g += f * Il[1] * (kdg * NL + ks[m, 1] * s)
                b += f * Il[2] * (kdb * NL + ks[m, 2] * s)
    return r, g, b, sr, sg, sb


@jit(inline="always")
def illuminate(px, py, pz, nx, ny, nz, kdr, kdg, kdb, m, mat, lights):
    """RGB intensity at world point P with normal N (normalised here) and diffuse reflectance kd,
    material m of the tables mat (Materials), lit by lights (Lights). Returns a clamped (r, g, b)."""
    r, g, b, _, _, _ = _light(px, py, pz, nx, ny, nz, kdr, kdg, kdb, m, mat, lights, False)
    return _clamp01(r), _clamp01(g), _clamp01(b)


@jit(inline="always")
def texel(tex, tinfo, m, u, v):
    """Material m's texture at (u, v), bilinear between the four nearest texel centres, repeating
    (u right, v up from the image's bottom row, as OBJ and trimesh's glTF give them). tex holds
    every texture's float RGB rows one after another; tinfo[m] = (offset, width, height)."""
    off, W, H = tinfo[m, 0], tinfo[m, 1], tinfo[m, 2]
    x = u * W - 0.5
    y = (1.0 - v) * H - 0.5
    fx, fy = math.floor(x), math.floor(y)
    ax, ay = x - fx, y - fy
    x0, y0 = int(fx) % W, int(fy) % H
    x1, y1 = (x0 + 1) % W, (y0 + 1) % H
    i00, i10 = off + 3 * (y0 * W + x0), off + 3 * (y0 * W + x1)
    i01, i11 = off + 3 * (y1 * W + x0), off + 3 * (y1 * W + x1)
    w00, w10, w01, w11 = (1 - ax) * (1 - ay), ax * (1 - ay), (1 - ax) * ay, ax * ay
    return (w00 * tex[i00] + w10 * tex[i10] + w01 * tex[i01] + w11 * tex[i11],
            w00 * tex[i00 + 1] + w10 * tex[i10 + 1] + w01 * tex[i01 + 1] + w11 * tex[i11 + 1],
            w00 * tex[i00 + 2] + w10 * tex[i10 + 2] + w01 * tex[i01 + 2] + w11 * tex[i11 + 2])


@jit(nogil=True, _nrt=False)
def shade_points(w, workers, P, N, KD, M, mat, lights, out):
    """out[i] = illuminate(P[i], N[i], KD[i], material M[i]) over chunk w of the points: Gouraud's
    vertex intensities."""
    n = P.shape[0]
    for i in range(w * n // workers, (w + 1) * n // workers):
        out[i, 0], out[i, 1], out[i, 2] = illuminate(
            P[i, 0], P[i, 1], P[i, 2], N[i, 0], N[i, 1], N[i, 2], KD[i, 0], KD[i, 1], KD[i, 2], M[i], mat, lights)


@jit(nogil=True, _nrt=False)
def shade_faces(w, workers, V, F, Nf, KD, M, mat, lights, out):
    """out[f] = illuminate((v0 + v1 + v2) / 3, Nf[f], KD[f], material M[f]) over chunk w of the
    faces: flat's one intensity per triangle."""
    n = F.shape[0]
    for f in range(w * n // workers, (w + 1) * n // workers):
        a, b, c = F[f, 0], F[f, 1], F[f, 2]
        out[f, 0], out[f, 1], out[f, 2] = illuminate(
            (V[a, 0] + V[b, 0] + V[c, 0]) / 3.0, (V[a, 1] + V[b, 1] + V[c, 1]) / 3.0,
            (V[a, 2] + V[b, 2] + V[c, 2]) / 3.0, Nf[f, 0], Nf[f, 1], Nf[f, 2], KD[f, 0], KD[f, 1], KD[f, 2], M[f],
            mat, lights)


@jit(nogil=True, _nrt=False)
def shade_points_split(w, workers, P, N, KD, M, mat, lights, out):
    """out[i] = (clamp(ambient + diffuse), clamp(specular)) at P[i], N[i], KD[i], material M[i]:
    textured Gouraud's two vertex colours (the texture multiplies the first; the second is added)."""
    n = P.shape[0]
    for i in range(w * n // workers, (w + 1) * n // workers):
        r, g, b, sr, sg, sb = _light(P[i, 0], P[i, 1], P[i, 2], N[i, 0], N[i, 1], N[i, 2], KD[i, 0], KD[i, 1],
                                     KD[i, 2], M[i], mat, lights, True)
        out[i, 0], out[i, 1], out[i, 2] = _clamp01(r), _clamp01(g), _clamp01(b)
        out[i, 3], out[i, 4], out[i, 5] = _clamp01(sr), _clamp01(sg), _clamp01(sb)


@jit(nogil=True, _nrt=False)
def sample_points(w, workers, uv, M, tex, tinfo, out):
    """out[i] = texel(material M[i], uv[i]) over chunk w (flat's texture at each centroid)."""
    n = uv.shape[0]
    for i in range(w * n // workers, (w + 1) * n // workers):
        out[i, 0], out[i, 1], out[i, 2] = texel(tex, tinfo, M[i], uv[i, 0], uv[i, 1])
