"""OpenGL 1.x fixed-function programs on shade's kernels (work in progress)."""
