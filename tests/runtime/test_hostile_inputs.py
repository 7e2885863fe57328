"""Inputs and places that used to give wrong numbers or tracebacks (security issue #14): non-real
arrays, ``out=`` overlapping an input, unwritable caches, long robot names, stale temporaries,
file modes, and the no-compiler message."""
import dataclasses
import errno
import os
import stat
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import kinegen
from kinegen.runtime import compile as compile_mod, kernels as runtime_kernels
from kinegen.errors import BuildError, InputTypeError, KinegenError, ShapeError
from kinegen.cache import atomic_write, cache_name, write_bundle
from kinegen.pipeline import cached_bundle, generate

from helpers import TINY_ARM



def tiny_robot(tmp_path: Path, name: str, d: float = 0.2):
    """A two-joint robot that compiles in a few seconds (a new ``d`` gives new C source)."""
    path = tmp_path / f"{name}.toml"
    path.write_text(TINY_ARM.format(name=name, d=d))
    return kinegen.robot(path)


@pytest.fixture
def fresh_modules(monkeypatch):
    """No loaded module is reused from this process: ``build`` has to go to the cache folder."""
    monkeypatch.setattr(runtime_kernels, "_LOADED", {})


# 1. inputs that are not real numbers

NOT_REAL = [
    (np.zeros(6, complex), "complex128"),
    ([1j, 0, 0, 0, 0, 0], "complex128"),
    (np.zeros((3, 6), np.complex64), "complex64"),
    (np.array(["1"] * 6), "str"),
    ("abcdef", "str"),
    (np.zeros(6, "S3"), "bytes"),
    (np.zeros(6, "datetime64[s]"), r"datetime64\[s\]"),
    (np.zeros(6, "timedelta64[ms]"), r"timedelta64\[ms\]"),
    (np.zeros(6, object), "object"),
    ([0.1, 0.2, None, 0.4, 0.5, 0.6], "object"),
    (None, "object"),
    (np.zeros(6, bool), "bool"),
    (np.zeros(6, "V8"), "void"),
]


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("bad, got", NOT_REAL)
def test_non_real_inputs_are_refused_naming_the_argument(backend, bad, got):
    k = kinegen.load("puma560", backend=backend)
    with pytest.raises(InputTypeError, match=rf"^fk: q must be an array of real numbers, got {got}$") as info:
        k.fk(bad)
    assert isinstance(info.value, (KinegenError, TypeError, ValueError))
    q = np.zeros(6)
    with pytest.raises(InputTypeError, match=rf"^rnea: qdd must be an array of real numbers, got {got}$"):
        k.rnea(q, q, bad)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_complex_with_zero_imaginary_part_is_still_refused(backend):
    k = kinegen.load("puma560", backend=backend)
    q = np.linspace(0.1, 0.6, 6)
    k.fk(q)  # the fast path has seen real arrays; a complex one must not slip through it
    with pytest.raises(InputTypeError, match="complex128"):
        k.fk(q.astype(complex))
    with pytest.raises(InputTypeError, match="qd must be"):
        k.rnea(q, q + 0j, q)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_int_and_float_dtypes_are_real_numbers(backend):
    k = kinegen.load("puma560", backend=backend)
    q = np.array([1, -2, 0, 3, 1, -1])
    want = k.fk(q.astype(np.float64))
    for x in (q, q.astype(np.int32), q.astype(np.int8), list(q.tolist()), q.astype(np.float16)):
        assert np.array_equal(k.fk(x), want)
    assert np.array_equal(k.fk(np.array([0, 1, 2, 3, 4, 5], np.uint8)), k.fk(np.arange(6.0)))


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("scalar", [0.5, 3, np.float64(1.0), np.array(2.0)])
def test_a_scalar_is_described_as_a_scalar(backend, scalar):
    k = kinegen.load("puma560", backend=backend)
    with pytest.raises(ShapeError, match=r"^fk: q is a scalar; expected shape \(6,\) or \(n, 6\)$"):
        k.fk(scalar)
    with pytest.raises(ShapeError, match=r"^statics: w is a scalar; expected shape \(6, 6\) or \(n, 6, 6\)$"):
        k.statics(np.zeros(6), scalar)


def test_ragged_input_is_a_shape_error():
    k = kinegen.load("puma560")
    with pytest.raises(ShapeError, match="array of real numbers of shape"):
        k.fk([[0.0] * 6, [0.0] * 5])


# 2. out= sharing memory with an input (the C kernels take restrict pointers)

def sample_inputs(k, f, rng, n):
    """Random inputs of kernel ``f``: one sample (n None) or n; a pose for analytic_ik's T."""
    lead = () if n is None else (n,)
    return [k.fk(rng.uniform(-2, 2, lead + (6,))) if name == "T" else rng.uniform(-1, 1, lead + shape)
            for name, shape in f.data_inputs]


