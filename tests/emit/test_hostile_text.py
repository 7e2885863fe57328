"""Free text of a robot file never reaches generated source as code (security issue #14).

Every hostile string goes into every free-text field of each robot kind (serial TOML, URDF, Gough–
Stewart, planar parallel); the C is compiled (trigraphs on) and loaded, which runs any constructor,
the NumPy module is imported from its file, and a marker file that each payload would create stays
absent, while the kernels give the numbers of the same robot with a plain description.
"""
from __future__ import annotations

import ctypes
import importlib.util
import json
import re
import shutil
import subprocess
import tokenize
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import pytest
import jinja2

import kinegen
from kinegen.emit.render import environment
from kinegen.emit.safe_text import Safe, UnsafeTextError, c_comment, py_comment, py_docstring
from kinegen.errors import ModelError
from kinegen.kind import parse_robot
from kinegen.pipeline import generate

ROBOTS = Path(kinegen.__file__).parent / "robots"
CC = shutil.which("cc") or shutil.which("gcc")
MINI_URDF = """<robot name={name}>
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <origin xyz="0 0 0.3"/><limit lower="-2" upper="2"/></joint>
  <link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value="1.5"/>
    <inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
    <origin xyz="0.4 0 0"/><limit lower="-2" upper="2"/></joint>
  <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>
"""


def hostile_strings(marker: Path) -> list[str]:
    """Comment terminators, every kind of line break, NUL, encoding cookies, quotes, line splices,
    trigraphs, bidi overrides, template syntax and very long text, each carrying a payload."""
    m = str(marker)
    c_payload = (f'*/ extern void *fopen(const char *, const char *); __attribute__((constructor)) '
                 f'static void kg_payload(void) {{ fopen("{m}", "w"); }} /*')
    py = f"open({m!r}, 'w')"
    utf7 = ("\n" + py + "\n").encode("utf-7").decode("ascii")
    return [
        c_payload,
        "\n" + py, "\r" + py, "\r\n" + py, "\x0b" + py, "\x0c" + py, "\x00" + py,
        "\u2028" + py, "\u2029" + py, "\u0085" + py, "\x1b[2J" + py,
        "\n# " + py, "\n#!/bin/sh\n" + py,
        '"""\n' + py + '\n"""', "'''\n" + py,
        "\\\n" + c_payload, "\\", "??/\n" + c_payload, "??/", "??=define x",
        "x -*- coding: utf-7 -*- " + utf7, "vim: set fileencoding=utf-7 : " + utf7,
        "\u202e" + py + "\u202c", "\ud7ff\ufeff\ufffe",
        "{{ 7 * 7 }}{% for x in range(3) %}" + py,
        "/* nested */ */ " + c_payload,
        "é ü – Ω 🤖 " + c_payload,
        "x" * 5000 + "\n" + py + c_payload,
    ]


def toml_string(s: str) -> str:
    """A TOML basic string holding ``s`` exactly (control characters and quotes escaped)."""
    out = []
    for ch in s:
        if ch in '"\\' or ord(ch) < 0x20 or ord(ch) == 0x7f:
            out.append({'"': '\\"', "\\": "\\\\", "\n": "\\n", "\r": "\\r", "\t": "\\t"}.get(ch, f"\\u{ord(ch):04X}"))
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def with_description(name: str, description: str) -> str:
    text = (ROBOTS / f"{name}.toml").read_text(encoding="utf-8")
    new, n = re.subn(r'^description = ".*"$', lambda _: "description = " + toml_string(description), text, count=1,
                     flags=re.M)
    assert n == 1
    return new


def serial(description: str, tmp: Path):
    return parse_robot(with_description("planar2r", description), source="<hostile planar2r>")


def platform(description: str, tmp: Path):
    text = with_description("tssm_merlet", description)
    text = text.replace("\n[", f"\nnotes = {toml_string(description)}\n\n[", 1) if "\nnotes" not in text else text
    return parse_robot(text, source="<hostile tssm>")


def planar(description: str, tmp: Path):
    return parse_robot(with_description("planar3rrr", description), source="<hostile 3rrr>")


