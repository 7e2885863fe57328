"""kinegen's on-disk cache: where it is, names that fit a file system, atomic writes, stale
temporaries, and the bundle cache keyed by model fingerprint, options and kinegen's own code."""
from __future__ import annotations

import errno
import hashlib
import json
import os
import secrets
import shutil
import time
from pathlib import Path
from typing import Callable

from . import __version__
from .emit.bundle import Bundle, Piece


def cache_root() -> Path:
    """``$KINEGEN_CACHE``, else ``$XDG_CACHE_HOME/kinegen``, else ``~/.cache/kinegen``."""
    env = os.environ.get("KINEGEN_CACHE")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "kinegen"


def cache_name(name: str, limit: int = 64) -> str:
    """``name`` as the robot part of a cache file name: itself when at most ``limit`` bytes, else
    its start and a hash of it (file names stop at 255 bytes; the cffi module name follows it)."""
    raw = name.encode()
    if len(raw) <= limit:
        return name
    return raw[:limit - 13].decode(errors="ignore") + "_" + hashlib.sha256(raw).hexdigest()[:12]


WRITE_TEMPORARIES = (".*.tmp",)  # atomic_write's files (a killed write leaves one)
STALE_AFTER = 3600.0  # seconds: a temporary this old was left by a killed build or write


def remove_stale(folder: Path, patterns: tuple[str, ...], age: float = STALE_AFTER) -> None:
    """Delete the entries of ``folder`` matching a glob pattern, untouched for ``age`` seconds
    (best effort: a missing or read-only folder is left as it is)."""
    cutoff = time.time() - age
    try:
        entries = {p for pattern in patterns for p in folder.glob(pattern)}
    except OSError:
        return
    for p in entries:
        try:
            if p.lstat().st_mtime >= cutoff:
                continue
            if p.is_dir() and not p.is_symlink():
                shutil.rmtree(p)
            else:
                p.unlink()
        except OSError:
            pass


def code_hash() -> str:
    """Hash of kinegen's own sources and templates: a cached bundle is only valid for the same code.

    The same for a checkout (``src/kinegen`` and ``templates/``) and an installed package (the
    templates inside it), so ``tools/`` run on a checkout and the installed package share the cache."""
    from .emit.templates import template_dir
    h = hashlib.sha256(__version__.encode())
    package, templates = Path(__file__).resolve().parent, template_dir().resolve()
    files = [(p.relative_to(package).as_posix(), p) for p in package.rglob("*")
             if p.suffix in (".py", ".j2", ".toml") and templates not in p.parents]
    files += [("templates/" + p.relative_to(templates).as_posix(), p) for p in templates.rglob("*")
              if p.suffix in (".py", ".j2", ".toml")]
    for name, path in sorted(files):
        h.update(name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


_CODE_HASH: str | None = None
_UNSAVED: dict[Path, Bundle] = {}  # bundles the cache could not take, by the file they belong in


def cached_bundle(model, numeric: bool, generate: Callable[..., Bundle], kernels: list[str] | None = None) -> Bundle:
    """``generate(model, numeric)`` with an on-disk cache keyed by the model's fingerprint (which
    includes its description), the options, the quantities asked for (``kernels``: None for the
    default set, else ``generate(model, numeric, kernels)``) and kinegen's code.

    A cache that cannot be written (read-only, full, under a file) keeps the bundle in memory."""
    path = bundle_path(model, numeric, kernels)
    if path in _UNSAVED:
        return _UNSAVED[path]
    try:
        return Bundle.from_dict(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, ValueError, TypeError, KeyError):
        pass  # missing or corrupt: derive again
    bundle = generate(model, numeric) if kernels is None else generate(model, numeric, kernels)
    try:
        remove_stale(path.parent, WRITE_TEMPORARIES)
        atomic_write(path, json.dumps(bundle.to_dict(), sort_keys=True))
    except OSError:
        _UNSAVED[path] = bundle
    return bundle


def bundle_path(model, numeric: bool, kernels: list[str] | None = None) -> Path:
    """Where ``cached_bundle`` keeps the bundle of a model, options and selection of quantities."""
    chosen = "" if kernels is None else "|" + ",".join(kernels)
    key = hashlib.sha256(f"{model.fingerprint}|{numeric}{chosen}|{_code()}".encode()).hexdigest()[:24]
    return cache_root() / "bundles" / f"{cache_name(model.name)}-{key}.json"


def _code() -> str:
    global _CODE_HASH
    if _CODE_HASH is None:
        _CODE_HASH = code_hash()
    return _CODE_HASH


_PIECES: dict[Path, dict] = {}  # pieces the cache could not take


def piece_path(model_key: str, name: str, quantity: str, numeric: bool) -> Path:
    """Where one kernel's rendered piece is cached: keyed by what its arithmetic depends on
    (``model_key``, from the kind), the function prefix, the quantity, the options and kinegen's code."""
    key = hashlib.sha256(f"{model_key}|{name}|{quantity}|{numeric}|{_code()}".encode()).hexdigest()[:24]
    return cache_root() / "kernels" / f"{cache_name(name)}-{cache_name(quantity, 48)}-{key}.json"


def load_piece(path: Path) -> Piece | str | None:
    """A cached piece, the reason text of a quantity that is singular for this model, or None."""
    data = _PIECES.get(path)
    try:
        data = data if data is not None else json.loads(path.read_text(encoding="utf-8"))
        return data["singular"] if "singular" in data else Piece.from_dict(data["piece"])
    except (OSError, ValueError, TypeError, KeyError):
        return None  # missing or corrupt: derive again


def save_piece(path: Path, result: Piece | str) -> None:
    """Cache a piece (or the reason a quantity is singular) atomically; kept in memory if the cache
    cannot be written."""
    data = {"singular": result} if isinstance(result, str) else {"piece": result.to_dict()}
    try:
        remove_stale(path.parent, WRITE_TEMPORARIES)
        atomic_write(path, json.dumps(data, sort_keys=True))
    except OSError:
        _PIECES[path] = data


def atomic_write(path: str | os.PathLike, text: str) -> None:
    """Write to a temporary file beside ``path`` and rename: readers never see half a file.

    The file gets the mode of any new file (0o666 less the umask). A device or pipe
    (``/dev/stdout``, ``/dev/null``) is written to, never replaced; a folder is refused."""
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(errno.EISDIR, "is a folder, expected a file name", str(path))
    if path.exists() and not path.is_file():
        with open(path, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except FileExistsError as exc:  # a file where a folder of the path should be
        raise NotADirectoryError(errno.ENOTDIR, "is a file, expected a folder", exc.filename) from None
    try:
        tmp, fd = _new_temporary(path)
    except OSError as exc:  # name the folder, not the random temporary
        raise OSError(exc.errno, f"cannot create files here: {exc.strerror}", str(path.parent)) from None
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _new_temporary(path: Path) -> tuple[Path, int]:
    """A new ``.<name>.<random>.tmp`` beside ``path``, opened for writing; created by the OS with
    mode 0o666 less the umask (mkstemp's would be 0o600)."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_BINARY", 0)
    for _ in range(100):
        tmp = path.parent / f".{path.name[:64]}.{secrets.token_hex(4)}.tmp"
        try:
            return tmp, os.open(tmp, flags, 0o666)
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary file name", str(path.parent))


def write_bundle(bundle: Bundle, out_dir: str | os.PathLike) -> list[Path]:
    """Write the bundle's sources into ``out_dir`` (each file atomically)."""
    out = Path(out_dir)
    written = []
    for name, text in sorted(bundle.files.items()):
        atomic_write(out / name, text)
        written.append(out / name)
    return written
