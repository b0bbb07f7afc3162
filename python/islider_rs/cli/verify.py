"""``islider verify STORE``: check every checksum of a store (its data,
coordinates, metadata and groups) and name every damaged chunk or file,
one line each; exit 0 if the store is intact, 1 if it is damaged."""

from __future__ import annotations

import sys


def add_parser(sub) -> None:
    """Register the subcommand on ``sub`` (argparse subparsers)."""
    p = sub.add_parser(
        "verify",
        allow_abbrev=False,
        help="check a store's checksums and name every damaged chunk",
        description="Read every chunk of a store written by islider sweep, tolerance, "
        "sensitivity or optimize and compare it with its checksum, and check the "
        "coordinates, the design columns and the metadata against theirs. Prints one line "
        "per damaged chunk or file and exits 1 if there is any, else a summary and 0. "
        "Chunks not yet committed (not run, or begun by a stopped run) are counted, not "
        "damage: a reader shows them as not run.",
    )
    p.add_argument("store", metavar="STORE", help="the store (a .zarr directory)")


def cmd_verify(args) -> int:
    from ..store.reader import verify_store

    found = verify_store(args.store)
    if found.ok:
        print(found.summary())
        return 0
    if found.unverifiable:
        print(f"{args.store}: {found.error()}", file=sys.stderr)
        return 1
    for line in found.problems:
        print(f"{found.path}: damaged: {line}")
    print(found.summary(), file=sys.stderr)
    return 1
