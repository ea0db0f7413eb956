"""shade: flat, Gouraud and Phong shading of triangle meshes by edge-table scan conversion.

`import shade` is instant: it loads no submodule (so neither numba nor trimesh). Each public
name below, and each submodule, is imported on first use: `shade.render(...)`,
`from shade import render, Material` and `shade.views.trace` all work as if imported here.
"""
import importlib as _importlib
import sys as _sys
import types as _types

__version__ = "0.1.0"

# public name: the submodule that defines it
NAMES = {
    "Camera": "camera", "ShadeError": "errors", "Image": "framebuffer",
    "DirectionalLight": "lighting", "Headlight": "lighting", "Material": "lighting", "PointLight": "lighting",
    "SpotLight": "lighting", "Mesh": "mesh", "load_mesh": "mesh", "Options": "options", "prepare": "render",
    "render": "render", "Renderer": "render", "warmup": "warmup",
}
__all__ = sorted(NAMES) + ["__version__"]

SUBMODULES = ("batch", "camera", "clip", "diagnose", "errors", "files", "formats", "framebuffer", "geometry", "kernels",
              "lighting", "loaders", "mesh", "meshcache", "metadata", "options", "raster", "scene", "shapes", "turntable",
              "vertex", "views")


def __getattr__(name):
    """shade.render, shade.Material ...: the name's submodule imported on first use; shade.scene,
    shade.views, shade.batch ...: the submodule itself."""
    if name in NAMES:
        value = getattr(_importlib.import_module(f".{NAMES[name]}", __name__), name)
        globals()[name] = value  # found here from now on, without this function
        return value
    if name in SUBMODULES:
        return _importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(NAMES) | set(SUBMODULES))


class _Package(_types.ModuleType):
    """The function render shares its name with its module, shade.render: importing the module
    (`from shade.render import prepare`) makes Python bind the module as the package's attribute
    `render`. That binding is turned into the function, so `shade.render(...)` always renders, as
    it did when __init__ imported the function itself."""

    def __setattr__(self, name, value):
        if isinstance(value, _types.ModuleType) and name in NAMES and value.__name__ == f"{__name__}.{name}":
            value = getattr(value, name)
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Package
