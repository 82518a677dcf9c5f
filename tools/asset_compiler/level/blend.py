"""``.blend`` level sources: exported through a persistent bpy worker, then baked as glTF.

``assets_src/levels/<name>/<name>.blend`` bakes like a glTF level: a Blender process
(``python -m tools.asset_compiler.level.blend_worker``, the ``bpy`` module from the
package index) opens it and writes glTF with the add-on's export settings into a
temporary folder, and :func:`tools.asset_compiler.level.bake.bake_file` bakes that as if
it stood in the level's folder. Images are referenced where they are on disk, so the
textures are the files Blender shows.

Blender starts once per build process, not once per file: each build process (one per
``-j`` slot) keeps one worker for every ``.blend`` job it gets, and the worker ends with
the process (or when its input closes). A worker that cannot start, dies or does not
answer in time is killed and the job fails with one line; the next job starts a fresh
one. ``SWEETWATER_BLEND_TIMEOUT`` (seconds for a start and for each file, default 120) and
``SWEETWATER_BLEND_WORKER`` (the worker's command line, for tests) tune it.
"""

from __future__ import annotations

import atexit
import contextlib
import json
import os
import selectors
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from tools.asset_compiler.errors import BuildWarnings, SourceError
from tools.asset_compiler.jobs import BakeResult

REPO = Path(__file__).resolve().parents[3]
INSTALL_HINT = "install Blender's bpy module: pip install -e '.[blender]'"


class BlendWorkerError(Exception):
    """The worker failed (not the file): the message is one line."""


def export_timeout() -> float:
    try:
        return float(os.environ.get("SWEETWATER_BLEND_TIMEOUT", "120"))
    except ValueError:
        return 120.0


def worker_command() -> list[str]:
    custom = os.environ.get("SWEETWATER_BLEND_WORKER")
    if custom:
        return shlex.split(custom)
    return [sys.executable, "-m", "tools.asset_compiler.level.blend_worker"]


class BlendWorker:
    """One bpy process and its JSON-lines pipe; every wait on it has a deadline."""

    def __init__(self) -> None:
        self.process: subprocess.Popen[bytes] | None = None
        self.version = ""
        self.log = tempfile.TemporaryFile()  # noqa: SIM115 - the worker's stderr, kept for its error line
        self.exports = 0

    def start(self) -> None:
        env = dict(os.environ)
        env["PYTHONPATH"] = os.pathsep.join([str(REPO), *filter(None, [env.get("PYTHONPATH")])])
        self.log.seek(0)
        self.log.truncate()
        try:
            self.process = subprocess.Popen(
                worker_command(), stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log, env=env
            )
        except OSError as exc:
            raise BlendWorkerError(f"cannot start Blender ({exc}); {INSTALL_HINT}") from exc
        answer = self._read(export_timeout(), "starting")
        if "ready" not in answer:
            problem = answer.get("error", answer)
            self.close()
            raise BlendWorkerError(f"Blender is not available: {problem}; {INSTALL_HINT}")
        self.version = str(answer["ready"])

    def export(self, blend: Path, gltf: Path, timeout: float) -> dict[str, Any]:
        if self.process is None or self.process.poll() is not None:
            self.start()
        request = json.dumps({"blend": str(blend), "out": str(gltf)}) + "\n"
        try:
            assert self.process is not None and self.process.stdin is not None
            self.process.stdin.write(request.encode())
            self.process.stdin.flush()
        except OSError as exc:
            self.close()
            raise BlendWorkerError(f"Blender worker is gone ({exc})") from exc
        answer = self._read(timeout, "exporting")
        self.exports += 1
        return answer

    def _read(self, timeout: float, doing: str) -> dict[str, Any]:
        """The worker's next line as JSON, or an error when it dies or takes too long."""
        assert self.process is not None and self.process.stdout is not None
        out = self.process.stdout
        deadline = time.monotonic() + timeout
        with selectors.DefaultSelector() as selector:
            selector.register(out, selectors.EVENT_READ)
            while True:
                left = deadline - time.monotonic()
                if left <= 0:
                    self.close()
                    raise BlendWorkerError(f"Blender did not answer in {timeout:g} s ({doing}); the worker was stopped")
                if selector.select(left):
                    line = out.readline()
                    break
        if not line:
            code = self.process.wait(timeout=5)
            tail = self._log_tail()
            self.close()
            raise BlendWorkerError(f"Blender stopped ({doing}, exit code {code}){': ' + tail if tail else ''}")
        try:
            answer = json.loads(line)
        except ValueError:
            self.close()
            raise BlendWorkerError(f"Blender worker said something unexpected: {line[:200]!r}") from None
        return answer if isinstance(answer, dict) else {"error": repr(answer)}

    def _log_tail(self) -> str:
        try:
            self.log.seek(0)
            lines = [line.strip() for line in self.log.read().decode("utf-8", "replace").splitlines() if line.strip()]
        except OSError:
            return ""
        return lines[-1][:300] if lines else ""

    def close(self) -> None:
        process, self.process = self.process, None
        if process is None:
            return
        try:
            if process.poll() is None and process.stdin is not None:
                process.stdin.write(b'{"quit": true}\n')
                process.stdin.close()
                process.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):
            pass
        if process.poll() is None:
            process.kill()
            process.wait()
        for stream in (process.stdin, process.stdout):
            if stream is not None:
                with contextlib.suppress(OSError):
                    stream.close()


