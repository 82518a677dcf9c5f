"""The particle editor: a Dear PyGui app whose preview is game.render + game.particles.

``document.py`` holds the edited effect with undo/redo, save and autosave (no GUI);
``app.py`` is the window. Run: ``sweetwater-particles [EFFECT]`` or
``python -m tools.particle_editor [EFFECT]``.
"""
