"""The illumination model at one point, against values worked out by hand."""
import math

import numpy as np
import pytest

import shade
from shade.errors import ShadeError
from shade.lighting import Lights, pack_lights, plain_materials
from shade.kernels.lighting import shade_points


def I(P, N, lights, ka=0.1, kd=0.3, ks=0.2, ns=1.0, Ia=0.2, eye=(0, 0, 5), Vd=(0, 0, 1),
      blinn=False, infinite=False, two_sided=False):
    out = np.empty((1, 3))
    g = lambda v: np.broadcast_to(np.asarray(v, float), (3,)).copy()  # noqa: E731
    mat = plain_materials(g(ka)[None], g(ks)[None], np.array([float(ns)]), np.zeros(1, np.int64), g(kd)[None],
                    np.zeros(1, np.int64), g(kd)[None], False, np.ones(3), np.array([[0, 1, 1]], np.int64))
    lit = Lights(pack_lights(lights), g(Ia), np.array(eye, float), np.array(Vd, float), blinn, infinite, two_sided)
    shade_points(0, 1, np.array([P], float), np.array([N], float), g(kd)[None], np.zeros(1, np.int64), mat, lit, out)
    return out[0]


SUN = shade.DirectionalLight(direction=(0, 0, -1))  # travels down -z, so L = +z


def test_ambient_only_for_a_zero_normal():
    assert I((0, 0, 0), (0, 0, 0), [SUN]) == pytest.approx([0.1 * 0.2] * 3)


def test_head_on_light_and_viewer():
    # N = L = V = R = z: I = ka Ia + kd + ks
    assert I((0, 0, 0), (0, 0, 1), [SUN]) == pytest.approx([0.02 + 0.3 + 0.2] * 3)


def test_normal_is_normalised_inside():
    assert I((0, 0, 0), (0, 0, 7), [SUN]) == pytest.approx(I((0, 0, 0), (0, 0, 1), [SUN]))


def test_point_light_with_attenuation_phong_and_blinn():
    # P = 0, N = z, light at (0, 3, 4): d = 5, L = (0, .6, .8), N.L = .8, R = (0, -.6, .8).
    # Eye at (0, 0, 5): V = z, V.R = .8; H = normalize(L + V) = (0, .6, 1.8)/|.|, N.H = 1.8/sqrt(3.6).
    # fatt = 1 / (1 + .1 * 5 + .01 * 25) = 1/1.75.
    lamp = shade.PointLight(position=(0, 3, 4), Il=(1.0, 0.5, 0.25), atten=(1.0, 0.1, 0.01))
    fatt = 1 / 1.75
    il = np.array([1.0, 0.5, 0.25])
    expect = 0.02 + fatt * il * (0.3 * 0.8 + 0.2 * 0.8 ** 8)
    assert I((0, 0, 0), (0, 0, 1), [lamp], ns=8) == pytest.approx(expect)
    NH = 1.8 / math.sqrt(3.6)
    expect = 0.02 + fatt * il * (0.3 * 0.8 + 0.2 * NH ** 8)
    assert I((0, 0, 0), (0, 0, 1), [lamp], ns=8, blinn=True) == pytest.approx(expect)


def test_attenuation_never_brightens():
    lamp = shade.PointLight(position=(0, 0, 0.5), atten=(0.1, 0.0, 0.0))  # 1/a0 = 10, capped at 1
    assert I((0, 0, 0), (0, 0, 1), [lamp]) == pytest.approx([0.02 + 0.3 + 0.2] * 3)


def test_light_behind_the_surface_gives_ambient_only():
    under = shade.DirectionalLight(direction=(0, 0, 1))  # L = -z
    assert I((0, 0, 0), (0, 0, 1), [under]) == pytest.approx([0.02] * 3)


def test_zero_exponent_gives_full_specular_even_where_V_dot_R_is_zero():
    # L = (1, 0, 1)/sqrt2, R = (-1, 0, 1)/sqrt2, V = (1, 0, -1)/sqrt2 -> V.R = -1 -> max(., 0)^0 = 1.
    tilted = shade.DirectionalLight(direction=(-1, 0, -1))
    nl = 1 / math.sqrt(2)
    got = I((0, 0, 0), (0, 0, 1), [tilted], ns=0, infinite=True, Vd=(nl, 0, -nl))
    assert got == pytest.approx([0.02 + 0.3 * nl + 0.2] * 3)
    got = I((0, 0, 0), (0, 0, 1), [tilted], ns=2, infinite=True, Vd=(nl, 0, -nl))
    assert got == pytest.approx([0.02 + 0.3 * nl] * 3)


