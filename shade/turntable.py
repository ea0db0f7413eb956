"""Turntables: the camera orbits the mesh about the up axis, one frame every 360/frames degrees.

Without an eye the orbit is the auto-framing of every azimuth from the given one (the bounding
sphere stays framed, the distance never changes); with an eye, the eye turns about the up axis
through the target. Each frame is one or several modes side by side, rendered like shade.render.
"""
from __future__ import annotations

import dataclasses
import math
import os

import numpy as np

from .camera import Camera
from .errors import ShadeError

FORMATS = (".gif", ".mp4")
GAP = 2  # pixels between the modes of a frame


def orbit(camera: Camera | None, frames: int, centre=(0.0, 0.0, 0.0)) -> list[Camera]:
    """The camera of each frame: azimuth + 360 k / frames, or the eye rotated by that angle about
    the up axis through the target (the mesh's box centre when no target is given)."""
    camera = camera or Camera()
    if camera.fit is not None:
        raise ShadeError("a turntable keeps the bounding sphere framed; --fit would zoom from frame to frame")
    if camera.eye is None:
        return [dataclasses.replace(camera, azimuth=camera.azimuth + 360.0 * k / frames) for k in range(frames)]
    target = np.asarray(centre if camera.target is None else camera.target, np.float64)
    up = np.asarray(camera.up, np.float64) / np.linalg.norm(camera.up)
    out = []
    for k in range(frames):
        a = 2.0 * math.pi * k / frames  # Rodrigues: v cos a + (u x v) sin a + u (u.v)(1 - cos a)
        v = np.asarray(camera.eye, np.float64) - target
        v = v * math.cos(a) + np.cross(up, v) * math.sin(a) + up * np.dot(up, v) * (1.0 - math.cos(a))
        out.append(dataclasses.replace(camera, eye=tuple(float(c) for c in target + v), target=tuple(target)))
    return out


def frames(mesh, n: int = 72, modes=("phong",), size=(320, 240), camera: Camera | None = None, progress=None,
           options=None, **render_kwargs):
    """Yield the n frames (uint8 H' x W' x 3, the modes side by side, each labelled beneath like
    shade compare's cells when there are several) of the orbit, each rendered with `options` (an
    Options; render_kwargs, its fields, over it) in each mode, size being each mode's picture's and
    camera (when given) the one the orbit starts from."""
    from .mesh import load_mesh
    from .options import Options
    from .render import Renderer

    if not (isinstance(n, int) and 1 <= n <= 10_000):
        raise ShadeError(f"frames must be a whole number from 1 to 10000, got {n!r}")
    o = Options.of(options, size=size, **render_kwargs, **({} if camera is None else dict(camera=camera)))
    size = o.size  # checked before the gap between modes is made
    mesh = load_mesh(mesh, normals=o.normals or "mean")
    if o.crease is not None:  # once, not per frame
        mesh = mesh.with_crease(o.crease)
    camera = o.camera
    o = dataclasses.replace(o, normals=None, crease=None)
    up = np.asarray(camera.up, np.float64) / np.linalg.norm(camera.up)
    if camera.eye is None and not np.allclose(np.abs(up), (0.0, 1.0, 0.0)):
        # auto-framing turns about +Y; to turn about another up, frame once and turn that eye
        from .camera import resolve

        v = resolve(camera, mesh.bounds, *size)
        camera = dataclasses.replace(camera, eye=tuple(map(float, v.eye)), target=tuple(map(float, v.target)),
                                     near=v.near, far=v.far)
    strips = [None] * len(modes)
    if len(modes) > 1:  # each mode labelled under its picture, as in shade compare
        from .labels import label_strips

        strips = label_strips([f"{m} · {len(mesh.faces)} tris" for m in modes], *size)
    W, H = size
    shape = (H + (0 if strips[0] is None else strips[0].shape[0]), len(modes) * (W + GAP) - GAP, 3)
    renderer = Renderer(size)  # every frame into the same buffers (threads: the options')
    for k, cam in enumerate(orbit(camera, n, mesh.bounds.mean(axis=0))):
        frame = np.zeros(shape, np.uint8)  # a new one each time: the caller may keep it
        for j, (m, strip) in enumerate(zip(modes, strips)):
            x = j * (W + GAP)
            frame[:H, x:x + W] = renderer.to_uint8(renderer.render(mesh, o, mode=m, camera=cam))
            if strip is not None:
                frame[H:, x:x + W] = strip
        if progress:
            progress(k)
        yield frame