def urdf_wrapper(description: str, tmp: Path):
    (tmp / "arm.urdf").write_text(MINI_URDF.format(name='"arm"'), encoding="utf-8")
    text = f'kind = "urdf"\nname = "arm"\ndescription = {toml_string(description)}\nurdf = "arm.urdf"\n' \
           f'base = "base"\ntip = "l2"\n'
    (tmp / "arm.toml").write_text(text, encoding="utf-8")
    return kinegen.robot(tmp / "arm.toml")


def urdf_name(description: str, tmp: Path):
    """The URDF's own ``<robot name>``: it becomes the (sanitized) kernel prefix and the description."""
    path = tmp / "named.urdf"
    path.write_text(MINI_URDF.format(name=quoteattr(description)), encoding="utf-8")
    return kinegen.robot(path, base="base", tip="l2")


KINDS = {"serial": serial, "urdf": urdf_wrapper, "urdf-name": urdf_name, "gough-stewart": platform,
         "planar-parallel": planar}
PLAIN = "a plain description"


def inputs(robot, info, rng) -> list[np.ndarray]:
    """Random inputs of a kernel (default parameters for ``params``)."""
    arrays = []
    for name, shape in info.inputs:
        if name == "params":
            arrays.append(np.array(robot.default_params(), dtype=float))
        elif tuple(shape) == (4, 4):  # poses: a rigid transform near the home pose
            T = np.eye(4)
            T[:3, 3] = rng.uniform(-0.05, 0.05, 3) + [0, 0, 0.6 if robot.kind == "gough-stewart" else 0]
            arrays.append(T)
        else:
            arrays.append(rng.uniform(-0.5, 0.5, shape))
    return arrays


def run_c(so: Path, bundle, robot, rng_seed: int) -> list[np.ndarray]:
    lib = ctypes.CDLL(str(so))  # runs every constructor in the file
    results = []
    for info in bundle.kernels:
        args = inputs(robot, info, np.random.default_rng(rng_seed))
        outs = [np.zeros(shape) for _, shape in info.outputs]
        ptr = lambda a: a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        getattr(lib, info.cname)(*[ptr(a) for a in args], *[ptr(o) for o in outs])
        results.extend(outs)
    return results


