# Two commands do everything on a fresh Debian machine: `make play` and `make test`.
SHELL := /bin/bash
PY ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
PIP := $(VPY) -m pip
# Every install takes the exact versions of constraints.txt (the ranges are in pyproject.toml),
# the build backend's too: the same set on every machine and every CI run.
LOCK := constraints.txt
INSTALL := $(PIP) install -q -c $(LOCK) --build-constraint $(LOCK)
# .[all,test]: everything, for make test; .[compiler]: the game and the compiler, for make play
STAMP := $(VENV)/.installed
PLAY_STAMP := $(VENV)/.installed-play
# more pytest arguments, e.g. make test PYTEST_ARGS='-m "not packaging"' (skips the wheel tests)
PYTEST_ARGS ?=
DEB_PACKAGES := libegl1 libegl-mesa0 libgl1-mesa-dri libgl1 libgles2 xvfb xauth libopenal1 libxkbcommon0

.PHONY: test check play assets bench system venv lock clean addon levels

# Debian packages the renderer, the editors and audio need; only when root and missing.
system:
	@if [ "$$(id -u)" = "0" ] && command -v apt-get >/dev/null; then \
	  missing=""; for p in $(DEB_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	  if [ -n "$$missing" ]; then echo "installing Debian packages:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; fi; \
	fi

# The venv with the pinned pip (older pips lack --build-constraint).
$(VENV)/.pip: $(LOCK)
	$(MAKE) system
	test -x $(VPY) || $(PY) -m venv $(VENV)
	$(PIP) install -q -c $(LOCK) --upgrade pip
	touch $@

$(STAMP): pyproject.toml $(LOCK) $(VENV)/.pip
	$(INSTALL) -e '.[all,test]'
	touch $@

# make play needs the compiler (it bakes), not the editors or the test tools; a full install will do.
$(PLAY_STAMP): pyproject.toml $(LOCK) $(VENV)/.pip
	if [ ! -f $(STAMP) ] || [ $(STAMP) -ot pyproject.toml ] || [ $(STAMP) -ot $(LOCK) ]; then \
	  $(INSTALL) -e '.[compiler]'; fi
	touch $@

venv: $(STAMP)

# Lint, format and type checks (configured in pyproject.toml): `make test` runs it first.
check: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy

test: check
	$(VPY) -m pytest -n 2 --dist loadgroup -p no:cacheprovider $(PYTEST_ARGS)

# Upgrade to the newest versions pyproject.toml's ranges allow, then pin them in constraints.txt.
lock: $(VENV)/.pip
	$(PIP) install -q --upgrade --upgrade-strategy eager -e '.[all,test]'
	$(VPY) .ci/lock.py
	touch $(STAMP)

assets: $(PLAY_STAMP)
	$(VENV)/bin/sweetwater-assets build assets_src -o build/assets -j 2

# the Blender add-on's zip (build/blender/sweetwater_level.zip; docs/level-design.md)
addon: $(STAMP)
	$(VPY) -m tools.blender_addon.build -o build/blender

# the shipped levels' .blend sources, rebuilt through the add-on from assets_src/generate_levels.py
levels: $(STAMP)
	$(VPY) assets_src/make_level_blends.py

bench: $(STAMP)
	$(VPY) -m bench

play: assets
	@if [ -n "$$DISPLAY" ]; then $(VENV)/bin/sweetwater --assets build/assets; \
	else echo "no display: running the headless demo (a bot plays); screenshots and frame_report.json in build/demo"; \
	  $(VENV)/bin/sweetwater --assets build/assets --headless --demo --seconds 60 --shot-every 4 --screenshots build/demo; fi

clean:
	rm -rf build .pytest_cache
