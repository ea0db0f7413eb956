"""The illumination model, evaluated at one point (per vertex, per face or per pixel).

Materials come as tables (shade.lighting.Materials: one row per material, ka, ks, ns) and a
material index m per point; kd comes per point, since vertex colours, face colours and textures
vary it within a material. The lights and the viewer come as shade.lighting.Lights, whose table
holds one LIGHT record per light (kind, position, direction, Il, atten, cos_cutoff, exponent).

    I = ka Ia + sum_l fatt_l spot_l Il ( kd max(N.L, 0) + ks max(V.R, 0)^ns )

Specular only where N.L > 0; R = 2 (N.L) N - L (phong) or N.H, H = normalize(L + V) (blinn).
A zero normal gives ambient only. The result is clamped to [0, 1] per channel.

illuminate and _light evaluate it at one point in float64 (OpenGL's vertices, the exact image of
the error view, textured vertices and faces); light_row evaluates the same formula for a row of
pixels at once, in float32 vector code: Phong's deferred lighting, and through light_points flat's
faces and Gouraud's vertices.
"""
import math

import numpy as np

from ..lighting import DIRECTIONAL, SPOT
from . import call_at8, entry, jit, part, variant


@part(_nrt=False)
def _clamp01(x):
    return min(max(x, 0.0), 1.0)


@part(_nrt=False)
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


@part(_nrt=False)
def _colours(m, cr, cg, cb, mat):
    """Material m's ka, kd, ks, ke (mat: Materials) at a point whose own colour is c: each from the
    material's table, or c where its track bit says the point's colour replaces it (shade's
    materials: kd; OpenGL's colour material: the colours glColorMaterial names)."""
    t = mat.track[m]
    ka = (cr, cg, cb) if t & 1 else (mat.ka[m, 0], mat.ka[m, 1], mat.ka[m, 2])
    kd = (cr, cg, cb) if t & 2 else (mat.kdm[m, 0], mat.kdm[m, 1], mat.kdm[m, 2])
    ks = (cr, cg, cb) if t & 4 else (mat.ks[m, 0], mat.ks[m, 1], mat.ks[m, 2])
    ke = (cr, cg, cb) if t & 8 else (mat.ke[m, 0], mat.ke[m, 1], mat.ke[m, 2])
    return ka, kd, ks, ke


@part(_nrt=False)
def _light(px, py, pz, nx, ny, nz, cr, cg, cb, m, mat, lights, split):
    """The model at P with normal N, the point's colour c (its kd, for shade's materials) and
    material m of the tables mat (Materials), lit by lights (Lights), unclamped: (r, g, b) and,
    when split, the specular part apart: (emission + ambient + diffuse, specular); else (all, 0).
    OpenGL's equation, of which shade's is the case Ial = 0, Isl = Il, ke = 0, fatt <= 1:
        ke + ka Ia + sum_l fatt spot (ka Ial + kd Il max(N.L, 0) + [N.L > 0] ks Isl s^ns)
    N is used as given when lights.unit is False (OpenGL without GL_NORMALIZE), else made unit."""
    (kar, kag, kab), (kdr, kdg, kdb), (ksr, ksg, ksb), (ker, keg, keb) = _colours(m, cr, cg, cb, mat)
    ns, Ia = mat.ns, lights.Ia
    table = lights.table
    r = ker + kar * Ia[0]
    g = keg + kag * Ia[1]
    b = keb + kab * Ia[2]
    sr = sg = sb = 0.0
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if nn > 0.0:
        if lights.unit:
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
                fatt = 1.0 / (att[0] + att[1] * d + att[2] * d * d)
                if not light.unclamped:
                    fatt = min(1.0, fatt)
                if kind == SPOT:
                    D = light.direction
                    c = -(lx * D[0] + ly * D[1] + lz * D[2])
                    if c < light.cos_cutoff:
                        continue  # outside the cone
                    spot = power(max(c, 0.0), light.exponent)
            f = fatt * spot
            Ial = light.Ial
            r += f * Ial[0] * kar  # OpenGL's per-light ambient (0 for shade's lights)
            g += f * Ial[1] * kag
            b += f * Ial[2] * kab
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
            Il, Isl = light.Il, light.Isl
            if split:
                r += f * Il[0] * kdr * NL
                g += f * Il[1] * kdg * NL
                b += f * Il[2] * kdb * NL
                sr += f * Isl[0] * ksr * s
                sg += f * Isl[1] * ksg * s
                sb += f * Isl[2] * ksb * s
            elif Isl[0] == Il[0] and Isl[1] == Il[1] and Isl[2] == Il[2]:  # one intensity (shade's lights)
                r += f * Il[0] * (kdr * NL + ksr * s)
                g += f * Il[1] * (kdg * NL + ksg * s)
                b += f * Il[2] * (kdb * NL + ksb * s)
            else:
                r += f * (Il[0] * kdr * NL + Isl[0] * ksr * s)
                g += f * (Il[1] * kdg * NL + Isl[1] * ksg * s)
                b += f * (Il[2] * kdb * NL + Isl[2] * ksb * s)
    return r, g, b, sr, sg, sb


