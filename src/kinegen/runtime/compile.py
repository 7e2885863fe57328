"""Compile emitted C with cffi (API mode) into a content-addressed cache and import it.

The cache entry of a source is ``<cache>/build/<robot>-<hash>/`` holding the extension module and
a manifest with its SHA-256. Builds happen in a private temporary folder that is renamed into place,
so two processes building the same kernels at once both end up with one complete entry; an entry
whose manifest or checksum does not match is rebuilt, never imported. Temporary folders of killed
builds are removed by a later build once they are an hour old. Long robot names are shortened (with
a hash) so that no file name passes the file system's limit.
"""
from __future__ import annotations

import ctypes.util
import hashlib
import json
import os
import platform
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from functools import lru_cache
from pathlib import Path

from ..errors import BuildError
from ..cache import cache_name, remove_stale
from ..progress import say
from ..timing import phase
from ..workers import usable_cores
from .entries import import_module, valid_module

BUILD_TEMPORARIES = (".*-*.*", ".trash-*")  # mkdtemp folders of builds and of replaced entries


@lru_cache(maxsize=1)
def _cpu_tag() -> str:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            flags = next((line for line in f if line.startswith("flags")), "")
    except OSError:
        flags = ""
    return hashlib.sha256((platform.machine() + flags).encode()).hexdigest()[:8]


@lru_cache(maxsize=1)
def use_libmvec() -> bool:
    """glibc's vector math library is there (x86_64 Linux): let GCC vectorize sin/cos in batch loops."""
    return sys.platform.startswith("linux") and platform.machine() in ("x86_64", "AMD64") \
        and ctypes.util.find_library("mvec") is not None


DEFAULT_OPT = "3"


def opt_level() -> str:
    """GCC's optimization level for the kernels: ``$KINEGEN_OPT`` (0-3, s), else 3. See the README's
    "Build time" section for what -O2 saves in compile time and costs per sample."""
    level = os.environ.get("KINEGEN_OPT", DEFAULT_OPT).strip()
    return level if level in ("0", "1", "2", "3", "s") else DEFAULT_OPT


def compile_flags() -> tuple[list[str], list[str], list[tuple[str, str]]]:
    """(compile args, libraries, macros). ``$KINEGEN_CFLAGS`` replaces the compile args.

    No flag reassociates arithmetic: ``-fno-math-errno`` only drops errno writes of libm calls, and
    ``-fno-builtin-sin/cos`` lets the libmvec SIMD declarations take effect (NaN in, NaN out holds).
    """
    env = os.environ.get("KINEGEN_CFLAGS")
    if env is not None:
        args = env.split()
    else:
        args = [f"-O{opt_level()}", "-march=native", "-fno-math-errno", "-std=c99", "-Werror=implicit-function-declaration"]
    libs, macros = ["m"], []
    if use_libmvec() and env is None:
        args += ["-fno-builtin-sin", "-fno-builtin-cos"]
        libs.append("mvec")
        macros.append(("KINEGEN_LIBMVEC", "1"))
    return args, libs, macros


# Extra compile args of one kernel's translation unit, by kernel name. The derivative kernels are long
# chains of sums of products (adjoint sweeps, L D L^T solves); -std=c99 turns GCC's contraction off, and
# -ffp-contract=fast fuses each a*b + c into one FMA (one rounding instead of two; nothing is
# reassociated, NaN in still gives NaN out). README, "Derivatives for optimal control", Speed.
# fk_derivatives (the tool pose's Hessian: hundreds of stores through one output pointer) gains
# nothing from -O3 (batch, ns per sample, -O3 against -O2, two runs each: PUMA 1046/1095 against
# 1023/1134, Panda 1519/1517 against 1550/1581) and GCC's alias analysis can take 15x longer there
# (the PUMA's unit: 6.0 s against 0.40 s); the last -O on the command line wins.
UNIT_FLAGS: dict[str, tuple[str, ...]] = {
    "rnea_derivatives": ("-ffp-contract=fast",),
    "forward_dynamics_derivatives": ("-ffp-contract=fast",),
    "fk_derivatives": ("-O2",),
}


def unit_flags(kernel: str) -> tuple[str, ...]:
    """The extra compile args of ``kernel``'s unit (:data:`UNIT_FLAGS`); none when ``$KINEGEN_CFLAGS``
    replaces the compile args."""
    return () if os.environ.get("KINEGEN_CFLAGS") is not None else UNIT_FLAGS.get(kernel, ())


