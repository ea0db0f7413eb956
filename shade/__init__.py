"""shade: flat, Gouraud and Phong shading of triangle meshes by edge-table scan conversion."""
from .camera import Camera
from .errors import ShadeError
from .framebuffer import Image
from .lighting import DirectionalLight, Headlight, Material, PointLight, SpotLight
from .mesh import Mesh, load_mesh
from .render import render, warmup

__version__ = "0.1.0"
__all__ = ["Camera", "DirectionalLight", "Headlight", "Image", "Material", "Mesh", "PointLight", "ShadeError",
           "SpotLight", "load_mesh", "render", "warmup", "__version__"]

SUBMODULES = ("batch", "camera", "clip", "diagnose", "errors", "framebuffer", "kernels", "lighting", "mesh", "raster",
              "scene", "shapes", "turntable", "vertex", "views")


def __getattr__(name):
    """shade.scene, shade.views, shade.batch ...: each submodule imported on first use."""
    if name in SUBMODULES:
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(SUBMODULES))
