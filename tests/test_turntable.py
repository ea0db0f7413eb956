"""shade turntable: the orbit, the frames, the files."""
import imageio.v3 as iio
import numpy as np
import pytest
from click.testing import CliRunner

import shade
from shade import turntable as tt
from shade_cli.main import cli


def test_the_orbit_turns_the_camera_evenly_about_up():
    cams = tt.orbit(shade.Camera(azimuth=10, elevation=5), 8)
    assert [c.azimuth for c in cams] == [10 + 45 * k for k in range(8)] and all(c.elevation == 5 for c in cams)
    cams = tt.orbit(shade.Camera(eye=(3.0, 1.0, 0.0), target=(0.0, 1.0, 0.0)), 4)
    eyes = np.array([c.eye for c in cams])
    assert np.allclose(eyes, [[3, 1, 0], [0, 1, -3], [-3, 1, 0], [0, 1, 3]], atol=1e-12)  # about +y, CCW seen from above
    with pytest.raises(shade.ShadeError, match="^a turntable keeps the bounding sphere framed"):
        tt.orbit(shade.Camera(fit=0.1), 4)


def test_each_frame_is_the_renders_side_by_side():
    from shade.labels import label_strips

    got = list(tt.frames("sphere:1", 4, ("flat", "phong"), (40, 30), shade.Camera(azimuth=20)))
    strips = label_strips(["flat · 80 tris", "phong · 80 tris"], 40, 30)  # each mode labelled as compare does
    S = strips[0].shape[0]
    assert len(got) == 4 and got[0].shape == (30 + S, 40 + tt.GAP + 40, 3)
    for k, frame in enumerate(got):
        assert np.array_equal(frame[30:, :40], strips[0]) and np.array_equal(frame[30:, 42:], strips[1])
        frame = frame[:30]
        cam = shade.Camera(azimuth=20 + 90 * k)
        assert np.array_equal(frame[:, :40], shade.render("sphere:1", mode="flat", size=(40, 30), camera=cam).to_uint8())
        assert np.array_equal(frame[:, 42:], shade.render("sphere:1", mode="phong", size=(40, 30), camera=cam).to_uint8())
        assert (frame[:, 40:42] == 0).all()
    assert not np.array_equal(got[0], got[1])  # the facets turn
    assert list(tt.frames("sphere:1", 1, ("phong",), (40, 30)))[0].shape == (30, 40, 3)  # one mode: no label


def test_cli_writes_a_looping_gif_with_every_frame(tmp_path):
    out = tmp_path / "s.gif"
    r = CliRunner().invoke(cli, ["turntable", "sphere:1", "--frames", "6", "--size", "40x30", "--modes",
                                 "gouraud,phong", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert r.stdout == f"{out}\n" and "rendering 6 frames" in r.stderr
    frames = iio.imread(out)
    from shade.labels import label_strips

    assert frames.shape == (6, 30 + label_strips(["gouraud · 80 tris"], 40, 30)[0].shape[0], 82, 3)
    meta = iio.immeta(out)
    assert meta.get("loop") == 0 and meta.get("duration") == 40  # 1/24 s to the nearest hundredth
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left


def test_mp4_needs_the_video_extra_and_has_even_sizes(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "s.mp4"
    r = CliRunner().invoke(cli, ["turntable", "sphere:1", "--frames", "5", "--size", "41x31", "-o", str(out)])
    assert r.exit_code == 0, r.output
    video = iio.imread(out)
    assert video.shape == (5, 32, 42, 3)  # padded by one edge row and column, not resized


@pytest.mark.parametrize("args, code, message", [
    (["-o", "x.png"], 2, "Error: Invalid value for '-o' / '--output': 'x.png' must end in .gif or .mp4"),
    (["--fit", "0.1"], 1, "Error: a turntable keeps the bounding sphere framed; --fit would zoom from frame to frame"),
    (["--modes", "flat,toon"], 2, "Error: Invalid value for '--modes': unknown mode 'toon'; choose from flat, "
                                  "gouraud, phong"),
])
def test_cli_errors(tmp_path, monkeypatch, args, code, message):
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(cli, ["turntable", "sphere:1", "--frames", "2", "--size", "8x6", *args])
    assert r.exit_code == code and r.stderr.startswith(message)
    assert list(tmp_path.iterdir()) == []


def test_mp4_without_the_extra_says_how_to_get_it(tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_ffmpeg(name, *a, **k):
        if name == "imageio_ffmpeg":
            raise ImportError(name)
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_ffmpeg)
    with pytest.raises(shade.ShadeError, match=r"^writing \.mp4 needs imageio-ffmpeg: pip install 'shade\[video\]'"):
        tt.save(tmp_path / "x.mp4", iter([np.zeros((4, 4, 3), np.uint8)]))


def test_an_eye_orbits_the_box_centre_when_no_target_is_given():
    cams = tt.orbit(shade.Camera(eye=(5.0, 0.0, 2.0)), 2, centre=(5.0, 0.0, 0.0))
    assert np.allclose(cams[1].eye, (5.0, 0.0, -2.0)) and cams[1].target == (5.0, 0.0, 0.0)


def test_the_orbit_turns_about_another_up_axis():
    """With up = +z the camera circles in a plane of constant z about the target."""
    got = list(tt.frames("cube", 4, ("flat",), (24, 18), shade.Camera(up=(0.0, 0.0, 1.0))))
    first = tt.orbit(None, 1)[0]
    assert first.eye is None and len(got) == 4
    from shade.camera import resolve

    mesh = shade.load_mesh("cube")
    v = resolve(shade.Camera(up=(0.0, 0.0, 1.0)), mesh.bounds, 24, 18)
    cams = tt.orbit(shade.Camera(eye=tuple(v.eye), target=tuple(v.target), up=(0.0, 0.0, 1.0)), 4)
    assert np.allclose([c.eye[2] for c in cams], v.eye[2])
    assert np.allclose([np.hypot(*(np.array(c.eye) - v.target)[:2]) for c in cams], np.hypot(*(v.eye - v.target)[:2]))
