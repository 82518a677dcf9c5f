"""Renderer benchmarks: GPU vs CPU skinning on the same mesh, and the benchmark scene.

    .venv/bin/python -m bench.bench_render          # prints the figures
    run() -> dict                                   # the same figures for other tools

The scene (issue 3's target): ~100k static triangles, 20 skinned characters of 5k
vertices, 2 shadowed lights (directional key + spot), 10k alpha-sorted particles, at
1280x720. Reported: CPU ms to submit a frame (python_ms: in Python; cpu_ms: including
the driver's work inside draw calls, which llvmpipe does on this thread) and the total
frame time with the GPU (ctx.finish) on whatever rasterizer the context has.
"""

from __future__ import annotations

import time

import numpy as np

from game.render import primitives
from game.render.camera import Camera
from game.render.context import RenderTarget, create_headless_context
from game.render.gpu_skinning import GpuSkinner
from game.render.lights import DirectionalLight, SpotLight
from game.render.materials import Material
from game.render.meshes import upload_arrays
from game.render.particles import ParticleBatch
from game.render.renderer import DrawItem, Renderer


def _upload(ctx, m):
    return upload_arrays(
        ctx,
        m["positions"],
        m["normals"],
        m["triangles"],
        tangents=m["tangents"],
        uvs=m["uvs"],
        skin_joints=m.get("skin_joints"),
        skin_weights=m.get("skin_weights"),
    )


def _character():
    # 100 rings x 50 segments = 5000 vertices, 20 joints, 4 influences
    return primitives.skinned_tube(joints=20, length=1.8, radius=0.25, rings=99, segments=49, influences=4)


