"""How far `shade run`'s pictures lie from Mesa's fixed-function ones, per program:

    python benchmarks/gl_agree_fixed.py [PROGRAM.py ...] [--size WxH] [--keep DIR] [-- SHADE_ARGS...]

Programs default to tests/gl_programs/*.py. Each runs twice, in child processes: on Mesa
llvmpipe (benchmarks/gl_fixed.py) and through `shade run PROGRAM -o OUT`; arguments after `--`
go to `shade run` (e.g. `-- --mode phong`). Prints program, PSNR (dB, 8-bit RGB), the largest
absolute difference of a channel, and the shares of pixels differing at all and by more than 8
(of 255). tests/test_gl_mesa.py requires PSNR >= 40 dB. Needs PyOpenGL and EGL (pip install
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
    opts = p.parse_args(argv)
    programs = opts.programs or sorted((HERE.parent / "tests" / "gl_programs").glob("*.py"))
    ok, why = gl_fixed.mesa_available()
    if not ok:
        sys.exit(f"no Mesa reference: {why}")
    ok, why = gl_fixed.shade_run_available()
    if not ok:
        sys.exit(why)
    out = opts.keep or Path(tempfile.mkdtemp(prefix="gl_agree_"))
    out.mkdir(parents=True, exist_ok=True)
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
        f = gl_fixed.compare(shade, mesa)
        worst = min(worst, f["psnr"])
        print(f"{prog.stem:<18} {f['psnr']:>8.2f} {f['max_abs']:>7d} {100 * f['share_differing']:>7.2f}% "
              f"{100 * f['share_over_8']:>7.2f}%")
    print(f"pictures in {out}")
    return 0 if worst >= 40.0 else 1


if __name__ == "__main__":
    sys.exit(main())