def overlapping_calls(fn, args, want):
    """Yield (label, result) of fn with input j placed in the same buffer as out, its start d
    elements after out's: the same start, a few apart either way, or overlapping by two."""
    size = want.size
    for j, a in enumerate(args):
        for d in sorted({0, 3, -3, size - 2, 2 - a.size} & set(range(1 - a.size, size))):
            buf = np.zeros(a.size + size + 16)
            o = 8 + max(0, -d)
            buf[o + d:o + d + a.size] = a.ravel()
            call = list(args)
            call[j] = buf[o + d:o + d + a.size].reshape(a.shape)
            out = buf[o:o + size].reshape(want.shape)
            assert np.shares_memory(call[j], out)
            yield f"input {j}, shift {d}", fn(*call, out=out)


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("n", [None, 3])
def test_out_overlapping_an_input_gives_the_result_without_overlap(backend, n, rng):
    k = kinegen.load("puma560", backend=backend)
    for name in k.quantities:
        fn = getattr(k, name)
        f = getattr(fn, "kernel", fn)
        args = sample_inputs(k, f, rng, n)
        want = fn(*[a.copy() for a in args])
        for label, got in overlapping_calls(fn, args, want):
            assert np.array_equal(got, want, equal_nan=True), f"{name}: {label}"


def test_fast_path_cache_never_pairs_an_out_with_an_overlapping_input(rng):
    """drive_torques writes tau_i before it reads qdd_(i+3): wrong with qdd three elements before out."""
    k = kinegen.load("puma560")
    f = k.drive_torques
    ref = lambda qd, qdd: f.kernel(qd, np.array(qdd, copy=True))  # general path: the cache untouched
    qd, qdd_apart = rng.uniform(-1, 1, (2, 6))
    buf = np.zeros(12)
    out, qdd_inside = buf[3:9], buf[0:6]

    def check(use_out: bool = True):
        buf[0:3] = rng.uniform(-1, 1, 3)
        want = ref(qd, qdd_inside)
        got = f(qd, qdd_inside, out=out) if use_out else f(qd, qdd_inside)
        assert np.array_equal(got, want)

    assert np.array_equal(f(qd, qdd_apart, out=out), ref(qd, qdd_apart))  # out cached with qdd_apart
    check()  # a new input meets the cached out
    check(use_out=False)  # no out: qdd_inside is cached now ...
    check()  # ... and meets the out cached before it
    assert np.array_equal(f(qd, qdd_apart, out=out), ref(qd, qdd_apart))
    other = np.zeros(6)
    assert np.array_equal(f(qd, qdd_apart, out=other), ref(qd, qdd_apart))
    check()  # input and out both new to the cache
    check()  # and again: nothing overlapping was cached


# 3. caches that cannot be written

@pytest.fixture(params=["under a file", "read-only folder"])
def unwritable_cache(request, tmp_path, monkeypatch):
    """KINEGEN_CACHE at a folder nobody can create files in (as root too: under a regular file)."""
    if request.param == "under a file":
        (tmp_path / "file").write_text("not a folder")
        cache = tmp_path / "file" / "sub"
    else:
        if os.geteuid() == 0:
            pytest.skip("root writes into 0o500 folders; the 'under a file' case covers root")
        cache = tmp_path / "ro"
        cache.mkdir()
        cache.chmod(0o500)
        request.addfinalizer(lambda: cache.chmod(0o700))
    monkeypatch.setenv("KINEGEN_CACHE", str(cache))
    return cache


def test_numpy_backend_works_without_a_writable_cache(unwritable_cache, tmp_path, fresh_modules):
    r = tiny_robot(tmp_path, "rocache")
    k = kinegen.load(r, backend="numpy")
    assert k.fk(np.array([0.3, 0.1])).shape == (4, 4)
    assert cached_bundle(r) is k.bundle  # kept in memory, not derived again
    assert not unwritable_cache.exists() or not any(unwritable_cache.rglob("*"))


def test_c_backend_names_the_cache_folder_and_the_variable(unwritable_cache, tmp_path, fresh_modules):
    r = tiny_robot(tmp_path, "rocachec")
    with pytest.raises(BuildError) as info:
        kinegen.load(r)
    text = str(info.value)
    assert str(unwritable_cache / "build") in text and "KINEGEN_CACHE" in text and "backend='numpy'" in text


def test_a_cache_that_fills_up_during_the_build_is_a_build_error(tmp_path, monkeypatch, fresh_modules):
    def full(*args):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(compile_mod, "_compile", full)
    bundle = generate(tiny_robot(tmp_path, "fullcache"))
    with pytest.raises(BuildError, match="No space left on device.*KINEGEN_CACHE"):
        compile_mod.build(bundle.robot, bundle.c_source, bundle.cdef, tmp_path / "cache")
    assert [p.name for p in (tmp_path / "cache" / "build").iterdir()] == []  # no temporary left


# 4. robot names too long for a file name