def save(path, frame_iter, fps: float = 24.0) -> str:
    """Write the frames as an animated .gif (looping) or an .mp4 (needs the imageio-ffmpeg extra:
    pip install 'shade[video]'), through a temporary file renamed when complete. The frames are
    taken from frame_iter one at a time and written as they come: memory holds a frame or two,
    whatever their number."""
    from .files import atomic_write

    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in FORMATS:
        raise ShadeError(f"cannot write {path!r}: a turntable is a .gif or an .mp4")
    if ext == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise ShadeError("writing .mp4 needs imageio-ffmpeg: pip install 'shade[video]' (or write a .gif)") from None
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ShadeError(f"output folder does not exist: {folder}")

    def write(tmp):
        if ext == ".gif":  # GIF delays are whole hundredths of a second: the nearest one to 1/fps
            _write_gif(tmp, frame_iter, 10 * max(1, round(100.0 / fps)))
        else:
            _write_mp4(tmp, frame_iter, fps)

    atomic_write(path, write, to_path=True)
    return path


def palettised(frame: np.ndarray):
    """A frame (H x W x 3 uint8) as a turntable GIF stores it: a Pillow "P" image, Pillow's adaptive
    palette of at most 255 colours (the 256th index is the GIF's "unchanged" pixel). Its RGB is
    exactly what a reader of the GIF shows for the frame."""
    from PIL import Image

    return Image.fromarray(np.ascontiguousarray(frame, np.uint8)).convert("P", palette=Image.Palette.ADAPTIVE,
                                                                             colors=255)


def _write_gif(path: str, frame_iter, delay_ms: int) -> None:
    """A looping GIF written frame by frame with Pillow's GIF helpers (getheader, getdata): each
    frame palettised with its own colour table, and after the first only the rectangle that
    changed, its unchanged pixels transparent (what was there stays), as Pillow's own writer does
    when it holds every frame at once. Memory holds two frames, whatever their number."""
    from PIL import GifImagePlugin, Image

    before = None  # the RGB shown by the frames so far
    with open(path, "wb") as f:
        for frame in frame_iter:
            H, W = frame.shape[:2]
            if max(W, H) > 65535:
                raise ShadeError(f"a GIF frame is at most 65535 pixels a side, this one is {W}x{H}; "
                                 "choose a smaller --size or fewer --modes")
            p = palettised(frame)
            shown = np.asarray(p.convert("RGB"))
            if before is None:
                header, _ = GifImagePlugin.getheader(p, info=dict(loop=0, duration=delay_ms))
                f.write(b"".join(header) + b"".join(GifImagePlugin.getdata(p, duration=delay_ms)))
                before = shown
                continue
            changed = (shown != before).any(axis=2)
            ys, xs = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
            y0, y1, x0, x1 = (ys[0], ys[-1] + 1, xs[0], xs[-1] + 1) if len(ys) else (0, 1, 0, 1)
            palette = p.getpalette()
            clear = len(palette) // 3  # the first free index: transparent, "unchanged"
            index = np.where(changed[y0:y1, x0:x1], np.asarray(p)[y0:y1, x0:x1], clear).astype(np.uint8)
            part = Image.frombytes("P", (int(x1 - x0), int(y1 - y0)), index.tobytes())
            part.putpalette(palette + [0, 0, 0])
            f.write(b"".join(GifImagePlugin.getdata(part, offset=(int(x0), int(y0)), duration=delay_ms,
                                                    include_color_table=True, transparency=clear)))
            before = shown
        if before is None:
            raise ShadeError("a turntable needs at least one frame")
        f.write(b";")


def _write_mp4(path: str, frame_iter, fps: float) -> None:
    """H.264 through imageio's ffmpeg writer, a frame at a time."""
    import imageio.v2 as imageio

    with imageio.get_writer(path, format="FFMPEG", mode="I", fps=fps, macro_block_size=2) as writer:
        for frame in frame_iter:  # yuv420p needs even sizes: pad with the edge row/column instead of resizing
            H, W = frame.shape[:2]
            writer.append_data(np.pad(frame, ((0, H % 2), (0, W % 2), (0, 0)), mode="edge"))
