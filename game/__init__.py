"""Sweet Water game runtime. Never imports from tools/."""
