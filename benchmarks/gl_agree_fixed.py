"""How far `shade run`'s pictures lie from Mesa's fixed-function ones, per program:

    python benchmarks/gl_agree_fixed.py [PROGRAM.py ...] [--size WxH] [--keep DIR] [-- SHADE_ARGS...]
    python benchmarks/gl_agree_fixed.py --mesa-only --sheet benchmarks/results/gl_programs_mesa.png

Programs default to tests/gl_programs/*.py. Each runs twice, in child processes: on Mesa
llvmpipe (benchmarks/gl_fixed.py) and through `shade run PROGRAM -o OUT`; arguments after `--`
go to `shade run` (e.g. `-- --mode phong`). Prints program, PSNR (dB, 8-bit RGB), the largest
absolute difference of a channel, and the shares of pixels differing at all and by more than 8
(of 255). tests/test_gl_mesa.py requires PSNR >= 40 dB. --sheet writes the pictures side by side
(Mesa's row above shade's for each program, or Mesa's alone with --mesa-only), labelled. Needs PyOpenGL and EGL (pip install
PyOpenGL; Debian's libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 libglu1-mesa libglut3.12).
"""
import argparse
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import gl_fixed  # noqa: E402


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    shade_extra = []
    if "--" in argv:
        i = argv.index("--")
        argv, shade_extra = argv[:i], argv[i + 1:]
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("programs", nargs="*", type=Path)
    p.add_argument("--size", type=gl_fixed._parse_size, help="WxH for both sides (default: the program's)")
    p.add_argument("--keep", type=Path, help="directory for the PNGs (default: a temporary one)")
    p.add_argument("--sheet", type=Path, help="a PNG of all the pictures, labelled")
    p.add_argument("--mesa-only", action="store_true", help="only Mesa's pictures (no shade run, no table)")
    opts = p.parse_args(argv)
    programs = opts.programs or sorted((HERE.parent / "tests" / "gl_programs").glob("*.py"))
    ok, why = gl_fixed.mesa_available()
    if not ok:
        sys.exit(f"no Mesa reference: {why}")
    out = opts.keep or Path(tempfile.mkdtemp(prefix="gl_agree_"))
    out.mkdir(parents=True, exist_ok=True)
    if opts.mesa_only:
        pictures = [(prog.stem, [gl_fixed.run_on_mesa(prog, out / f"{prog.stem}.mesa.png", size=opts.size)])
                    for prog in programs]
        if opts.sheet:
            write_sheet(opts.sheet, pictures)
        print(f"pictures in {out}")
        return 0
    ok, why = gl_fixed.shade_run_available()
    if not ok:
        sys.exit(why)
    pictures = []
    print(f"{'program':<18} {'PSNR dB':>8} {'max|d|':>7} {'differ':>8} {'>8':>8}")
    worst = float("inf")
    for prog in programs:
        try:
            mesa = gl_fixed.run_on_mesa(prog, out / f"{prog.stem}.mesa.png", size=opts.size)
            shade = gl_fixed.run_on_shade(prog, out / f"{prog.stem}.shade.png", size=opts.size, extra=shade_extra)
        except RuntimeError as e:
            print(f"{prog.stem:<18} failed: {str(e).splitlines()[-1]}")
            worst = -1.0
            continue
        if shade.shape != mesa.shape:
            print(f"{prog.stem:<18} sizes differ: shade {shade.shape[1]}x{shade.shape[0]}, "
                  f"Mesa {mesa.shape[1]}x{mesa.shape[0]}")
            worst = -1.0
            continue
        pictures.append((prog.stem, [mesa, shade]))
        f = gl_fixed.compare(shade, mesa)
        worst = min(worst, f["psnr"])
        print(f"{prog.stem:<18} {f['psnr']:>8.2f} {f['max_abs']:>7d} {100 * f['share_differing']:>7.2f}% "
              f"{100 * f['share_over_8']:>7.2f}%")
    if opts.sheet and pictures:
        write_sheet(opts.sheet, pictures)
    print(f"pictures in {out}")
    return 0 if worst >= 40.0 else 1


def write_sheet(path: Path, pictures, columns: int = 4) -> None:
    """Programs in a grid, `columns` wide; each cell Mesa's picture above shade's (if any),
    the program's name under them."""
    from PIL import Image, ImageDraw

    label = 14
    w = max(im.shape[1] for _, ims in pictures for im in ims)
    h = max(im.shape[0] for _, ims in pictures for im in ims)
    rows_per = max(len(ims) for _, ims in pictures)
    cell_w, cell_h = w + 4, rows_per * h + label + 4
    n_rows = -(-len(pictures) // columns)
    sheet = Image.new("RGB", (columns * cell_w, n_rows * cell_h), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    for k, (name, ims) in enumerate(pictures):
        x, y = (k % columns) * cell_w + 2, (k // columns) * cell_h + 2
        for j, im in enumerate(ims):
            sheet.paste(Image.fromarray(im), (x, y + j * h))
        draw.text((x + 2, y + rows_per * h + 1), name + ("  (Mesa above shade)" if len(ims) > 1 else ""),
                  fill=(0, 0, 0))
    path.parent.mkdir(parents=True, exist_ok=True)
    sheet.save(str(path))


if __name__ == "__main__":
    sys.exit(main())
