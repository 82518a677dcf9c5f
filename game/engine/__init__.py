"""Engine services that know no gameplay: input events, settings, user files, log, audio, CLI style.

May import ``game.assets`` and ``game.errors`` only; gameplay and the app build on it.
"""
