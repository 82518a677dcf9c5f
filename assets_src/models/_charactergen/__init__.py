"""Procedural soldier and guard characters (MD5 sources); run assets_src/generate_characters.py."""
