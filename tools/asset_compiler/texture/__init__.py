"""The texture asset kind: discovery and bake (see tools.asset_compiler.jobs)."""
