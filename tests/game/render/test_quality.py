"""Quality tiers (issue 17 item 16): a software renderer is recognised and gets the low
tier, said in one line; lights and characters out of view are not drawn."""

from __future__ import annotations

import numpy as np
import pytest

from game.render.camera import Camera, frustum_planes, sphere_in_frustum, spheres_in_frustum
from game.render.lights import DirectionalLight, PointLight, SpotLight, lights_in_view
from game.render.quality import FULL, LOW, choose_quality, is_software_renderer


@pytest.mark.parametrize(
    "renderer, software",
    [
        ("llvmpipe (LLVM 15.0.6, 256 bits)", True),
        ("softpipe", True),
        ("Google SwiftShader", True),
        ("Mesa Intel(R) UHD Graphics 620 (KBL GT2)", False),
        ("NVIDIA GeForce RTX 3060/PCIe/SSE2", False),
        ("AMD Radeon RX 6600 (radeonsi, navi23, LLVM 15.0.7, DRM 3.49)", False),
    ],
)
def test_software_renderers_are_recognised(renderer: str, software: bool) -> None:
    assert is_software_renderer(renderer) is software
    quality, line = choose_quality(renderer)
    assert quality is (LOW if software else FULL)
    assert "\n" not in line and line.startswith(f"quality {quality.name}: ")
    if software:
        assert "software renderer" in line and "--quality full" in line and "512 shadow maps" in line


def test_asking_overrides_the_choice() -> None:
    assert choose_quality("llvmpipe", "full")[0] is FULL
    assert choose_quality("NVIDIA", "low")[0] is LOW
    with pytest.raises(ValueError):
        choose_quality("llvmpipe", "ultra")


def test_the_low_tier_draws_at_most_90k_pixels() -> None:
    assert LOW.render_size((960, 540)) == (400, 225)
    assert LOW.render_size((640, 360)) == (320, 180)  # half size: under the pixel limit
    w, h = LOW.render_size((1920, 1080))
    assert w * h <= 400 * 225 + 500 and abs(w / h - 16 / 9) < 0.01
    assert FULL.render_size((1920, 1080)) == (1920, 1080)
    assert not LOW.soft_particles and LOW.shadow_resolution < FULL.shadow_resolution


def _camera() -> Camera:
    return Camera(position=(0.0, 2.0, 13.0), target=(0.0, 2.0, 0.0), fov_y=42.0, near=0.3, far=80.0, aspect=16 / 9)


def test_lights_out_of_view_are_left_out() -> None:
    sun = DirectionalLight(shadow=True)
    near = PointLight(position=(3.0, 2.0, -2.0), range=9.0)
    edge = SpotLight(position=(-20.0, 3.0, 0.0), range=12.0)  # its reach crosses into the view
    far = PointLight(position=(60.0, 2.0, -2.0), range=9.0)
    behind = PointLight(position=(0.0, 2.0, 40.0), range=5.0)
    kept = lights_in_view([sun, near, edge, far, behind], _camera().view_proj())
    assert kept == [sun, near, edge]


def test_sphere_culling_is_conservative() -> None:
    planes = frustum_planes(_camera().view_proj())
    assert sphere_in_frustum(planes, (0, 2, 0), 0.1)
    assert not sphere_in_frustum(planes, (40, 2, 0), 4.0)
    rng = np.random.default_rng(7)
    view_proj = _camera().view_proj()
    for _ in range(200):  # a point inside the frustum is never culled
        p = np.append(rng.uniform(-30, 30, 3), 1.0)
        clip = view_proj @ p
        if clip[3] > 0 and np.all(np.abs(clip[:3]) <= clip[3]):
            assert sphere_in_frustum(planes, p[:3], 0.0)


def test_spheres_at_once_match_one_at_a_time_bit_for_bit() -> None:
    """The batched cull (GameView's characters) against the single test, with radii set
    to each centre's own nearest plane distance: on the boundary, where a rounding
    difference would flip the answer."""
    rng = np.random.default_rng(11)
    for trial in range(40):
        camera = Camera(position=tuple(rng.normal(0.0, 6.0, 3)), target=(0.0, 1.0, 0.0), fov_y=50)
        camera.aspect = 16 / 9
        planes = frustum_planes(camera.view_proj())
        centres = rng.normal(0.0, 20.0, (64, 3))
        centres[::2, 2] = 0.0  # characters stand at z = 0
        for radius in (0.0, 1.2, *(-(planes[:, :3] @ c + planes[:, 3]).min() for c in centres[:6])):
            one = [sphere_in_frustum(planes, c, radius) for c in centres]
            assert spheres_in_frustum(planes, centres, radius).tolist() == one, (trial, radius)
        radii = np.array([-(planes[:, :3] @ c + planes[:, 3]).min() for c in centres])  # each its own
        radii[::3] = rng.uniform(0.0, 5.0, len(radii[::3]))
        one = [sphere_in_frustum(planes, c, r) for c, r in zip(centres, radii, strict=True)]
        assert spheres_in_frustum(planes, centres, radii).tolist() == one, trial
