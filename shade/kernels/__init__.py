"""Numba kernels: plain @njit functions over contiguous arrays and scalars.

Dtype policy: geometry, attributes and per-vertex and per-face lighting in float64; Phong's
per-pixel lighting (kernels/lighting.py light_row) in float32, as vector code; the colour buffer
is float32, the depth buffer float64 (so the strict less-than test compares like with like).
fastmath only as 'contract' (fused multiply-adds) in light_row: a pixel's bits must not depend on
whether it falls in a loop's vector body or its scalar remainder (reassociation would let them), so
the pixels are the same on every run, for every thread count, and in a trace of one face.

The JIT cache: Numba checks only the source file of the function it loads, so a kernel that
inlines code from another module (illuminate, _edge) could be served stale after an upgrade, and
Numba freezes the global constants a kernel imports (the LIGHT kinds of shade/lighting.py) into
its code. shade therefore keeps its kernels in a folder named by a hash of ALL the kernel sources
and of shade/lighting.py (CONSTANTS), under
NUMBA_CACHE_DIR when that is set, else the per-user cache folder ($XDG_CACHE_HOME or ~/.cache,
then the temporary folder), which also works when the installed package is read-only.
"""
import functools
import hashlib
import os
import tempfile
import threading
from pathlib import Path

import platform

import numba
import numpy as np
from llvmlite import ir
from numba.core import cgutils, types
from numba.extending import intrinsic


CONSTANTS = ("lighting.py", "modes.py")
"""The modules outside kernels/ whose constants the kernels import (files of shade/)."""


def _cache_dir() -> str:
    here = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for source in sorted(here.glob("*.py")) + [here.parent / name for name in CONSTANTS]:
        digest.update(str(source.relative_to(here.parent)).encode() + b"\0" + source.read_bytes())
    name = f"shade-kernels-{digest.hexdigest()[:16]}"
    user = os.environ.get("NUMBA_CACHE_DIR")
    bases = [user] if user else [os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
                                 tempfile.gettempdir()]
    for base in bases:
        path = os.path.join(base, name) if user else os.path.join(base, "shade", name)
        try:
            os.makedirs(path, exist_ok=True)
            tempfile.TemporaryFile(dir=path).close()
            return path
        except OSError:
            continue
    return ""  # nothing writable: Numba's own choice (it compiles without caching if it must)


CACHE_DIR = _cache_dir()
if CACHE_DIR:
    numba.config.CACHE_DIR = CACHE_DIR

jit = functools.partial(numba.njit, cache=True, error_model="numpy")
"""The kernels' decorator. Kernels that run per element and allocate nothing also pass
_nrt=False: with reference counting on, every array argument of a helper costs an atomic
increment and decrement per call (measured: 5x slower scan conversion, 2-4x slower lighting).
Helpers are plain @part(_nrt=False) functions too, compiled once per signature and inlined by LLVM
where they are called: Numba's own inlining (inline="always") copies and retypes the helper's IR
at every call site, which cost about two thirds of a draw kernel's compile time (a flat kernel:
17.7 CPU seconds with it, 6.5 without, the same speed). Only light_row's helpers keep it: the loop
vectoriser must see their code inside the pixel loops, and each variant of light_row (three) is
compiled once, apart from the draw kernels, which call it by address (call_at8)."""


part = functools.partial(jit, no_cpython_wrapper=True, no_cfunc_wrapper=True)
"""The decorator of a kernel's parts (helpers called only from other kernels, never from Python):
@part or @part(_nrt=False). Without the wrappers that let Python call a function, a part compiles
in half the time (measured: a trivial function 111 -> 54 ms; the draw kernel with its parts
7.6 -> 5.4 s). Calling one from Python crashes the process: anything launch() runs is a @jit."""


def variant(decorator, name: str):
    """decorator (jit(...) or part(...)) applied to a closure made by a kernel factory, renamed
    first: its __qualname__ gets `name`, the variant's own. Numba names a function's compiled code
    by its qualified name, its argument types and a number counted up in the process that compiled
    it, and keeps its cache index in a file named by the qualified name. Two variants of one
    closure with the same argument types, compiled by two processes (a render and its
    compile_in_child child, two batch workers) to the same count, got one symbol: loaded into a third process, both
    ran the code of whichever was loaded first (a Blinn render drew Phong's highlights). With a
    name of its own, each variant has its own symbol and its own index file."""
    def apply(fn):
        fn.__qualname__ = f"{fn.__qualname__}_{name}"
        fn.__name__ = f"{fn.__name__}_{name}"
        return decorator(fn)
    return apply


COUNTS_CYCLES = platform.machine().lower() in ("x86_64", "amd64", "i686", "x86")
"""Whether cycles() reads the processor's time-stamp counter (x86); elsewhere it gives 0 (reading
ARM's cycle counter from user space may trap)."""


@intrinsic
def cycles(typingctx):
    """The time-stamp counter (llvm.readcyclecounter, one rdtsc): the draw kernels count the cycles
    of Phong's lighting pass with it, so that the benchmark can give the lighting's share of a draw
    without a second kernel. 0 where COUNTS_CYCLES is False."""
    def codegen(context, builder, signature, args):
        if not COUNTS_CYCLES:
            return ir.Constant(ir.IntType(64), 0)
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.IntType(64), []),
                                            "llvm.readcyclecounter")
        return builder.call(fn, [])
    return types.int64(), codegen


def _call_at(signature):
    """The code of an intrinsic that calls the compiled part at its first argument, an address
    entry() gave, with the rest, as Numba calls one of its own functions, and returns nothing."""
    def codegen(context, builder, sig, llargs):
        argtys = sig.args[1:]
        fnty = context.call_conv.get_function_type(types.none, argtys)
        callee = builder.inttoptr(llargs[0], fnty.as_pointer())
        context.call_conv.call_function(builder, callee, types.none, argtys, llargs[1:])
        return context.get_dummy_value()
    return signature, codegen


