"""The game itself: the world and its entities, levels, inventory, saves, screens, HUD, bot.

May import the engine, assets, anim, particles, physics and render; never ``game.app``.
"""
