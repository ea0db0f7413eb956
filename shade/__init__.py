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
