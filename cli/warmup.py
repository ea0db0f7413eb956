"""`shade warmup`: compile every kernel now, so that no command waits for the compiler."""
from __future__ import annotations

import click


@click.command()
def warmup():
    """Compile every kernel now (about 80 s, once), so that no command waits for the compiler.

    Renders tiny meshes in every mode and attribute layout (plain, textured, vertex colours),
    with the normal map and supersampling, Phong with each variant of its lighting (a child
    process compiles those on the other core meanwhile), resolves them to 8 bits, traces a face
    in each mode and lights the exact sphere of 'shade error'; compare, turntable and batch run
    the same kernels. The compiled kernels are kept in a per-user cache folder named by a hash of the
    kernel sources (~/.cache/shade, or NUMBA_CACHE_DIR when set). Reports the time of each step
    on stderr.
    """
    import time

    import shade

    t = time.perf_counter()
    times = shade.warmup()
    parts = ", ".join(f"{k} {v:.1f} s" for k, v in times.items() if k != "cache")
    click.echo(f"kernels ready in {time.perf_counter() - t:.1f} s ({parts}); cache: {times['cache']}", err=True)