def test_long_robot_name_gets_a_short_hashed_cache_key(tmp_path, monkeypatch, fresh_modules):
    monkeypatch.setenv("KINEGEN_CACHE", str(tmp_path / "cache"))
    small = tiny_robot(tmp_path, "longname")
    names = ["a" * 300, "a" * 299 + "b"]  # the same first 51 characters: told apart by the hash
    robots = [dataclasses.replace(small, name=name) for name in names]
    q = np.array([0.3, 0.1])
    want = {backend: kinegen.load(small, backend=backend).fk(q) for backend in ("c", "numpy")}
    entries = []
    for r in robots:
        assert np.array_equal(kinegen.load(r, backend="numpy").fk(q), want["numpy"])
        k = kinegen.load(r)
        assert np.array_equal(k.fk(q), want["c"])
        entries.append(k.cache_entry)
    assert entries[0] != entries[1]
    files = [p.name for p in (tmp_path / "cache").rglob("*")]
    assert files and max(map(len, files)) < 160
    assert all(len(name) <= 64 for name in map(cache_name, names)) and cache_name("puma560") == "puma560"
    assert len({cache_name(name) for name in names}) == 2


# 6. temporaries of killed builds, file modes, the compiler in the message

def test_a_build_removes_temporaries_older_than_an_hour(tmp_path, monkeypatch, fresh_modules):
    cache = tmp_path / "cache"
    monkeypatch.setenv("KINEGEN_CACHE", str(cache))
    build_dir, bundles = cache / "build", cache / "bundles"
    old, new = [], []
    for folder, name, is_dir in ((build_dir, ".killed-0123456789abcdef0123.x1y2z{}", True),
                                 (build_dir, ".trash-killed-0123456789abcdef0123.q{}", True),
                                 (bundles, ".killed-abc.json.1a2b3c{}.tmp", False)):
        for group, age in ((old, 7200), (new, 60)):
            path = folder / name.format(age)
            path.parent.mkdir(parents=True, exist_ok=True)
            if is_dir:
                path.mkdir()
                (path / "half.o").write_bytes(b"\0")
            else:
                path.write_text("{")
            os.utime(path, (time.time() - age,) * 2)
            group.append(path)
    kept_entry = build_dir / "someone-0123456789abcdef0123"
    kept_entry.mkdir()
    os.utime(kept_entry, (time.time() - 7200,) * 2)
    kinegen.load(tiny_robot(tmp_path, "sweeper"))
    assert not any(p.exists() for p in old)
    assert all(p.exists() for p in new) and kept_entry.exists()


def test_a_bundle_write_removes_old_temporaries_too(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("KINEGEN_CACHE", str(cache))
    stale = cache / "bundles" / ".gone.json.0000.tmp"
    stale.parent.mkdir(parents=True)
    stale.write_text("{")
    os.utime(stale, (time.time() - 7200,) * 2)
    kinegen.load(tiny_robot(tmp_path, "sweeper2"), backend="numpy")
    assert not stale.exists() and len(list((cache / "bundles").glob("sweeper2-*.json"))) == 1


@pytest.mark.parametrize("umask", [0o022, 0o027])
def test_written_files_get_the_mode_of_new_files(tmp_path, umask):
    previous = os.umask(umask)
    try:
        atomic_write(tmp_path / "one.txt", "x")
        written = write_bundle(generate(kinegen.robot("planar2r")), tmp_path / "g")
        compare = tmp_path / "plain.txt"
        compare.write_text("x")
    finally:
        os.umask(previous)
    want = 0o666 & ~umask
    assert stat.S_IMODE(compare.stat().st_mode) == want
    for path in [tmp_path / "one.txt", *written]:
        assert stat.S_IMODE(path.stat().st_mode) == want, path
    assert not list(tmp_path.rglob("*.tmp"))


def test_atomic_write_writes_into_a_pipe_instead_of_replacing_it(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = {}

    def read():
        with open(fifo, encoding="utf-8") as f:
            got["text"] = f.read()
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    atomic_write(fifo, "through the pipe\n")
    reader.join(10)
    assert got.get("text") == "through the pipe\n" and stat.S_ISFIFO(os.stat(fifo).st_mode)
    with pytest.raises(IsADirectoryError):
        atomic_write(tmp_path, "a folder is no file")


def test_missing_compiler_is_named(tmp_path, monkeypatch, fresh_modules):
    monkeypatch.setenv("CC", "/nonexistent/cc")
    bundle = generate(tiny_robot(tmp_path, "nocc"))
    with pytest.raises(BuildError, match=r"'/nonexistent/cc' \(from \$CC\) was not found") as info:
        compile_mod.build(bundle.robot, bundle.c_source, bundle.cdef, tmp_path / "cache")
    assert "backend='numpy'" in str(info.value)


def test_compiler_from_pythons_configuration_is_named(tmp_path, monkeypatch, fresh_modules):
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))  # nothing to run: the configured cc is not found
    bundle = generate(tiny_robot(tmp_path, "nocc2"))
    compiler = compile_mod.compiler()[0]
    with pytest.raises(BuildError, match="from Python's build configuration") as info:
        compile_mod.build(bundle.robot, bundle.c_source, bundle.cdef, tmp_path / "cache")
    assert f"'{compiler}'" in str(info.value)
