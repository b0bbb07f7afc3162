"""The checksum of a store's static part: what is written once, with the
store, and never changes — the metadata of the group and of every array
(``.zgroup``, ``.zattrs``: the spec, units, long names, dims; ``.zarray``:
dtype, fill value, shape, chunks, compressor), their copies in the
consolidated ``.zmetadata`` (what xarray and zarr actually read), and the
stored bytes of the arrays written whole (a sweep's coordinates, a study's
design columns: every array that is not one of the chunked results).

One text file: a ``chunked <name> ...`` line (the arrays checksummed chunk
by chunk instead, :mod:`.checksums`; none in a store written whole), then
``meta <key> <sha256>`` (a metadata file), ``cons <key> <sha256>`` (its
consolidated copy, which zarr may write with more fields) and ``file
<path> <sha256>`` (a stored file of a static array) lines. It is
``.islider_checks/static`` for the store's own arrays, written before the
store is renamed into place, and ``.islider_checks/group-<name>`` for a
group added later (an optimisation's front), written after it. Metadata
are hashed as canonical JSON; an array's files as stored, so that a
flipped bit in a coordinate is found without decoding it through metadata
that may themselves be damaged."""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from typing import Any

from . import checksums

STATIC = "static"  # the store's own static part (chunk keys are digits and dots)
GROUP = "group-"  # + a group's name: a group written whole after the store
ZMETADATA = ".zmetadata"
_META = (".zgroup", ".zattrs", ".zarray")


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _canonical(doc: Any) -> bytes:
    return json.dumps(doc, sort_keys=True, separators=(",", ":")).encode()


def static_path(real: str, group: str | None = None) -> str:
    name = STATIC if group is None else GROUP + group
    return os.path.join(real, checksums.CHECKS_DIR, name)


def groups_with_checksums(real: str) -> list[str]:
    """The groups that have a checksum file."""
    try:
        names = os.listdir(os.path.join(real, checksums.CHECKS_DIR))
    except FileNotFoundError:
        return []
    return sorted(n[len(GROUP) :] for n in names if n.startswith(GROUP) and ".tmp-" not in n)


def group_dirs(real: str) -> list[str]:
    """The subgroups of the store's root (directories with a .zgroup)."""
    try:
        names = sorted(os.listdir(real))
    except FileNotFoundError:
        return []
    return [n for n in names if os.path.isfile(os.path.join(real, n, ".zgroup"))]


def _owner(key: str, groups: Collection[str]) -> str | None:
    """The group a consolidated key belongs to (None: the store's root)."""
    first = key.split("/", 1)[0]
    return first if "/" in key and first in groups else None


class _Scan:
    """What a group of the store (None: its root) holds now: its metadata
    documents as stored and their copies in the consolidated metadata
    ({key: parsed JSON, or an _Unreadable saying why not}; ``cons`` a str
    if the consolidated metadata cannot be read), and the digests of the
    stored files of its static arrays."""

    def __init__(self, real: str, group: str | None, chunked: Collection[str]) -> None:
        self.prefix = "" if group is None else group + "/"
        base = os.path.join(real, group) if group else real
        self.meta: dict[str, Any] = {}
        self.files: dict[str, str] = {}
        for name in (".zgroup", ".zattrs"):
            if os.path.exists(os.path.join(base, name)):
                self.meta[self.prefix + name] = _load(os.path.join(base, name))
        for child in sorted(os.listdir(base)):
            cdir = os.path.join(base, child)
            if not os.path.isfile(os.path.join(cdir, ".zarray")):
                continue  # a subgroup (its own checksum), the checksums' folder, ...
            for name in (".zarray", ".zattrs"):
                if os.path.exists(os.path.join(cdir, name)):
                    self.meta[f"{self.prefix}{child}/{name}"] = _load(os.path.join(cdir, name))
            if child in chunked:
                continue  # a chunked result: checksummed chunk by chunk
            for root, _, files in os.walk(cdir):
                for f in sorted(files):
                    if f in _META:
                        continue
                    full = os.path.join(root, f)
                    rel = os.path.relpath(full, real).replace(os.sep, "/")
                    with open(full, "rb") as fh:
                        self.files[rel] = _sha(fh.read())
        everything = consolidated(real)
        self.cons: dict[str, Any] | str
        if isinstance(everything, str):
            self.cons = everything
        else:
            groups = set(group_dirs(real)) | set(groups_with_checksums(real))
            groups |= {k.split("/")[0] for k in everything if k.count("/") == 1 and
                       k.endswith("/.zgroup")}  # fmt: skip
            self.cons = {k: v for k, v in everything.items() if _owner(k, groups) == group}

    def text(self, chunked: Collection[str]) -> str:
        arrays = {k.split("/")[-2] for k in self.meta if k.endswith("/.zarray")}
        lines = [" ".join(["chunked", *(n for n in chunked if n in arrays)])]  # their order
        lines += [f"meta {k} {_sha(_canonical(v))}" for k, v in sorted(self.meta.items())]
        if not isinstance(self.cons, str):
            lines += [f"cons {k} {_sha(_canonical(v))}" for k, v in sorted(self.cons.items())]
        lines += [f"file {k} {v}" for k, v in sorted(self.files.items())]
        return "\n".join(lines)


class _Unreadable(str):
    """A metadata document that is not JSON (why, as text)."""


def _load(path: str) -> Any:
    try:
        with open(path, "rb") as f:
            return json.loads(f.read())
    except (ValueError, UnicodeDecodeError) as exc:
        return _Unreadable(f"not JSON ({exc})")