@intrinsic
def call_at8(typingctx, address, a0, a1, a2, a3, a4, a5, a6, a7):
    """Call the kernel part of eight arguments at `address` (entry()) with them. The caller's code
    does not contain the callee, so a kernel that calls a large part (light_row) compiles without
    it, and the variant it calls is chosen at run time. The part must have been compiled for
    exactly these argument types: entry() compiles it for the values the caller passes."""
    return _call_at(types.none(address, a0, a1, a2, a3, a4, a5, a6, a7))


def entry(dispatcher, *values) -> int:
    """The address of dispatcher's native entry point compiled (or loaded from the cache) for the
    Numba types of values, for call_at in a kernel that passes these values' types. Remembered by
    what decides those types (_kind): numba.typeof of the lighting bundles took 0.4 ms a frame."""
    key = (dispatcher, tuple(_kind(v) for v in values))
    address = _ENTRIES.get(key)
    if address is None:
        sig = tuple(numba.typeof(v) for v in values)
        cres = dispatcher.overloads.get(sig)
        if cres is None:
            wait_for_background()  # a child may be compiling it into the cache right now
            dispatcher.compile(sig)
            cres = dispatcher.overloads[sig]
        address = _ENTRIES[key] = cres.library.get_pointer_to_function(cres.fndesc.llvm_func_name)
    return address


_ENTRIES = {}
"""entry()'s addresses by dispatcher and the kinds of its values."""


def _kind(v):
    """What decides v's Numba type: an array's dtype, dimensions, layout, writability and alignment;
    a tuple's (a NamedTuple's) class and its items' kinds; else the Python type."""
    if isinstance(v, np.ndarray):
        f = v.flags
        return v.dtype, v.ndim, f.c_contiguous, f.f_contiguous, f.writeable, f.aligned
    if isinstance(v, tuple):
        return (type(v),) + tuple(_kind(x) for x in v)
    return type(v)


BACKGROUND = []
"""Child processes compiling kernels into the shared cache while this one works (compile_in_child)."""


def compile_in_child(what: str) -> bool:
    """Start a child process that compiles kernels this process will need later into the shared
    cache (shade.warmup.precompile(what)), so that both cores compile at once: a first render
    waits for the slower of the two, not for their sum. Kernels sharing a cache index file (the
    variants of one closure) are never split between processes, so their index entries cannot
    overwrite each other; a kernel whose compilation starts here while the child may still be
    writing it waits for the child first (entry(), wait_for_background()). Returns whether it
    started one: not when a child is compiling `what` already, or no interpreter can be started."""
    import subprocess
    import sys

    if any(getattr(c, "shade_what", None) == what and c.poll() is None for c in BACKGROUND):
        return False

    code = f"from shade.warmup import precompile; precompile({what!r})"
    try:
        child = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    except (OSError, ValueError):  # no interpreter to start (embedded Python ...): this process compiles it all
        return False
    child.shade_what = what
    if not BACKGROUND:
        import atexit

        atexit.register(_stop_background)
    BACKGROUND.append(child)
    return True


def _stop_background() -> None:
    """At exit: a child whose work this process never needed (it failed or was interrupted before
    drawing) is stopped rather than left compiling on its own."""
    while BACKGROUND:
        child = BACKGROUND.pop()
        if child.poll() is None:
            child.terminate()
        child.wait()


def wait_for_background() -> None:
    """Wait for the children compile_in_child started (whatever became of them: this process compiles
    what they did not leave in the cache)."""
    while BACKGROUND:
        BACKGROUND.pop().wait()


def cores() -> int:
    """The CPU cores this process may run on: the default number of worker threads."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def launch(kernel, workers: int, *args, scratch=None) -> None:
    """Run kernel(w, workers, *args[, *scratch()]) for w = 0 .. workers-1, each on its own thread.

    The kernels compile with nogil=True, so plain Python threads run them side by side; parfors
    (prange) would double each kernel's compile time and tie shade to Numba's threading layer.
    Every kernel splits its work by w alone, so its output does not depend on `workers`."""
    def run(w):
        kernel(w, workers, *args, *(scratch() if scratch else ()))

    if workers == 1:
        run(0)
        return
    rest = [_pool(workers - 1).submit(run, w) for w in range(1, workers)]
    run(0)
    for job in rest:
        job.result()


_POOL, _POOL_SIZE = None, 0
_POOL_LOCK = threading.Lock()


def _pool(size: int):
    """A process-wide pool of at least `size` threads, kept between frames (starting threads
    costs about 0.1 ms each)."""
    global _POOL, _POOL_SIZE
    with _POOL_LOCK:
        if _POOL_SIZE < size:
            from concurrent.futures import ThreadPoolExecutor

            old, _POOL, _POOL_SIZE = _POOL, ThreadPoolExecutor(size, thread_name_prefix="shade"), size
            if old is not None:
                old.shutdown(wait=False)
        return _POOL


def is_cold(kernel) -> bool:
    """Whether Numba's cache lacks every compilation of kernel (a dispatcher), from its cache index
    (.nbi) alone: nothing is compiled. Warm when compiled in this process already, or when the index
    cannot be read the way this Numba version keeps it (say nothing rather than something false)."""
    if kernel.overloads:
        return False
    try:
        index = kernel._cache._cache_file._load_index()  # {} when missing or stale
        want = kernel._cache._index_key(None, kernel.targetctx.codegen())[1:]  # machine, code and closure
        return not any(tuple(key[1:]) == want for key in index)
    except Exception:  # another Numba's internals
        return False