@part(_nrt=False)
def illuminate(px, py, pz, nx, ny, nz, kdr, kdg, kdb, m, mat, lights):
    """RGB intensity at world point P with normal N (normalised here) and diffuse reflectance kd,
    material m of the tables mat (Materials), lit by lights (Lights). Returns a clamped (r, g, b)."""
    r, g, b, _, _, _ = _light(px, py, pz, nx, ny, nz, kdr, kdg, kdb, m, mat, lights, False)
    return _clamp01(r), _clamp01(g), _clamp01(b)


@part(_nrt=False)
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
    """out[i] = illuminate(P[i], N[i], KD[i], material M[i]) over chunk w of the points, in float64:
    OpenGL's vertex intensities (shade.gl), the error view's exact image, the trace's triangle."""
    n = P.shape[0]
    for i in range(w * n // workers, (w + 1) * n // workers):
        out[i, 0], out[i, 1], out[i, 2] = illuminate(
            P[i, 0], P[i, 1], P[i, 2], N[i, 0], N[i, 1], N[i, 2], KD[i, 0], KD[i, 1], KD[i, 2], M[i], mat, lights)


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


FAST = {"contract"}
"""The deferred pass's fastmath flags: fused multiply-adds only. The loops are vector code without
any (none is a reduction); reassociation or approximate functions would make a pixel's bits depend
on whether it falls in a loop's vector body or its scalar remainder, so a trace of one face would
not give the rendered pixel's bits."""

GBUF = 12
"""The deferred G-buffer's float32 channels per pixel: N (interpolated, not yet unit), (P - eye) /
Lights.scale, kd and T, the texture's colour (textured Phong only)."""

WORK = 20
"""The float32 work rows of the deferred pass (light_row): V, D, S, ke + ka Ia, ks, ns, the spot
factor, ka (OpenGL's per-light ambient)."""

CHUNK = 256
"""Pixels lit together (light_row): the work rows of a chunk stay in the L1 cache."""

TINY = 2.0 ** -63
"""The smallest power _powi gives: its square is float32's smallest normal number, 2^-126."""


@jit(inline="always")
def _powi(x, k):
    """x^k for a whole k from 0 to 2047, x in [0, 1], x^0 = 1 (power()): repeated squaring unrolled
    over the 11 bits, the same products in the same order, branch-free; x is squared only while k
    has higher bits. Every square and product is kept at least TINY (2^-63), so none is subnormal
    (a subnormal product costs a hundred cycles or more on x86): a power below 2^-63 (about 1e-19)
    comes out as 2^-63."""
    tiny = np.float32(TINY)
    x = max(x, tiny)
    r = x if k & 1 else np.float32(1.0)
    for bit in range(1, 11):  # a constant trip count: unrolled, so the pixel loop stays vector code
        x = max(x * x, tiny) if k >> bit else x
        r = max(r * x, tiny) if (k >> bit) & 1 else r
    return r


@jit(inline="always")
def _to_light(i, Px, Py, Pz, plx, ply, plz, pw):
    """L = (Pl - pw P) / d toward the light from pixel i, and d = |Pl - pw P| (a directional light:
    Pl = -direction, pw = 0, so d = 1); L = 0 where d = 0 (the light on the surface point)."""
    zero, one = np.float32(0.0), np.float32(1.0)
    qx, qy, qz = plx - pw * Px[i], ply - pw * Py[i], plz - pw * Pz[i]
    d = math.sqrt(qx * qx + qy * qy + qz * qz)
    idd = one / d if d > zero else zero
    return qx * idd, qy * idd, qz * idd, d


@jit(inline="always")
def _light_pixel(i, whole, blinn, G, V, M, acc, F, light):
    """One light's term at pixel i, added to the diffuse and specular rows acc: straight-line code
    for every kind of light, so the pixel loop is vector code:
        fatt F[i] [N.L > 0] (kd Il N.L + ks Isl s^ns)
    with L, d from _to_light, fatt = min(fmax, 1/(a0 + a1 d + a2 d^2)) (fmax 1, or inf for OpenGL's
    lights; 0 where d = 0), F[i] the spot factor (1 for other lights), s = max(V.R, 0) (R = 2 (N.L)
    N - L) or max(N.H, 0) (blinn). whole: every ns a whole number (_powi), else pow; whole and blinn
    are constants where this is inlined. G: the rows N, P, kd; V: V; M: ks, ns; light: its float32
    numbers (Pl, pw, a0 a1 a2, fmax, Il, Isl). (OpenGL's per-light ambient has a loop of its own in
    light_row, run only for a light that has one: its ka rows here would cost this loop its vector
    code.)"""
    zero, one, two = np.float32(0.0), np.float32(1.0), np.float32(2.0)
    Nx, Ny, Nz, Px, Py, Pz, kr, kg, kb = G
    Vx, Vy, Vz = V
    Kr, Kg, Kb, E = M
    Dr, Dg, Db, Sr, Sg, Sb = acc
    plx, ply, plz, pw, a0, a1, a2, fmax, il0, il1, il2, is0, is1, is2 = light
    lx, ly, lz, d = _to_light(i, Px, Py, Pz, plx, ply, plz, pw)
    nx, ny, nz = Nx[i], Ny[i], Nz[i]
    nl = nx * lx + ny * ly + nz * lz
    vx, vy, vz = Vx[i], Vy[i], Vz[i]
    if blinn:
        hx, hy, hz = lx + vx, ly + vy, lz + vz
        hl = math.sqrt(hx * hx + hy * hy + hz * hz)
        x = max((nx * hx + ny * hy + nz * hz) / hl if hl > zero else zero, zero)
    else:
        rx, ry, rz = two * nl * nx - lx, two * nl * ny - ly, two * nl * nz - lz
        x = max(rx * vx + ry * vy + rz * vz, zero)
    s = _powi(x, np.int32(E[i])) if whole else x ** E[i]
    f = min(fmax, one / (a0 + a1 * d + a2 * d * d)) * F[i] if d > zero and nl > zero else zero
    fr, fg, fb = f * il0, f * il1, f * il2
    Dr[i] += fr * kr[i] * nl
    Dg[i] += fg * kg[i] * nl
    Db[i] += fb * kb[i] * nl
    fr, fg, fb = f * is0, f * is1, f * is2
    Sr[i] += fr * Kr[i] * s
    Sg[i] += fg * Kg[i] * s
    Sb[i] += fb * Kb[i] * s


LIGHT_ROW_NAMES = {(True, False): "lean", (True, True): "lean_blinn", (False, False): "general"}
"""The variants of light_row by (lean, blinn): their names (kernels.variant, warmup.precompile)."""


def make_light_row(lean, blinn=False):
    """light_row, the deferred Phong lighting of a band row, as one of its variants: lean (no spot
    light, no per-light ambient, every ns a whole number up to 1024: what shade's default scene and
    most others have) with the specular model a constant (BLINN), or the general one (lean=False),
    which tests all of that per light at run time. Each variant is a kernel of its own, called by
    address (call_at8, light_row_entry): the lean one has one pixel loop of the light terms where the
    general one has three and the spot and ambient loops, and compiles in about half the time."""
    BLINN = bool(blinn)

    @variant(jit(nogil=True, _nrt=False, fastmath=FAST), LIGHT_ROW_NAMES[(bool(lean), lean and BLINN)])
    def light_row(g, lo, hi, face, mat, lights, textured, w):
        """Phong's lighting, deferred: the pixels [lo, hi) of one band row whose G-buffer g holds, per
        pixel, the fragment that passed the depth test (GBUF rows: N, P, kd, T); the colour replaces N
        in g's rows 0-2. The formula of _light,

            I = clamp(ke + ka Ia + sum_l fatt_l spot_l (ka Ial + kd Il max(N.L, 0) + [N.L > 0] ks Isl max(V.R, 0)^ns))

        (textured: min(1, T clamp(ke + ambient + diffuse) + clamp(specular))), evaluated in float32 with the
        lights' loop outside the pixels' and every pixel loop branch-free (_light_pixel), so that it is
        vector code. w: WORK float32 rows of scratch, as wide as the row."""
        zero, one = np.float32(0.0), np.float32(1.0)
        ka, ks, ns, fmat, Ia, ke, kdm, track = mat.ka, mat.ks, mat.ns, mat.fmat, lights.Ia, mat.ke, mat.kdm, mat.track
        table = lights.table
        ambient = False  # some light has OpenGL's per-light ambient: the ka rows Q are needed
        whole = True  # every ns a whole number up to 1024: repeated squaring (_powi), else pow
        if not lean:
            for l in range(table.shape[0]):
                ambient = ambient or table[l].Ial[0] != 0.0 or table[l].Ial[1] != 0.0 or table[l].Ial[2] != 0.0
            for m in range(ns.shape[0]):
                whole = whole and int(ns[m]) == ns[m] and ns[m] <= 1024
        ia0, ia1, ia2 = np.float32(Ia[0]), np.float32(Ia[1]), np.float32(Ia[2])
        vdx, vdy, vdz = np.float32(lights.Vd[0]), np.float32(lights.Vd[1]), np.float32(lights.Vd[2])
        eye, sc = lights.eye, lights.scale  # positions in g are (P - eye) / scale: the eye is at 0
        local, two_sided, blinn = not lights.infinite, lights.two_sided, lights.blinn
        if lean:
            blinn = BLINN
        for c0 in range(lo, hi, CHUNK):
            c1 = min(hi, c0 + CHUNK)
            # every loop below runs i from 0 over views that start at c0: indices known to be >= 0
            # carry no wraparound check, which would keep the loops scalar
            n = c1 - c0
            Nx, Ny, Nz, Px, Py, Pz = g[0, c0:c1], g[1, c0:c1], g[2, c0:c1], g[3, c0:c1], g[4, c0:c1], g[5, c0:c1]
            kr, kg, kb, Tr, Tg, Tb = g[6, c0:c1], g[7, c0:c1], g[8, c0:c1], g[9, c0:c1], g[10, c0:c1], g[11, c0:c1]
            fc = face[c0:c1]
            Vx, Vy, Vz, Dr, Dg, Db, Sr, Sg = w[0, :n], w[1, :n], w[2, :n], w[3, :n], w[4, :n], w[5, :n], w[6, :n], w[7, :n]
            Sb, Ar, Ag, Ab, Kr, Kg, Kb, E = w[8, :n], w[9, :n], w[10, :n], w[11, :n], w[12, :n], w[13, :n], w[14, :n], w[15, :n]
            F, Qr, Qg, Qb = w[16, :n], w[17, :n], w[18, :n], w[19, :n]
            # each pixel's material: ke + ka Ia, ks, ns, ka (kd is in g: the point's colour)
            if ka.shape[0] == 1 and track[0] == 2:  # one material of shade's: the same for every pixel (vector stores)
                ka0, ka1, ka2 = np.float32(ka[0, 0]), np.float32(ka[0, 1]), np.float32(ka[0, 2])
                a0, a1, a2 = np.float32(ke[0, 0]) + ka0 * ia0, np.float32(ke[0, 1]) + ka1 * ia1, np.float32(ke[0, 2]) + ka2 * ia2
                s0, s1, s2, e0 = np.float32(ks[0, 0]), np.float32(ks[0, 1]), np.float32(ks[0, 2]), np.float32(ns[0])
                for i in range(n):
                    Ar[i], Ag[i], Ab[i], Kr[i], Kg[i], Kb[i], E[i] = a0, a1, a2, s0, s1, s2, e0
                if ambient:
                    for i in range(n):
                        Qr[i], Qg[i], Qb[i] = ka0, ka1, ka2
            else:  # scalar code: gathers; the colours the point's colour c replaces (track) come from it
                for i in range(n):
                    f = fc[i]
                    m = fmat[f if f >= 0 else 0]
                    t = track[m]
                    cr, cg, cb = kr[i], kg[i], kb[i]
                    ka0 = cr if t & 1 else np.float32(ka[m, 0])
                    ka1 = cg if t & 1 else np.float32(ka[m, 1])
                    ka2 = cb if t & 1 else np.float32(ka[m, 2])
                    Qr[i], Qg[i], Qb[i] = ka0, ka1, ka2
                    Ar[i] = (cr if t & 8 else np.float32(ke[m, 0])) + ka0 * ia0
                    Ag[i] = (cg if t & 8 else np.float32(ke[m, 1])) + ka1 * ia1
                    Ab[i] = (cb if t & 8 else np.float32(ke[m, 2])) + ka2 * ia2
                    Kr[i] = cr if t & 4 else np.float32(ks[m, 0])
                    Kg[i] = cg if t & 4 else np.float32(ks[m, 1])
                    Kb[i] = cb if t & 4 else np.float32(ks[m, 2])
                    kr[i] = cr if t & 2 else np.float32(kdm[m, 0])
                    kg[i] = cg if t & 2 else np.float32(kdm[m, 1])
                    kb[i] = cb if t & 2 else np.float32(kdm[m, 2])
                    E[i] = np.float32(ns[m])
            # N / |N| (zero stays zero: then N.L = 0, ambient only); V = normalize(eye - P) for the
            # local viewer (Vd where P is the eye), else Vd; two-sided: N toward the viewer where N.V < 0
            for i in range(n):
                x, y, z = Nx[i], Ny[i], Nz[i]
                nn = math.sqrt(x * x + y * y + z * z)
                inv = one / nn if nn > zero else zero
                x, y, z = x * inv, y * inv, z * inv
                qx, qy, qz = -Px[i], -Py[i], -Pz[i]
                el = math.sqrt(qx * qx + qy * qy + qz * qz)
                ie = one / el if el > zero else zero
                vx = qx * ie if local and el > zero else vdx
                vy = qy * ie if local and el > zero else vdy
                vz = qz * ie if local and el > zero else vdz
                flip = -one if two_sided and x * vx + y * vy + z * vz < zero else one
                Nx[i], Ny[i], Nz[i] = x * flip, y * flip, z * flip
                Vx[i], Vy[i], Vz[i] = vx, vy, vz
                Dr[i] = Dg[i] = Db[i] = Sr[i] = Sg[i] = Sb[i] = zero
            for l in range(table.shape[0]):
                light = table[l]
                if light.kind == DIRECTIONAL:  # L = -direction: the point light at -direction, P weighted 0
                    plx, ply, plz = (-np.float32(light.direction[0]), -np.float32(light.direction[1]),
                                     -np.float32(light.direction[2]))
                    pw, q0, q1, q2 = zero, one, zero, zero
                else:
                    plx, ply, plz = (np.float32((light.position[0] - eye[0]) / sc),
                                     np.float32((light.position[1] - eye[1]) / sc),
                                     np.float32((light.position[2] - eye[2]) / sc))
                    # d is measured in units of scale: fatt's coefficients are scaled to match (a scaled
                    # a2 too big for float32 is inf, so fatt = 0, as it is to float32 precision)
                    pw, q0 = one, np.float32(light.atten[0])
                    q1, q2 = np.float32(light.atten[1] * sc), np.float32((light.atten[2] * sc) * sc)
                if not lean and light.kind == SPOT:  # F = spot = max(-L.D, 0)^exponent inside the cone, else 0
                    dx, dy, dz = np.float32(light.direction[0]), np.float32(light.direction[1]), np.float32(light.direction[2])
                    cut, e = np.float32(light.cos_cutoff), light.exponent
                    k, ef = np.int32(e), np.float32(e)
                    if int(e) == e and e <= 1024:
                        for i in range(n):
                            lx, ly, lz, _ = _to_light(i, Px, Py, Pz, plx, ply, plz, pw)
                            c = -(lx * dx + ly * dy + lz * dz)
                            F[i] = _powi(max(c, zero), k) if c >= cut else zero
                    else:
                        for i in range(n):
                            lx, ly, lz, _ = _to_light(i, Px, Py, Pz, plx, ply, plz, pw)
                            c = -(lx * dx + ly * dy + lz * dz)
                            F[i] = max(c, zero) ** ef if c >= cut else zero
                else:
                    for i in range(n):
                        F[i] = one
                fmax = np.float32(np.inf) if light.unclamped else one
                lp = (plx, ply, plz, pw, q0, q1, q2, fmax, np.float32(light.Il[0]), np.float32(light.Il[1]),
                      np.float32(light.Il[2]), np.float32(light.Isl[0]), np.float32(light.Isl[1]), np.float32(light.Isl[2]))
                G, V, M = (Nx, Ny, Nz, Px, Py, Pz, kr, kg, kb), (Vx, Vy, Vz), (Kr, Kg, Kb, E)
                acc = (Dr, Dg, Db, Sr, Sg, Sb)
                ia = (np.float32(light.Ial[0]), np.float32(light.Ial[1]), np.float32(light.Ial[2]))
                if not lean and (ia[0] != zero or ia[1] != zero or ia[2] != zero):  # OpenGL's per-light ambient
                    for i in range(n):
                        _, _, _, d = _to_light(i, Px, Py, Pz, plx, ply, plz, pw)
                        fa = min(fmax, one / (q0 + q1 * d + q2 * d * d)) * F[i] if d > zero else zero
                        Dr[i] += fa * ia[0] * Qr[i]
                        Dg[i] += fa * ia[1] * Qg[i]
                        Db[i] += fa * ia[2] * Qb[i]
                if lean:  # one loop, BLINN a constant of this variant's
                    for i in range(n):
                        _light_pixel(i, True, BLINN, G, V, M, acc, F, lp)
                elif whole and not blinn:  # each its own loop, with whole and blinn constants in it
                    for i in range(n):
                        _light_pixel(i, True, False, G, V, M, acc, F, lp)
                elif whole:
                    for i in range(n):
                        _light_pixel(i, True, True, G, V, M, acc, F, lp)
                else:  # an ns that is not a whole number up to 1024: pow, scalar code
                    for i in range(n):
                        _light_pixel(i, False, blinn, G, V, M, acc, F, lp)
            # the colour, into the rows of N (no longer needed)
            if textured:
                for i in range(n):
                    Nx[i] = min(one, Tr[i] * min(max(Ar[i] + Dr[i], zero), one) + min(max(Sr[i], zero), one))
                    Ny[i] = min(one, Tg[i] * min(max(Ag[i] + Dg[i], zero), one) + min(max(Sg[i], zero), one))
                    Nz[i] = min(one, Tb[i] * min(max(Ab[i] + Db[i], zero), one) + min(max(Sb[i], zero), one))
            else:
                for i in range(n):
                    Nx[i] = min(max(Ar[i] + Dr[i] + Sr[i], zero), one)
                    Ny[i] = min(max(Ag[i] + Dg[i] + Sg[i], zero), one)
                    Nz[i] = min(max(Ab[i] + Db[i] + Sb[i], zero), one)

    return light_row


LIGHT_ROWS = {(True, False): make_light_row(True, False), (True, True): make_light_row(True, True),
              (False, False): make_light_row(False)}
"""The variants of light_row by (lean, blinn) (the general one: (False, False), blinn at run time)."""


def light_row_key(mat, lights) -> tuple:
    """The key in LIGHT_ROWS of the light_row variant for these materials and lights
    (lighting.Materials, Lights): lean where no light is a spot or has a per-light ambient and every
    ns is a whole number up to 1024, with the lights' specular model; else the general one."""
    t = lights.table
    lean = (not (t["kind"] == SPOT).any() and not t["Ial"].any()
            and bool(np.all((np.floor(mat.ns) == mat.ns) & (mat.ns <= 1024))))
    return (True, bool(lights.blinn)) if lean else (False, False)


def light_row_entry(mat, lights, g, face, work) -> int:
    """The address of the light_row variant for mat and lights, compiled for the rows of the band
    G-buffer g (BAND x GBUF x W), of the face-id buffer face and the work rows work, as the draw
    kernel passes them (call_at8)."""
    return entry(LIGHT_ROWS[light_row_key(mat, lights)], g[0], np.int64(0), np.int64(0), face[0], mat, lights, True, work)


@jit(nogil=True, _nrt=False)
def light_points(w, workers, V, F, N, KD, M, mat, lights, shader, out, g, face, work):
    """out[i] = the model at point i, clamped, over chunk w of the points, in float32 vector code:
    the points packed CHUNK at a time into G-buffer rows g (N, (P - eye) / scale, kd: GBUF rows, as
    the draw kernel stores a pixel) and lit by light_row (shader: its address, light_row_entry), the
    code of Phong's deferred pass. Point i is V[i], or with F given (m x 3) the centroid
    (v0 + v1 + v2) / 3 of face F[i]'s vertices V; its normal N[i], its kd KD[i], its material
    mat.fmat[M[i]], or with M empty mat.fmat[i] (flat's faces; Gouraud's vertices pass their
    material ids, with mat.fmat the identity). Flat's per-face and Gouraud's per-vertex intensities: float32, as
    Phong's pixels (a relative error of about 1e-6 against illuminate's float64)."""
    n = N.shape[0]
    centroid, own = F.shape[0] > 0, M.shape[0] == 0
    e0, e1, e2 = lights.eye[0], lights.eye[1], lights.eye[2]
    inv = 1.0 / lights.scale
    third = 1.0 / 3.0
    for c0 in range(w * n // workers, (w + 1) * n // workers, CHUNK):
        c1 = min((w + 1) * n // workers, c0 + CHUNK)
        for i in range(c1 - c0):
            p = c0 + i
            if centroid:
                a, b, c = F[p, 0], F[p, 1], F[p, 2]
                px = (V[a, 0] + V[b, 0] + V[c, 0]) * third
                py = (V[a, 1] + V[b, 1] + V[c, 1]) * third
                pz = (V[a, 2] + V[b, 2] + V[c, 2]) * third
            else:
                px, py, pz = V[p, 0], V[p, 1], V[p, 2]
            g[0, i], g[1, i], g[2, i] = np.float32(N[p, 0]), np.float32(N[p, 1]), np.float32(N[p, 2])
            g[3, i], g[4, i], g[5, i] = np.float32((px - e0) * inv), np.float32((py - e1) * inv), np.float32((pz - e2) * inv)
            g[6, i], g[7, i], g[8, i] = np.float32(KD[p, 0]), np.float32(KD[p, 1]), np.float32(KD[p, 2])
            face[i] = p if own else M[p]
        call_at8(shader, g, np.int64(0), np.int64(c1 - c0), face, mat, lights, False, work)
        for i in range(c1 - c0):
            out[c0 + i, 0], out[c0 + i, 1], out[c0 + i, 2] = g[0, i], g[1, i], g[2, i]


def light_points_scratch():
    """One worker's scratch for light_points: G-buffer rows, material ids and work rows, a CHUNK wide."""
    return np.zeros((GBUF, CHUNK), np.float32), np.zeros(CHUNK, np.int32), np.zeros((WORK, CHUNK), np.float32)
