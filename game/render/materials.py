"""Materials: what a mesh's surface looks like under the Blinn-Phong model."""

from __future__ import annotations

from dataclasses import dataclass

import moderngl


@dataclass(eq=False)
class Material:
    """Base colour (linear factor times an sRGB texture), normal map, Blinn-Phong specular."""

    base_colour: tuple[float, float, float, float] = (0.8, 0.8, 0.8, 1.0)
    base_texture: moderngl.Texture | None = None
    normal_texture: moderngl.Texture | None = None
    normal_strength: float = 1.0
    specular: float = 0.25  # specular colour (white) strength
    shininess: float = 32.0  # Blinn-Phong exponent
    double_sided: bool = False
    alpha_cutoff: float = 0.0  # > 0: fragments with base alpha below it are cut (grills, foliage)
    shader: str = "mesh"  # vertex/fragment stem in shaders/
    matte: bool = False  # diffuse only: no normal map, no specular (cheap large floors)
    receive_shadows: bool = True  # False: drawn without shadow lookups (ground no shadow reaches)