def build_key(robot: str, c_source: str, cdef: str) -> str:
    import _cffi_backend  # the version of cffi that built the module (the package itself is slower to import)
    args, libs, macros = compile_flags()
    h = hashlib.sha256()
    for part in (c_source, cdef, repr((args, libs, macros, compiler()[0])), sys.version, _cffi_backend.__version__,
                 _cpu_tag()):
        h.update(part.encode())
        h.update(b"\0")
    return f"{cache_name(robot)}-{h.hexdigest()[:20]}"


def compiler() -> tuple[str, str]:
    """The C compiler command setuptools runs, and where that choice comes from."""
    env = os.environ.get("CC", "").strip()
    if env:
        return env, "$CC"
    return sysconfig.get_config_var("CC") or "cc", "Python's build configuration"


def _unwritable(folder: Path, exc: OSError) -> BuildError:
    """The error for a cache folder that cannot take a build."""
    return BuildError(f"cannot write the kernel cache {folder}: {exc.strerror or exc}; set KINEGEN_CACHE "
                      "to a writable folder, or use kinegen.load(..., backend='numpy')")


def _compile_failed(exc: object) -> BuildError:
    command, origin = compiler()
    found = shutil.which(command.split()[0]) if command.split() else None
    hint = (f"no C compiler: '{command}' (from {origin}) was not found; install gcc or set CC"
            if found is None else f"the compiler '{command}' (from {origin}) failed")
    return BuildError(f"building the C kernels failed: {hint}: {exc}. "
                      "Use kinegen.load(..., backend='numpy') to run without a compiler.")


OBJECT_TEMPORARIES = (".*.c", ".*.o")  # a killed compile of one translation unit


def compile_unit(unit: str, root: Path, extra: Sequence[str] = ()) -> Path:
    """One translation unit (a kernel's functions) compiled to ``<root>/objects/<hash>.o`` with the
    flags of :func:`compile_flags` and ``extra`` (:func:`unit_flags`), reused while unit, flags,
    compiler and CPU stay the same."""
    args, _, macros = compile_flags()
    args = [*args, *extra]
    command = shlex.split(compiler()[0]) or ["cc"]
    key = hashlib.sha256("\0".join([unit, repr((args, macros, command)), _cpu_tag()]).encode()).hexdigest()[:24]
    folder = root / "objects"
    path = folder / f"{key}.o"
    if path.is_file():
        return path
    try:
        folder.mkdir(parents=True, exist_ok=True)
        remove_stale(folder, OBJECT_TEMPORARIES)
        fd, source = tempfile.mkstemp(prefix=f".{key}.", suffix=".c", dir=folder)
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(unit)
    except OSError as exc:
        raise _unwritable(folder, exc) from None
    target = source[:-2] + ".o"
    try:
        _run([*command, *args, "-fPIC", *(f"-D{k}={v}" for k, v in macros), "-c", source, "-o", target])
        os.replace(target, path)
    finally:
        for leftover in (source, target):
            Path(leftover).unlink(missing_ok=True)
    return path


def _run(command: list[str]) -> None:
    """Run the compiler or linker; a BuildError with its message when it fails."""
    try:
        done = subprocess.run(command, capture_output=True, text=True)
    except OSError as exc:
        raise _compile_failed(exc) from None
    if done.returncode != 0:
        raise _compile_failed(done.stderr.strip()[-2000:] or f"exit status {done.returncode}")


GLUE_OPT = "-O1"  # the cffi wrappers only convert arguments: -O1 compiles them in half the time of -O2


def _compile(tmp: Path, module_name: str, c_source: str, cdef: str, objects: list[Path] = ()) -> Path:
    import cffi
    args, libs, macros = compile_flags()
    if objects:  # c_source is the glue: declarations and cffi's wrappers, the arithmetic is in the objects
        args = [GLUE_OPT if a.startswith("-O") else a for a in args]
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    ffi.set_source(module_name, c_source, extra_compile_args=args, libraries=libs, define_macros=macros,
                   extra_objects=[str(o) for o in objects])
    try:
        built = Path(ffi.compile(tmpdir=str(tmp), verbose=False))
    except Exception as exc:  # cffi wraps distutils/setuptools compile and link errors
        raise _compile_failed(exc) from None
    final = tmp / built.name
    if built != final:
        shutil.move(str(built), final)
    return _finish(tmp, final, module_name)


