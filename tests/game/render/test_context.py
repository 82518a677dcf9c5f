import numpy as np
import pytest

from game.render.context import RenderTarget, load_png, save_png

pytestmark = pytest.mark.gl


def test_target_any_size_reads_back_top_row_first(ctx, renderer):
    target = RenderTarget(ctx, (37, 21))
    target.clear((0.5, 0.0, 1.0, 1.0))
    target.resolve(renderer.library)
    image = target.read()
    assert image.shape == (21, 37, 4) and image.dtype == np.uint8
    # linear 0.5 encodes to sRGB 0.7354 -> 188: output is sRGB-correct, not linear
    assert tuple(image[0, 0]) == (188, 0, 255, 255)
    target.release()


def test_rejects_empty_size(ctx):
    with pytest.raises(ValueError, match="positive"):
        RenderTarget(ctx, (0, 10))


def test_png_round_trip(tmp_path):
    image = np.random.default_rng(0).integers(0, 256, (8, 9, 4), dtype=np.uint8)
    save_png(image, tmp_path / "a" / "x.png")
    assert np.array_equal(load_png(tmp_path / "a" / "x.png"), image)


def test_srgb_target_encodes_writes_and_needs_no_resolve(ctx):
    target = RenderTarget(ctx, (5, 3), hdr=False)
    target.begin()
    target.clear((0.5, 0.0, 1.0, 1.0))
    target.end()
    target.resolve(None)  # nothing to do: the colour is the output
    assert target.output is target.colour
    assert tuple(target.read()[0, 0]) == (188, 0, 255, 255)
    target.release()


def test_srgb_target_draws_into_a_given_texture_and_leaves_it_alive(ctx):
    from game.render.context import GL_SRGB8_ALPHA8

    texture = ctx.texture((4, 4), 4, internal_format=GL_SRGB8_ALPHA8)
    target = RenderTarget(ctx, (4, 4), hdr=False, colour=texture)
    target.begin()
    target.clear((1.0, 0.5, 0.0, 1.0))
    target.end()
    target.release()
    assert tuple(np.frombuffer(texture.read(), np.uint8)[:4]) == (255, 188, 0, 255)
    with pytest.raises(ValueError, match="hdr=False"):
        RenderTarget(ctx, (4, 4), colour=texture)
