"""A test-only asset kind whose bake can hold a worker until the test kills it.

``blockers/<name>.txt`` (a particle effect's JSON) -> ``blockers/<name>.swpak``, baked
as the particle kind bakes it: a pack the game's reader takes, as every bake must make.
With $SWEETWATER_TEST_RENDEZVOUS set when the build discovers, the bake first writes
``started-<pid>`` there and waits for ``release`` in the same folder: the test sees which
worker process runs the job, kills it, and lets the re-run through.
"""
