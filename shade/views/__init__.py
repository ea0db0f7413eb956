"""Views that show why the methods look as they do, built on the renderer's own stages:
compare (a grid of modes x tessellation levels), trace (one polygon's scan conversion, step by
step), error (each mode against the exact sphere) and overlay (edges and normals over an image)."""