def write_static(real: str, group: str | None = None, chunked: Collection[str] = ()) -> None:
    """Write the static checksum of the store at ``real`` (or of its
    ``group``) from what it holds now (atomically); ``chunked``: the
    arrays checksummed chunk by chunk instead."""
    os.makedirs(os.path.join(real, checksums.CHECKS_DIR), exist_ok=True)
    text = _Scan(real, group, chunked).text(chunked)
    checksums.write(static_path(real, group), text)


def consolidated(real: str) -> dict[str, Any] | str:
    """The consolidated metadata's documents, or a str saying why not."""
    path = os.path.join(real, ZMETADATA)
    if not os.path.exists(path):
        return "missing (the consolidated metadata xarray reads)"
    doc = _load(path)
    if isinstance(doc, _Unreadable):
        return str(doc)
    if not isinstance(doc, Mapping) or not isinstance(doc.get("metadata"), Mapping):
        return "not consolidated metadata (no 'metadata' table)"
    return dict(doc["metadata"])


@dataclass
class StaticCheck:
    """What :func:`check_static` found: the problems (one line each, naming
    the file; none if the static part is intact) and the arrays the
    checksum says are checksummed chunk by chunk."""

    problems: list[str]
    chunked: tuple[str, ...]
    #: the metadata keys whose file or consolidated copy is damaged
    bad_keys: set[str] = field(default_factory=set)


def _compare(
    shown: str, file: str, want: Mapping[str, str], have: Mapping[str, Any], out: list[str]
) -> set[str]:
    """Lines for the documents of ``have`` that differ from their digests
    in ``want`` (``file``: how a key is named: "{key}" for a file, else an
    entry of the consolidated metadata); the keys that differ."""
    bad = set()

    def where(key: str) -> str:
        return f"{shown}/{key}" if file == "" else f"{shown}/{file}: its entry {key}"

    for key, digest in want.items():
        doc = have.get(key)
        if doc is None:
            out.append(f"{where(key)}: missing")
        elif isinstance(doc, _Unreadable):
            out.append(f"{where(key)}: {doc}")
        elif _sha(_canonical(doc)) != digest:
            out.append(f"{where(key)}: differs from its checksum")
        else:
            continue
        bad.add(key)
    for key in sorted(set(have) - set(want)):
        out.append(f"{where(key)}: not in the checksums (added after the store was written)")
    return bad


def check_static(real: str, shown: str, group: str | None = None) -> StaticCheck | None:
    """Check the static part of the store (or of its ``group``) against
    its checksum; None if there is no checksum to check against."""
    path = static_path(real, group)
    want_text = checksums.read(path)
    if want_text is None:
        return None
    lines = want_text.splitlines()
    if not lines or not lines[0].startswith("chunked"):
        return StaticCheck([f"{path}: not a checksum file"], ())
    chunked = tuple(lines[0].split()[1:])
    want: dict[str, dict[str, str]] = {"meta": {}, "cons": {}, "file": {}}
    for line in lines[1:]:
        kind, _, rest = line.partition(" ")
        key, _, digest = rest.rpartition(" ")
        want.setdefault(kind, {})[key] = digest
    have = _Scan(real, group, chunked)
    out: list[str] = []
    bad = _compare(shown, "", want["meta"], have.meta, out)
    if isinstance(have.cons, str):
        out.append(f"{shown}/{ZMETADATA}: {have.cons}")
        bad.add(ZMETADATA)
    else:
        bad |= _compare(shown, ZMETADATA, want["cons"], have.cons, out)
    for file, digest in want["file"].items():
        got = have.files.get(file)
        if got is None:
            out.append(f"{shown}/{file}: missing")
        elif got != digest:
            out.append(f"{shown}/{file}: differs from its checksum")
    for file in sorted(set(have.files) - set(want["file"])):
        out.append(f"{shown}/{file}: not in the checksums (added after the store was written)")
    return StaticCheck(out, chunked, bad)


def template_differences(
    real: str, shown: str, template: str, chunked: Collection[str]
) -> list[str]:
    """How the static part of the store at ``real`` differs from that of
    ``template`` (a store the same run has just created, elsewhere): its
    metadata documents, their consolidated copies, and the values of its
    static arrays; one line each, naming the store's file."""
    import numpy as np
    import zarr

    mine, theirs = _Scan(real, None, chunked), _Scan(template, None, chunked)
    out = []
    for file, a, b in (("", mine.meta, theirs.meta), (ZMETADATA, mine.cons, theirs.cons)):
        if isinstance(a, str) or isinstance(b, str):
            out.append(f"{shown}/{ZMETADATA}: {a if isinstance(a, str) else b}")
            continue
        for key in sorted(set(a) | set(b)):
            where = f"{shown}/{key}" if file == "" else f"{shown}/{file}: its entry {key}"
            if key not in a:
                out.append(f"{where}: missing")
            elif key not in b:
                out.append(f"{where}: not in a store of this run")
            elif _canonical(a[key]) != _canonical(b[key]):
                out.append(f"{where}: differs from this run's")
    if out:
        return out  # the values are read through these metadata
    ours: Any = zarr.open_group(real, mode="r")
    new: Any = zarr.open_group(template, mode="r")
    for key in sorted(theirs.meta):
        name = key.split("/")[0]
        if not key.endswith("/.zarray") or name in chunked:
            continue
        try:
            same = np.asarray(ours[name][...]).tobytes() == np.asarray(new[name][...]).tobytes()
        except Exception as exc:  # a damaged file of a coordinate
            out.append(f"{shown}/{name}: unreadable ({type(exc).__name__}: {exc})")
            continue
        if not same:
            out.append(f"{shown}/{name}: its values differ from this run's")
    return out
