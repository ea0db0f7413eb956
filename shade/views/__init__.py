"""Views that show why the methods look as they do, built on the renderer's own stages:
compare (a grid of modes x tessellation levels), trace (one polygon's scan conversion, step by
step), error (each mode against the exact sphere) and overlay (edges and normals over an image)."""

SUBMODULES = ("compare", "error", "overlay", "trace")


def __getattr__(name):
    """shade.views.compare ...: each view's module imported on first use."""
    if name in SUBMODULES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