def _direct_build(tmp: Path, module_name: str, c_source: str, cdef: str, units: list[str], root: Path,
                  extras: list[tuple[str, ...]]) -> Path:
    """Linux: cffi writes the glue's C (declarations and its wrappers), gcc compiles it at -O1 while the
    units compile (:func:`compile_unit`), and links the module; setuptools is not involved."""
    import cffi
    args, libs, macros = compile_flags()
    ffi = cffi.FFI()
    ffi.cdef(cdef)
    ffi.set_source(module_name, c_source, compiler_verbose=False)  # (True prints the file name)
    glue = tmp / f"{module_name}.c"
    ffi.emit_c_code(str(glue))
    command = shlex.split(compiler()[0]) or ["cc"]
    glue_args = [GLUE_OPT if a.startswith("-O") else a for a in args]
    glue_object = tmp / f"{module_name}.o"
    with ThreadPoolExecutor(max_workers=usable_cores()) as pool:
        done = pool.submit(_run, [*command, *glue_args, "-fPIC", "-DNDEBUG", f"-I{sysconfig.get_paths()['include']}",
                                  *(f"-D{k}={v}" for k, v in macros), "-c", str(glue), "-o", str(glue_object)])
        objects = list(pool.map(lambda unit, extra: compile_unit(unit, root, extra), units, extras))
        done.result()
    final = tmp / (module_name + (sysconfig.get_config_var("EXT_SUFFIX") or ".so"))
    _run([*command, "-shared", "-o", str(final), str(glue_object), *map(str, objects), *(f"-l{lib}" for lib in libs)])
    return _finish(tmp, final, module_name)


def _finish(tmp: Path, final: Path, module_name: str) -> Path:
    """Write the manifest of the built module and keep only the two files."""
    manifest = {"file": final.name, "sha256": hashlib.sha256(final.read_bytes()).hexdigest(),
                "module": module_name}
    (tmp / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")
    for leftover in tmp.iterdir():  # keep the module and manifest only
        if leftover.name not in (final.name, "manifest.json"):
            shutil.rmtree(leftover, ignore_errors=True) if leftover.is_dir() else leftover.unlink()
    return final


def build(robot: str, c_source: str, cdef: str, root: Path, units: list[str] = (),
          kernels: Sequence[str] = ()) -> tuple[object, Path]:
    """Compile (or reuse) and import the cffi module of ``c_source``; returns (module, cache entry).

    With ``units`` (a bundle's ``c_units``), ``c_source`` is the glue that declares them: each unit is
    compiled on its own, in parallel (:func:`compile_unit`, cached per unit), and linked into the module.
    ``kernels`` names the kernels of the first units, in order, for their :func:`unit_flags`."""
    names = list(kernels)[:len(units)]
    extras = [unit_flags(k) for k in names] + [()] * (len(units) - len(names))
    key = build_key(robot, c_source + "".join(units) + (repr(extras) if any(extras) else ""), cdef)
    module_name = "_kinegen_" + key.replace("-", "_")
    entry = root / "build" / key
    module_file = valid_module(entry)
    if module_file is None:
        try:
            entry.parent.mkdir(parents=True, exist_ok=True)
            remove_stale(entry.parent, BUILD_TEMPORARIES)
            tmp = Path(tempfile.mkdtemp(prefix=f".{key}.", dir=entry.parent))
        except OSError as exc:
            raise _unwritable(entry.parent, exc) from None
        try:
            say(f"{robot}: compiling the C kernels with {compiler()[0]} (cffi)")  # stderr, kinegen.progress
            with phase("compile"):
                if units and sys.platform.startswith("linux"):
                    _direct_build(tmp, module_name, c_source, cdef, units, root, extras)
                else:
                    with ThreadPoolExecutor(max_workers=usable_cores()) as pool:
                        objects = list(pool.map(lambda unit, extra: compile_unit(unit, root, extra), units, extras))
                    _compile(tmp, module_name, c_source, cdef, objects)
            if entry.exists() and valid_module(entry) is None:  # corrupt: move it aside, then replace
                trash = Path(tempfile.mkdtemp(prefix=f".trash-{key}.", dir=entry.parent))
                try:
                    os.replace(entry, trash / "old")
                except OSError:
                    pass
                shutil.rmtree(trash, ignore_errors=True)
            try:
                os.rename(tmp, entry)
            except OSError:
                pass  # another process won the race; its entry is checked below
        except OSError as exc:  # the cache filled up (or went read-only) during the build
            raise _unwritable(entry.parent, exc) from None
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        module_file = valid_module(entry)
        if module_file is None:
            raise BuildError(f"cache entry {entry} is unusable after building; remove it and retry")
    try:
        module = import_module(module_name, module_file)
    except ImportError as exc:
        raise BuildError(f"cannot import the compiled kernels {module_file}: {exc}") from None
    return module, entry