def bench_skinning(ctx, repeats: int = 20) -> dict:
    """GPU (transform feedback, incl. palette upload and read-back) vs numpy on one mesh."""
    from game.anim.skinning import skin_gpu_form

    tube = primitives.skinned_tube(joints=60, length=1.8, radius=0.25, rings=399, segments=99, influences=4)
    v = len(tube["positions"])
    palette = (primitives.bend_pose(tube["bind"], tube["parents"], 3.0) @ tube["inverse_bind"]).astype(np.float32)
    skinner = GpuSkinner(ctx, tube["positions"], tube["normals"], None, tube["skin_joints"], tube["skin_weights"])
    gp, _ = skinner.skin(palette)
    t0 = time.perf_counter()
    for _ in range(repeats):
        gp, _ = skinner.skin(palette)
    gpu_s = (time.perf_counter() - t0) / repeats
    args = (tube["positions"], tube["normals"], tube["skin_joints"], tube["skin_weights"], palette)
    cp, _ = skin_gpu_form(*args)
    t0 = time.perf_counter()
    for _ in range(max(repeats // 4, 3)):
        cp, _ = skin_gpu_form(*args)
    cpu_s = (time.perf_counter() - t0) / max(repeats // 4, 3)
    skinner.release()
    diag = float(np.linalg.norm(cp.max(0) - cp.min(0)))
    return {
        "skin_vertices": v,
        "gpu_skin_mverts_per_s": v / gpu_s / 1e6,
        "cpu_skin_mverts_per_s": v / cpu_s / 1e6,
        "gpu_over_cpu": cpu_s / gpu_s,
        "gpu_cpu_max_err_over_diag": float(np.abs(gp - cp).max()) / diag,
    }


def build_scene(ctx):
    sphere = primitives.uv_sphere(0.6, rings=32, segments=64)  # 4096 triangles
    box = primitives.box((0.8, 0.8, 0.8))
    floor = primitives.plane(60.0, uv_repeat=30)
    meshes = {"sphere": _upload(ctx, sphere), "box": _upload(ctx, box), "floor": _upload(ctx, floor)}
    char = _character()
    meshes["char"] = _upload(ctx, char)
    mats = [Material(base_colour=c) for c in ((0.7, 0.2, 0.2, 1), (0.2, 0.6, 0.3, 1), (0.3, 0.3, 0.8, 1))]
    floor_mat = Material(base_colour=(0.5, 0.5, 0.5, 1))
    rng = np.random.default_rng(7)
    statics = [DrawItem(meshes["floor"], floor_mat)]
    for i in range(24):
        m = np.eye(4, dtype=np.float32)
        m[:3, 3] = (rng.uniform(-14, 14), 0.6, rng.uniform(-8, 2))
        statics.append(DrawItem(meshes["sphere"], mats[i % 3], m))
    for i in range(60):
        m = np.eye(4, dtype=np.float32)
        m[:3, 3] = (rng.uniform(-14, 14), 0.4, rng.uniform(-8, 2))
        statics.append(DrawItem(meshes["box"], mats[(i + 1) % 3], m))
    chars = []
    for i in range(20):
        m = np.eye(4, dtype=np.float32)
        m[:3, 3] = (-12 + i * 1.25, 0.0, 3.0)
        chars.append(m)
    lights = [
        DirectionalLight(direction=(-0.4, -1.0, -0.5), intensity=1.0, shadow=True, shadow_distance=30),
        SpotLight(
            position=(0, 6, 6),
            direction=(0, -1, -0.8),
            intensity=40,
            range=25,
            inner_angle=25,
            outer_angle=35,
            shadow=True,
        ),
    ]
    n = 10_000
    particles = {
        "pos": np.column_stack([rng.uniform(-12, 12, n), rng.uniform(0.2, 4, n), rng.uniform(-6, 4, n)]),
        "size": rng.uniform(0.05, 0.3, n),
        "col": np.tile([1.0, 0.6, 0.2, 0.5], (n, 1)),
    }
    return meshes, statics, chars, char, lights, particles, mats


def bench_scene(ctx, frames: int = 10, size=(1280, 720)) -> dict:
    meshes, statics, chars, char, lights, particles, mats = build_scene(ctx)
    renderer = Renderer(ctx, shadow_resolution=1024)
    target = RenderTarget(ctx, size)
    camera = Camera(position=(0, 5, 16), target=(0, 1, 0), fov_y=55, far=80)
    char_mat = Material(base_colour=(0.8, 0.7, 0.5, 1))
    inv = char["inverse_bind"]
    poses = [primitives.bend_pose(char["bind"], char["parents"], a) @ inv for a in np.linspace(-4, 4, 9)]
    bounds = np.array([[-30, 0, -30], [30, 4, 30]])
    results = []
    for f in range(frames + 2):
        items = list(statics)
        for i, m in enumerate(chars):
            items.append(DrawItem(meshes["char"], char_mat, m, palette=poses[(i + f) % len(poses)]))
        batch = ParticleBatch(particles["pos"], particles["size"], particles["col"], blend="alpha")
        ctx.finish()
        t0 = time.perf_counter()
        stats = renderer.render(target, camera, items, lights, scene_bounds=bounds, particles=[batch])
        ctx.finish()
        total_ms = (time.perf_counter() - t0) * 1000
        if f >= 2:  # the first frames compile shaders
            results.append((stats, total_ms))
    image = target.read()
    tris = results[-1][0].triangles

    def med(values):
        return float(np.median(values))

    return {
        "frame_size": f"{size[0]}x{size[1]}",
        "triangles_main_pass": tris,
        "draw_calls": results[-1][0].draw_calls,
        "shadow_draw_calls": results[-1][0].shadow_draw_calls,
        "particles": results[-1][0].particles,
        "submit_python_ms": med([s.python_ms for s, _ in results]),
        "submit_python_ms_min": float(min(s.python_ms for s, _ in results)),
        "submit_cpu_ms": med([s.cpu_ms for s, _ in results]),
        "frame_total_ms": med([t for _, t in results]),
        "renderer": ctx.info.get("GL_RENDERER", "?"),
        "_image": image,
    }


def reference_ms(repeats: int = 50) -> float:
    """A fixed numpy workload (sort and gather 10k rows) timed in the same run: a yardstick
    for how fast this shared machine is right now (submit times scale with it)."""
    rng = np.random.default_rng(1)
    data = rng.random((10_000, 10)).astype(np.float32)
    times = []
    for _ in range(repeats):
        t0 = time.thread_time()
        data[np.argsort(data[:, 2])].sum()
        times.append(time.thread_time() - t0)
    return float(np.median(times) * 1000)


def run(frames: int = 10) -> dict:
    """All figures as a dict (the scene image under '_image')."""
    ctx = create_headless_context()
    out = {"reference_numpy_ms": reference_ms()}
    out.update(bench_skinning(ctx))
    out.update(bench_scene(ctx, frames))
    return out


def main() -> None:
    import sys

    out = run()
    image = out.pop("_image")
    if len(sys.argv) > 1:
        from game.render.context import save_png

        save_png(image, sys.argv[1])
    width = max(len(k) for k in out)
    for key, value in out.items():
        print(f"{key:<{width}}  {value:.4g}" if isinstance(value, float) else f"{key:<{width}}  {value}")


if __name__ == "__main__":
    main()
