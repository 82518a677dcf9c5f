"""What the inspector shows for an emitter: every field, its widget kind and limits.

Kept apart from the window code so the inspector and its tests share one list.
"""

from __future__ import annotations

from game.particles.effect import BLENDS, EMIT_FROM, FLIPBOOK_MODES, SHAPES, SORTS, SPACES

# (field path inside the emitter, label, kind, options)
SECTIONS: list[tuple[str, list[tuple[str, str, str, dict]]]] = [
    (
        "Emission",
        [
            ("emission.rate", "rate / s (t in s)", "curve", {"t_max": None}),
            ("emission.duration", "duration s", "float", {"min": 0.01, "max": 30.0}),
            ("emission.looping", "looping", "bool", {}),
            ("emission.start_delay", "start delay s", "float", {"min": 0.0, "max": 30.0}),
            ("emission.prewarm", "prewarm", "bool", {}),
            ("emission.max_particles", "max particles", "int", {"min": 1, "max": 1_000_000}),
            (
                "emission.bursts",
                "bursts",
                "records",
                {
                    "fields": [
                        ("time", "float", 0.0),
                        ("count", "int", 10),
                        ("repeat", "int", 1),
                        ("interval", "float", 0.1),
                    ]
                },
            ),
        ],
    ),
    (
        "Shape",
        [
            ("shape.type", "type", "choice", {"items": SHAPES}),
            ("shape.emit_from", "emit from", "choice", {"items": EMIT_FROM}),
            ("shape.radius", "radius", "float", {"min": 0.0, "max": 20.0}),
            ("shape.angle", "cone angle", "float", {"min": 0.0, "max": 90.0}),
            ("shape.size", "box size", "vec3", {}),
            ("shape.length", "edge length", "float", {"min": 0.0, "max": 20.0}),
        ],
    ),
    (
        "Start",
        [
            ("start.lifetime", "lifetime s", "range", {"min": 0.001}),
            ("start.speed", "speed m/s", "range", {}),
            ("start.direction", "direction", "vec3", {}),
            ("start.spread", "spread deg", "float", {"min": 0.0, "max": 180.0}),
            ("start.size", "size m", "range", {"min": 0.0}),
            ("start.rotation", "rotation deg", "range", {}),
            ("start.angular_velocity", "spin deg/s", "range", {}),
            ("start.color", "colour", "color_range", {}),
            ("seed", "seed", "int", {"min": 0, "max": 2**31 - 1}),
        ],
    ),
    (
        "Forces",
        [
            ("forces.gravity", "gravity", "vec3", {}),
            ("forces.drag", "drag 1/s", "float", {"min": 0.0, "max": 50.0}),
            ("forces.wind", "wind m/s", "vec3", {}),
            ("forces.turbulence.strength", "turbulence", "float", {"min": 0.0, "max": 50.0}),
            ("forces.turbulence.frequency", "turb. frequency", "float", {"min": 0.0, "max": 20.0}),
            ("forces.turbulence.scroll", "turb. scroll", "float", {"min": -10.0, "max": 10.0}),
            ("forces.vortex.strength", "vortex", "float", {"min": -50.0, "max": 50.0}),
            ("forces.vortex.axis", "vortex axis", "vec3", {}),
            ("forces.vortex.center", "vortex centre", "vec3", {}),
            (
                "forces.attractors",
                "attractors",
                "records",
                {
                    "fields": [
                        ("position", "vec3", [0.0, 0.0, 0.0]),
                        ("strength", "float", 1.0),
                        ("radius", "float", 1.0),
                    ]
                },
            ),
        ],
    ),
    (
        "Over lifetime",
        [
            ("over_lifetime.color", "colour", "gradient", {}),
            ("over_lifetime.size", "size", "curve", {"t_max": 1.0}),
            ("over_lifetime.speed", "speed", "curve", {"t_max": 1.0}),
            ("over_lifetime.rotation_speed", "rotation speed", "curve", {"t_max": 1.0}),
        ],
    ),
    (
        "Flipbook",
        [
            ("flipbook.rows", "rows", "int", {"min": 1, "max": 64}),
            ("flipbook.cols", "columns", "int", {"min": 1, "max": 64}),
            ("flipbook.mode", "mode", "choice", {"items": FLIPBOOK_MODES}),
            ("flipbook.fps", "fps", "float", {"min": 0.0001, "max": 120.0}),
            ("flipbook.random_start", "random start", "bool", {}),
        ],
    ),
    (
        "Render",
        [
            ("render.texture", "texture", "text", {}),
            ("render.blend", "blend", "choice", {"items": BLENDS}),
            ("render.soft_fade", "soft fade m", "float", {"min": 0.0, "max": 5.0}),
            ("render.sort", "sort", "choice", {"items": SORTS}),
            ("render.space", "space", "choice", {"items": SPACES}),
        ],
    ),
    (
        "Collision",
        [
            ("collision.enabled", "enabled", "bool", {}),
            ("collision.play_plane", "play plane", "bool", {}),
            ("collision.plane_z", "plane z", "float", {"min": -20.0, "max": 20.0}),
            ("collision.floor", "floor", "bool", {}),
            ("collision.floor_height", "floor height", "float", {"min": -20.0, "max": 20.0}),
            ("collision.bounce", "bounce", "float", {"min": 0.0, "max": 2.0}),
            ("collision.friction", "friction", "float", {"min": 0.0, "max": 1.0}),
            ("collision.kill", "kill on contact", "bool", {}),
        ],
    ),
]

ALL_FIELDS = [field for _, rows in SECTIONS for field, _, _, _ in rows]
