"""The programs' top: the game's command line, its window and its headless runner.

Owns start-up and the loop around a :class:`~game.app.session.Session`; may import
every other ``game`` package, and nothing imports it.
"""