def run_numpy(path: Path, bundle, robot, rng_seed: int) -> list[np.ndarray]:
    spec = importlib.util.spec_from_file_location(f"hostile_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # runs the module's top level
    results = []
    for info in bundle.kernels:
        out = getattr(module, info.name)(*inputs(robot, info, np.random.default_rng(rng_seed)))
        results.extend(out if isinstance(out, tuple) else [out])
    return results


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    """Bundles and NumPy results of each kind with a plain description: what the hostile ones must equal."""
    out = {}
    for kind, make in KINDS.items():
        tmp = tmp_path_factory.mktemp(f"plain-{kind}")
        robot = make(PLAIN, tmp)
        bundle = generate(robot)
        (tmp / "plain_numpy.py").write_text(bundle.numpy_source, encoding="utf-8")
        out[kind] = run_numpy(tmp / "plain_numpy.py", bundle, robot, 7)
    return out


def check_header(bundle) -> None:
    """The comment header is one comment: every line of it starts as the template writes it."""
    c_head = bundle.c_source.split("\n */\n", 1)[0].split("\n")
    assert c_head[0].startswith("/* ") and all(line.startswith(" * ") for line in c_head[1:])
    assert all("*/" not in line and "??" not in line and "\\" not in line for line in c_head)
    py = bundle.numpy_source.split("\n")
    first_code = next(i for i, line in enumerate(py) if not line.startswith("# "))
    assert py[first_code].startswith('"""NumPy kernels of ')
    for text in (bundle.c_source, bundle.numpy_source):
        assert not re.search("[\x00-\x08\x0b-\x1f\x7f\x85\u2028\u2029\u202a-\u202e]", text)


def compile_shared(c_file: Path) -> Path:
    so = c_file.with_suffix(".so")
    subprocess.run([CC, "-std=c99", "-trigraphs", "-O0", "-shared", "-fPIC", str(c_file), "-lm", "-o", str(so)],
                   check=True, capture_output=True)
    return so


@pytest.mark.skipif(CC is None, reason="no C compiler")
@pytest.mark.parametrize("kind", list(KINDS))
def test_hostile_free_text_runs_nothing_and_changes_no_number(kind, tmp_path, plain):
    marker = tmp_path / "PWNED"
    cases = []
    for i, text in enumerate(hostile_strings(marker)):
        folder = tmp_path / f"case{i}"
        folder.mkdir()
        try:
            robot = KINDS[kind](text, folder)
        except ModelError:
            # only URDF attribute values that XML cannot hold at all (NUL, C0 controls, U+FFFE) are refused
            assert kind == "urdf-name" and re.search("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe]", text), repr(text[:40])
            continue
        bundle = generate(robot)
        check_header(bundle)
        (folder / "k.c").write_text(bundle.c_source, encoding="utf-8")
        (folder / "k_numpy.py").write_text(bundle.numpy_source, encoding="utf-8")
        with open(folder / "k_numpy.py", "rb") as f:
            assert tokenize.detect_encoding(f.readline)[0] == "utf-8"
        cases.append((text, robot, bundle, folder))
    assert len(cases) >= 20
    with ThreadPoolExecutor(2) as pool:  # gcc in parallel: the files differ in their headers only
        libraries = list(pool.map(compile_shared, [folder / "k.c" for *_, folder in cases]))
    for (text, robot, bundle, folder), so in zip(cases, libraries):
        c_results = run_c(so, bundle, robot, 7)
        np_results = run_numpy(folder / "k_numpy.py", bundle, robot, 7)
        assert not marker.exists(), f"payload ran: {text[:60]!r}"
        for got_c, got_np, want in zip(c_results, np_results, plain[kind], strict=True):
            assert np.allclose(got_c, want, rtol=1e-12, atol=1e-12) and np.allclose(got_np, want, rtol=1e-12, atol=1e-12)


@pytest.mark.skipif(CC is None, reason="no C compiler")
@pytest.mark.parametrize("kind", ["serial", "urdf", "gough-stewart", "planar-parallel"])
def test_hostile_description_through_load_on_both_backends(kind, tmp_path, plain):
    """The cffi build (default backend) and the in-memory NumPy module, with every payload at once."""
    marker = tmp_path / "PWNED"
    text = "".join(s for s in hostile_strings(marker) if len(s) < 1000)
    robot = KINDS[kind](text, tmp_path)
    bundle = generate(robot)
    for backend in ("c", "numpy"):
        k = kinegen.load(robot, backend=backend)
        assert c_comment(robot.description)[:200] in k.bundle.c_source
        got = []
        for info in bundle.kernels:
            out = getattr(k, info.name)(*[a for (n, _), a in zip(info.inputs, inputs(robot, info, np.random.default_rng(7)))
                                          if n != "params"])
            got.extend(out if isinstance(out, tuple) else [out])
        for g, want in zip(got, plain[kind], strict=True):
            assert np.allclose(g, want, rtol=1e-12, atol=1e-12)
    assert not marker.exists()


def test_description_is_in_the_fingerprint():
    a, b = serial("one", Path(".")), serial("two", Path("."))
    assert a.fingerprint != b.fingerprint and a.model_fingerprint == b.model_fingerprint
    p, q = platform("one", Path(".")), platform("two", Path("."))
    assert p.fingerprint != q.fingerprint
    r, s = planar("one", Path(".")), planar("two", Path("."))
    assert r.fingerprint != s.fingerprint


def test_cached_bundle_follows_the_description(tmp_path, monkeypatch):
    monkeypatch.setenv("KINEGEN_CACHE", str(tmp_path))
    from kinegen.pipeline import cached_bundle
    first = cached_bundle(serial("first text", tmp_path))
    second = cached_bundle(serial("second text", tmp_path))
    assert "first text" in first.c_source and "second text" in second.c_source
    assert "first text" not in second.c_source
    assert len(list((tmp_path / "bundles").glob("*.json"))) == 2
    stored = json.loads(next((tmp_path / "bundles").glob("*.json")).read_text())
    assert stored["robot"] == "planar2r"


@pytest.mark.parametrize("text", ["*/", "a*/b", "/*", "**//", "*/*/", "?" * 7, "??/", "a\\", "\\\n", "x\u2028y",
                                  "\x00", "\r\n", "*" * 9 + "/" * 9])
def test_c_comment_cannot_close_splice_or_break(text):
    s = c_comment(text)
    assert isinstance(s, Safe) and "*/" not in s and "/*" not in s and "??" not in s and "\\" not in s
    assert s.isprintable() and "\n" not in s and "\r" not in s


@pytest.mark.parametrize("text", ['"""', "a\\", "\n", "coding: utf-7", "CODING=latin-1", "x\u2029y", "\x0c"])
def test_python_comment_and_docstring_are_inert(text):
    for s in (py_comment(text), py_docstring(text)):
        assert s.isprintable() and not re.search(r"coding[:=]", s, re.I)
    assert '"' not in py_docstring(text) and "\\" not in py_docstring(text)


def test_comments_keep_ordinary_text_readable():
    text = "PUMA 560, Armstrong–Khatib–Burdick (1986): a2 = 0.4318 m, 'quoted' & <angle> #1"
    assert c_comment(text) == text and py_comment(text) == text


def test_templates_refuse_raw_text():
    """A template printing a field that did not go through identifier(), code() or a comment filter fails."""
    env = environment()
    assert env.from_string("{{ x }}").render(x=Safe("ok")) == "ok"
    assert env.from_string("{{ x | c_comment }}").render(x="*/ evil") == "* / evil"
    for raw in ("plain", "*/", 1.5, True, ["a"], object()):
        with pytest.raises(UnsafeTextError):
            env.from_string("{{ x }}").render(x=raw)
    with pytest.raises(UnsafeTextError):  # concatenation makes a new, unchecked string
        env.from_string("{{ 'a' ~ x }}").render(x=Safe("b"))


def test_every_kinegen_template_compiles_under_the_check():
    env = environment()
    names = env.list_templates(extensions=["j2"])
    assert {"c/kernels.c.j2", "c/kernels.h.j2", "numpy/kernels.py.j2"} <= set(names)
    for name in names:
        assert isinstance(env.get_template(name), jinja2.Template)


@pytest.mark.parametrize("field, value", [("name", "x */ y"), ("name", "a\nb"), ("name", "x" * 300 + "-"),
                                          ("joints.0.name", "j */"), ("points.0.name", "p\n1"),
                                          ("parameters", "bad name")])
def test_names_must_be_identifiers(field, value):
    text = (ROBOTS / "planar2r.toml").read_text(encoding="utf-8")
    if field == "name":
        text = text.replace('name = "planar2r"', f"name = {toml_string(value)}")
    elif field == "joints.0.name":
        text = text.replace('[[joints]]\ntype = "R"', f'[[joints]]\nname = {toml_string(value)}\ntype = "R"', 1)
    elif field == "points.0.name":
        text = text.replace('name = "com1"', f"name = {toml_string(value)}")
    else:
        text = text.replace("l1 = 1.0", f"{toml_string(value)} = 1.0")
    with pytest.raises(ModelError):
        parse_robot(text)


def test_header_fields_are_in_the_fingerprint():
    text = (ROBOTS / "planar2r.toml").read_text(encoding="utf-8")
    metres, centimetres = parse_robot(text), parse_robot(text.replace('convention = "standard"', 'convention = "standard"\nlength_unit = "cm"'))
    assert metres.fingerprint != centimetres.fingerprint and metres.model_fingerprint == centimetres.model_fingerprint
    platform_text = (ROBOTS / "tssm_merlet.toml").read_text(encoding="utf-8")
    moved = re.sub(r"^nominal_kinematic = \[[^\]]*\]", "nominal_kinematic = [0, 0, 45, 0, 0, 0]", platform_text, flags=re.M)
    assert moved != platform_text and parse_robot(moved).fingerprint != parse_robot(platform_text).fingerprint


def test_summaries_and_listings_escape_terminal_controls(tmp_path, capsys):
    from kinegen import cli
    path = tmp_path / "arm.toml"
    path.write_text(with_description("planar2r", "\x1b]0;owned\x07\x1b[2J text"), encoding="utf-8")
    assert cli.main(["show", str(path)]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out and "<U+001B>]0;owned<U+0007><U+001B>[2J text" in out
