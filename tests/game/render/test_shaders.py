import os
import time

import pytest

from game.render.shaders import ShaderError, ShaderLibrary, expand

pytestmark = pytest.mark.gl

VERT = "#version 330 core\nin vec3 in_position;\nvoid main() { gl_Position = vec4(in_position, 1.0); }\n"


def write(root, name, text):
    path = root / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_include_expands_once_and_maps_lines(tmp_path):
    write(tmp_path, "common/a.glsl", "float a() { return 1.0; }\n")
    write(tmp_path, "common/b.glsl", '#include "a.glsl"\nfloat b() { return a(); }\n')
    write(tmp_path, "x.frag", '#version 330 core\n#include "common/b.glsl"\n#include "common/a.glsl"\nout vec4 c;\n')
    src = expand(tmp_path / "x.frag", tmp_path, {"FOO": 3})
    assert src.text.count("float a()") == 1
    assert "#define FOO 3" in src.text
    lines = src.text.splitlines()
    b_line = lines.index("float b() { return a(); }") + 1
    assert src.origin(b_line)[1] == 2 and src.origin(b_line)[0].endswith("common/b.glsl")


def test_compile_error_names_included_file_and_line(ctx, tmp_path):
    write(tmp_path, "common/bad.glsl", "// helper\nfloat helper() {\n    return undefined_thing;\n}\n")
    write(
        tmp_path,
        "bad.frag",
        '#version 330 core\n#include "common/bad.glsl"\nout vec4 c;\nvoid main() { c = vec4(helper()); }\n',
    )
    write(tmp_path, "ok.vert", VERT)
    lib = ShaderLibrary(ctx, tmp_path)
    with pytest.raises(ShaderError) as info:
        lib.program("ok.vert", "bad.frag")
    message = str(info.value)
    assert "common/bad.glsl:3:" in message, message
    assert "undefined_thing" in message


def test_compile_error_in_vertex_stage(ctx, tmp_path):
    write(tmp_path, "v.vert", "#version 330 core\n\nvoid main() {\n  gl_Position = vec4(nope);\n}\n")
    write(tmp_path, "f.frag", "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n")
    with pytest.raises(ShaderError, match=r"v\.vert:4: "):
        ShaderLibrary(ctx, tmp_path).program("v.vert", "f.frag")


def test_missing_include_and_missing_file(ctx, tmp_path):
    write(tmp_path, "m.frag", '#version 330 core\n#include "nope.glsl"\n')
    write(tmp_path, "ok.vert", VERT)
    lib = ShaderLibrary(ctx, tmp_path)
    with pytest.raises(ShaderError, match=r"m\.frag:2: cannot read shader .*nope\.glsl"):
        lib.program("ok.vert", "m.frag")
    with pytest.raises(ShaderError, match="cannot read shader"):
        lib.program("missing.vert")


def test_shipped_shaders_compile(ctx):
    lib = ShaderLibrary(ctx)
    lib.program("mesh.vert", "mesh.frag")
    for k in (4, 8):
        lib.program("mesh.vert", "mesh.frag", defines={"SKINNED": None, "INFLUENCES": k})
        lib.program("mesh.vert", "depth.frag", defines={"SKINNED": None, "INFLUENCES": k})
    lib.program("particles.vert", "particles.frag")
    lib.program("debug_lines.vert", "debug_lines.frag")
    lib.program("fullscreen.vert", "resolve.frag")


def test_hot_reload_recompiles_and_keeps_old_on_error(ctx, tmp_path):
    write(tmp_path, "v.vert", VERT)
    frag = write(tmp_path, "f.frag", "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n")
    lib = ShaderLibrary(ctx, tmp_path)
    first = lib.program("v.vert", "f.frag")
    assert lib.reload_changed() == []
    frag.write_text("#version 330 core\nout vec4 c;\nuniform float k;\nvoid main() { c = vec4(k); }\n")
    os.utime(frag, ns=(time.time_ns() + 10**9, time.time_ns() + 10**9))
    assert lib.reload_changed() == []
    second = lib.program("v.vert", "f.frag")
    assert second is not first and "k" in second and lib.reloads == 1
    frag.write_text("#version 330 core\nout vec4 c;\nvoid main() { c = broken; }\n")
    os.utime(frag, ns=(time.time_ns() + 2 * 10**9, time.time_ns() + 2 * 10**9))
    errors = lib.reload_changed()
    assert len(errors) == 1 and "f.frag:3:" in errors[0]
    assert lib.program("v.vert", "f.frag") is second  # the running program survives a typo
