"""The editor's preview draws particles at half resolution; the measuring script's effect."""

import pytest

from tools.particle_editor.measure import dense
from tools.particle_editor.preview import PARTICLE_SCALE, LivePreview


def test_preview_defaults_to_half_resolution_particles_and_checks_scale():
    preview = LivePreview((64, 48))
    assert PARTICLE_SCALE == 0.5 and preview.scene.particle_scale == 0.5
    preview.set_particle_scale(1.0)
    assert preview.scene.particle_scale == 1.0
    with pytest.raises(ValueError, match="particle_scale"):
        preview.set_particle_scale(0.05)


def test_dense_effect_keeps_the_requested_particle_count():
    doc = dense("sparks", 20000)
    emission = doc.get("emitters[0]", "emission")
    assert emission["max_particles"] == 20000 and emission["bursts"] == []