_WORKER: BlendWorker | None = None


def worker() -> BlendWorker:
    """This process's worker (one per build process, so one per -j slot)."""
    global _WORKER
    if _WORKER is None:
        _WORKER = BlendWorker()
        atexit.register(close_worker)
        try:  # pool processes leave through multiprocessing, which skips atexit
            from multiprocessing import util

            util.Finalize(None, close_worker, exitpriority=10)
        except ImportError:  # pragma: no cover
            pass
    return _WORKER


def close_worker() -> None:
    global _WORKER
    if _WORKER is not None:
        _WORKER.close()
        _WORKER = None


def bake_blend(
    path: Path, warnings: BuildWarnings, name: str | None = None, settings: dict[str, Any] | None = None
) -> BakeResult:
    """Export ``path`` through the worker and bake the glTF as the level in its folder."""
    from tools.asset_compiler.level.bake import bake_file

    path = Path(path)
    with tempfile.TemporaryDirectory(prefix="sweetwater-blend-") as tmp:
        gltf = Path(tmp) / f"{path.stem}.gltf"
        try:
            answer = worker().export(path.resolve(), gltf, export_timeout())
        except BlendWorkerError as exc:
            raise SourceError(path, None, str(exc)) from None
        if "error" in answer or not gltf.is_file():
            raise SourceError(path, None, f"Blender could not export it: {answer.get('error', 'no glTF written')}")
        _point_images_at_their_files(gltf, path, Path(tmp))
        inner = BuildWarnings()
        try:
            meta, arrays = bake_file(gltf, inner, name=name, settings=settings, check_level=True, folder=path.parent)
        except SourceError as exc:
            raise SourceError(path, exc.line, exc.message.replace(str(gltf), str(path))) from None
        finally:
            warnings.lines += [line.replace(str(gltf), str(path)) for line in inner.lines]
    meta["source"] = path.name
    return meta, arrays


def _point_images_at_their_files(gltf: Path, blend: Path, tmp: Path) -> None:
    """Make the glTF's image URIs absolute paths of the files Blender reads; an image the
    exporter had to write out (packed in the .blend, generated) is an error."""
    doc = json.loads(gltf.read_text(encoding="utf-8"))
    for image in doc.get("images", []):
        uri = image.get("uri")
        if not uri or uri.startswith("data:"):
            continue
        from urllib.parse import unquote

        file = (gltf.parent / unquote(uri)).resolve()
        if file.is_relative_to(tmp.resolve()):
            raise SourceError(
                blend,
                None,
                f"image {image.get('name', uri)!r} is packed in the .blend or generated: "
                "save it as a PNG in assets_src/textures/ or the level's folder",
            )
        image["uri"] = file.as_posix()
    gltf.write_text(json.dumps(doc), encoding="utf-8")
