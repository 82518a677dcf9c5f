"""What the game does with a pack of each kind, without a window: the fuzz suite's proof
that a pack which validates cannot make the game raise."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from game.assets.pack import Pack, open_pack


def use_model(pack: Pack) -> None:
    """Load it, play every clip on an animator, pose, skin every mesh on the CPU (export's path)."""
    from game.anim.animator import Animator
    from game.anim.model import load_model
    from tools.asset_compiler.export import skinned_meshes

    model = load_model(pack)
    animator = Animator.from_model(model)
    for name in list(model.clips)[:4]:
        animator.play(name)
    for _ in range(3):
        animator.advance(1 / 30)
    assert animator.skin_palette().shape == (model.skeleton.num_joints, 4, 4)
    skinned_meshes(model, animator)


def use_level(pack: Pack) -> None:
    """Build the world (physics, entities, the player), step it, make the lights and placements."""
    from game.assets.level import read_level
    from game.engine.events import PlayerInput
    from game.gameplay.level import entity_matrix, render_lights
    from game.gameplay.world import GameWorld

    level = read_level(pack)
    render_lights(level)
    for entity in level.entities:
        entity_matrix(entity)
    for batch in level.batches:
        batch.indices.reshape(-1, 3)
    world = GameWorld(level, {}, seed=3)
    for step in range(20):
        world.step(PlayerInput(move=1.0, fire=step % 2 == 0, jump=step == 5))


def use_texture(pack: Pack) -> None:
    """Every level decoded as the no-compression upload path decodes it."""
    from game.assets.texture import read_texture

    texture = read_texture(pack)
    for index in range(min(len(texture.levels), 4)):
        image = texture.rgba(index)
        assert image.shape == (texture.levels[index].height, texture.levels[index].width, 4)


def use_particle(pack: Pack) -> None:
    """The effect played and simulated for a few steps, with the render arrays made."""
    from game.particles.compiled import effect_from_pack
    from game.particles.simulation import ParticleSystem

    effect = effect_from_pack(pack)
    system = ParticleSystem(capacity=256)
    system.play(effect, position=(0.0, 0.0, 0.0), seed=1)
    system.step(10)
    system.render_arrays()


def use_sound(pack: Pack) -> None:
    from game.assets.sound import read_sound

    sound = read_sound(pack)
    assert np.asarray(sound.pcm).ndim == 2


USES = {"model": use_model, "level": use_level, "texture": use_texture, "particle": use_particle, "sound": use_sound}


def use_file(path: Path) -> None:
    """Open a pack that validated and use it as the game would."""
    with open_pack(path) as pack:
        USES[pack.kind](pack)
