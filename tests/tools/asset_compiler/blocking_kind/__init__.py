"""A test-only asset kind whose bake can hold a worker until the test kills it.

``blockers/<name>.txt`` -> ``blockers/<name>.swpak`` (the text's bytes in one section).
With $SWEETWATER_TEST_RENDEZVOUS set when the build discovers, the bake first writes
``started-<pid>`` there and waits for ``release`` in the same folder: the test sees which
worker process runs the job, kills it, and lets the re-run through.
"""
