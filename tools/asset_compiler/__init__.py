"""sweetwater-assets: bakes assets_src/ into .swpak packs."""

COMPILER_VERSION = "0.1.0"
