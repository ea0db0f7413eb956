"""Numba kernels: plain @njit functions over contiguous arrays and scalars.

Dtype policy: geometry, attributes and lighting in float64; the colour buffer is float32,
the depth buffer float64 (so the strict less-than test compares like with like).
No fastmath: the pixels must be the same on every run and for every thread count.
"""
import functools

import numba

jit = functools.partial(numba.njit, cache=True, error_model="numpy")
