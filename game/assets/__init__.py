"""Asset packs: the one format (writer and reader) and the runtime resources over it."""
from game.assets.pack import PackError, Pack, open_pack, write_pack, encode_pack, load_pack_bytes, atomic_write_bytes

__all__ = ["PackError", "Pack", "open_pack", "write_pack", "encode_pack", "load_pack_bytes",
           "atomic_write_bytes"]
