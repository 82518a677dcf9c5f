"""sweetwater-assets: bakes assets_src/ into .swpak packs."""

# Part of every job's key, the state file and the shared cache: bump it whenever the same
# sources bake to different bytes (0.1.1: model skinning always by the sparse product).
COMPILER_VERSION = "0.1.1"
