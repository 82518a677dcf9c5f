# Two commands do everything on a fresh Debian machine: `make play` and `make test`.
SHELL := /bin/bash
PY ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
DEB_PACKAGES := libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 libgles2 xvfb xauth libopenal1 libxkbcommon0

.PHONY: test play assets bench system venv clean

# Debian packages the renderer, the editors and audio need; only when root and missing.
system:
	@if [ "$$(id -u)" = "0" ] && command -v apt-get >/dev/null; then \
	  missing=""; for p in $(DEB_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	  if [ -n "$$missing" ]; then echo "installing Debian packages:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; fi; \
	fi

$(STAMP): pyproject.toml
	$(MAKE) system
	test -x $(VPY) || $(PY) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

assets: $(STAMP)
	$(VENV)/bin/sweetwater-assets build assets_src -o build/assets -j 2

test: $(STAMP)
	$(VPY) -m pytest -n 2 --dist loadgroup -p no:cacheprovider

bench: $(STAMP)
	$(VPY) -m bench

play: assets
	@if [ -n "$$DISPLAY" ]; then $(VENV)/bin/sweetwater --assets build/assets; \
	else echo "no display: running the headless demo (a bot plays); screenshots and frame_report.json in build/demo"; \
	  $(VENV)/bin/sweetwater --assets build/assets --headless --demo --seconds 60 --shot-every 4 --screenshots build/demo; fi

clean:
	rm -rf build .pytest_cache
