"""The warm index: from a robot file to its loaded kernels without reading the model again.

``kinegen.load("puma560")`` of a robot whose kernels were built before should cost milliseconds, as
loading a URDF in Pinocchio does. The cold path parses the file (SymPy), keys the bundle by the
model's fingerprint and the module by its sources. Once it has loaded a handle, it records here, under
a key of what was asked (the name or path as given, the working folder, backend, options, kinegen's
code and the compiler's settings), what the handle needs: the compiled module's cache entry, the
kernels' signatures, the default parameter values, the runtime class, and every file the parse read
with its SHA-256. A later load that finds the entry and the same bytes in every such file imports the
module directly; the model is parsed only if the handle's ``robot`` (or ``bundle``) is asked for.

Everything here is a cache: an entry that is missing, unreadable, from other code or other settings,
or whose files changed is ignored, and the load takes the cold path (and writes a new entry). The
module is checked against its manifest's SHA-256 before it is imported, as the cold path does.
"""
from __future__ import annotations

import hashlib
import importlib
import json
import os
import sys
from dataclasses import asdict
from pathlib import Path

from ..cache import _code, atomic_write, cache_name, cache_root
from ..emit.bundle import Bundle, _info
from .entries import import_module, valid_module
from .kernels import DeferredBundle, DeferredModel, KernelSet, backend_named, param_vector

FORMAT = 1  # of the entries; a change makes older ones unreadable, never misread

_MODULES: dict[str, object] = {}  # module file -> the module imported from it in this process


def _settings(backend: str) -> str:
    """What the compiled module depends on besides its sources (``compile.build_key``'s inputs that
    are not in the entry): the interpreter, cffi's backend, the compiler settings from the environment."""
    if backend != "c":
        return sys.version
    import _cffi_backend
    return repr((sys.version, _cffi_backend.__version__, list(backend_named("c").settings())))


def key(source, backend: str, numeric: bool, kernels) -> str:
    """The index key of a load request (``source``: the name or path as the user gave it)."""
    text = os.fspath(source)
    where = "" if os.path.isabs(text) else os.getcwd()  # a relative path means another file elsewhere
    chosen = None if kernels is None else list(kernels)
    request = json.dumps([FORMAT, type(text).__name__, repr(text), where, backend, bool(numeric), chosen,
                          _code(), _settings(backend)])
    return hashlib.sha256(request.encode()).hexdigest()[:32]


def _entry_path(name: str, k: str) -> Path:
    return cache_root() / "warm" / f"{cache_name(Path(name).name, 48)}-{k}.json"


def _unchanged(files: list) -> bool:
    for path, digest in files:
        try:
            if not digest or hashlib.sha256(Path(path).read_bytes()).hexdigest() != digest:
                return False
        except OSError:
            return False
    return True


def _import(entry: Path, name: str):
    """The cffi module of a build cache entry, checked against its manifest; None when it is not valid."""
    module_file = valid_module(entry)
    if module_file is None:
        return None
    if str(module_file) not in _MODULES:
        _MODULES[str(module_file)] = import_module(name, module_file)
    return _MODULES[str(module_file)]


def lookup(source, backend: str = "c", numeric: bool = False, kernels=None, params=None,
           read_model=None) -> KernelSet | None:
    """The handle of a load request whose entry is valid, else None (the caller takes the cold path).
    ``read_model()`` parses the robot when the handle's model is first asked for."""
    if backend not in ("c", "numpy"):
        return None
    k = key(source, backend, numeric, kernels)
    try:
        data = json.loads(_entry_path(os.fspath(source), k).read_text(encoding="utf-8"))
        if data.get("format") != FORMAT or data["key"] != k or not _unchanged(data["files"]):
            return None
        infos = [_info(i) for i in data["kernels"]]
        bundle_file = Path(data["bundle"])
        if backend == "c":
            module = _import(Path(data["entry"]), data["module"])
            if module is None:
                return None
            entry = Path(data["entry"])
        else:
            from .kernels import BACKENDS
            module, entry = BACKENDS["numpy"].load(_read_bundle(bundle_file))
        cls_module, _, cls_name = data["runtime"].partition(":")
        runtime = getattr(importlib.import_module(cls_module), cls_name)
    except (OSError, ValueError, KeyError, TypeError, AttributeError, ImportError):
        return None
    model = DeferredModel(read_model, data["name"], data["kind"], tuple(data["defaults"]))

    def read_bundle() -> Bundle:
        try:
            return _read_bundle(bundle_file)
        except (OSError, ValueError, KeyError, TypeError):  # evicted: derive it again from the model
            from ..cache import cached_bundle
            from ..kind import kind_of
            m = handle.robot
            return cached_bundle(m, data["numeric"], kind_of(m).generate, data["chosen"])

    bundle = DeferredBundle(read_bundle, data["robot"], data["numeric"], infos)
    handle = runtime(model, bundle, backend, module, params=params, entry=entry)
    return handle


def _read_bundle(path: Path) -> Bundle:
    return Bundle.from_dict(json.loads(path.read_text(encoding="utf-8")))


def record(source, backend: str, numeric: bool, kernels, handle: KernelSet, files: list, chosen) -> None:
    """Write the entry of a load the cold path just did (best effort: a cache that cannot be
    written, a model read from something that is not a file on disk, or a bundle kept in memory
    only leaves no entry). ``chosen``: the quantities the kind resolved ``kernels`` to (None: default)."""
    from ..cache import bundle_path
    model, entry = handle.robot, handle.cache_entry
    bundle_file = bundle_path(model, handle.numeric, chosen)
    if not files or any(not digest for _, digest in files) or not bundle_file.is_file():
        return
    cls = type(handle)
    data = {
        "format": FORMAT, "key": key(source, backend, numeric, kernels), "files": [list(f) for f in files],
        "name": model.name, "kind": model.kind, "defaults": [float(v) for v in param_vector(model, None)],  # not this handle's own params
        "robot": handle.bundle.robot, "numeric": handle.numeric, "chosen": chosen,
        "kernels": [asdict(i) for i in handle.bundle.kernels],
        "bundle": str(bundle_file), "runtime": f"{cls.__module__}:{cls.__qualname__}",
        "entry": "", "module": "",
    }
    if backend == "c":
        try:
            manifest = json.loads((Path(entry) / "manifest.json").read_text(encoding="utf-8"))
            data["entry"], data["module"] = str(entry), manifest["module"]
        except (OSError, ValueError, KeyError, TypeError):
            return
    try:
        atomic_write(_entry_path(os.fspath(source), data["key"]), json.dumps(data, sort_keys=True))
    except OSError:
        pass