def test_infinite_viewer_uses_the_constant_direction():
    # Local viewer at (0,0,5) sees P = (5,0,0) from V = (-1,0,1)/sqrt2; the infinite one from Vd = z.
    local = I((5, 0, 0), (0, 0, 1), [SUN], ns=4)
    infinite = I((5, 0, 0), (0, 0, 1), [SUN], ns=4, infinite=True)
    assert infinite == pytest.approx([0.52] * 3)
    assert local == pytest.approx([0.02 + 0.3 + 0.2 * (1 / math.sqrt(2)) ** 4] * 3)


def test_one_sided_and_two_sided():
    # A face turned away from viewer and light: one-sided it keeps its own normal (ambient only),
    # two-sided flips N toward the viewer and is fully lit.
    assert I((0, 0, 0), (0, 0, -1), [SUN]) == pytest.approx([0.02] * 3)
    assert I((0, 0, 0), (0, 0, -1), [SUN], two_sided=True) == pytest.approx([0.52] * 3)


def test_spot_light_cone_and_exponent():
    # Spot at (0, 0, 4) aimed down -z; P = (1, 0, 0): -L.D = 4/sqrt(17).
    c = 4 / math.sqrt(17)
    spot = shade.SpotLight(position=(0, 0, 4), direction=(0, 0, -1), cutoff=30.0, exponent=3.0)
    # V = (-1, 0, 5)/sqrt26; R = 2 (N.L) N - L with L = (-1, 0, 4)/sqrt17 -> R = (1, 0, 4)/sqrt17
    VR = (-1 * 1 + 5 * 4) / math.sqrt(26) / math.sqrt(17)
    expect = 0.02 + c ** 3 * (0.3 * c + 0.2 * VR)
    assert I((1, 0, 0), (0, 0, 1), [spot]) == pytest.approx([expect] * 3)
    narrow = shade.SpotLight(position=(0, 0, 4), direction=(0, 0, -1), cutoff=10.0)  # 14 deg off axis
    assert I((1, 0, 0), (0, 0, 1), [narrow]) == pytest.approx([0.02] * 3)
    # cutoff 180 is OpenGL's "no spot": spot = 1 whatever the exponent, so a point light
    bare = shade.SpotLight(position=(0, 0, 4), direction=(0, 0, -1), cutoff=180.0, exponent=3.0)
    assert I((1, 0, 0), (0, 0, 1), [bare]) == pytest.approx(I((1, 0, 0), (0, 0, 1), [shade.PointLight((0, 0, 4))]))


def test_lights_add_and_the_result_is_clamped():
    two = I((0, 0, 0), (0, 0, 1), [SUN, SUN], ka=0, ks=0)
    assert two == pytest.approx([0.6] * 3)
    assert I((0, 0, 0), (0, 0, 1), [SUN] * 5, ka=0, ks=0).max() == 1.0


def test_bad_lights_and_materials_are_refused():
    with pytest.raises(ShadeError, match="light direction"):
        pack_lights([shade.DirectionalLight(direction=(0, 0, 0))])
    with pytest.raises(ShadeError, match="attenuation"):
        pack_lights([shade.PointLight(atten=(0, 0, 0))])
    with pytest.raises(ShadeError, match="ns must be"):
        shade.Material(ns=-1).checked()
    with pytest.raises(ShadeError, match="kd must not be negative"):
        shade.Material(kd=(0.5, -0.1, 0.5)).checked()


def test_the_light_table_holds_named_records_defined_without_numba():
    import ast
    import inspect

    from shade.lighting import DIRECTIONAL, LIGHT, POINT, SPOT

    imports = [n for n in ast.parse(inspect.getsource(shade.lighting)).body if isinstance(n, (ast.Import, ast.ImportFrom))]
    names = [a.name for n in imports for a in n.names] + [n.module or "" for n in imports if isinstance(n, ast.ImportFrom)]
    assert not any("numba" in x or "kernels" in x for x in names)  # the kernels import the kinds from here
    table = pack_lights([shade.DirectionalLight(direction=(0, 0, -2), Il=(0.5, 0.25, 1)),
                         shade.PointLight(position=(1, 2, 3), atten=(1, 0.5, 0.25)),
                         shade.SpotLight(position=(0, 1, 0), direction=(0, -3, 0), cutoff=60, exponent=3)])
    assert table.dtype == LIGHT and table["kind"].tolist() == [DIRECTIONAL, POINT, SPOT]
    assert table["direction"].tolist() == [[0, 0, -1], [0, 0, 0], [0, -1, 0]]  # unit, the way the light travels
    assert table["Il"].tolist() == [[0.5, 0.25, 1], [1, 1, 1], [1, 1, 1]]
    assert table["position"][1].tolist() == [1, 2, 3] and table["atten"][1].tolist() == [1, 0.5, 0.25]
    assert table["cos_cutoff"][2] == pytest.approx(0.5) and table["exponent"][2] == 3
