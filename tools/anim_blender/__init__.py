"""The animation blender: edit a model's priorities, prioritized joints and fades.

``document.py`` holds the edited settings with undo/redo and the save (no GUI);
``mix.py`` plays several animations at once through the game's Animator;
``camera.py`` and ``viewport.py`` draw the preview with game.render; ``layout.py`` makes
the Dear PyGui widgets and ``app.py`` is the controller and ``main()``.
Run: ``sweetwater-anim [MODEL_DIR]`` or ``python -m tools.anim_blender [MODEL_DIR]``.
"""
