"""``islider explore``: serve the interactive design explorer on this
machine (localhost unless ``--address`` says otherwise) and open it in the
browser."""

from __future__ import annotations

import importlib.util

from .parser import CliError


def cmd_explore(args) -> int:
    missing = [m for m in ("panel", "pint") if importlib.util.find_spec(m) is None]
    if missing:
        raise CliError(f"explore needs {' and '.join(missing)}: pip install 'islider_rs[explore]'")
    if not 0 <= args.port <= 65535:
        raise CliError(f"argument --port: {args.port} must be from 0 to 65535")
    from ..explorer import free_port, serve
    from ..explorer.hosts import Allowed

    port = args.port or free_port(args.address)
    try:
        Allowed(args.address, port, args.allow_host, what="argument --allow-host")
    except ValueError as exc:
        raise CliError(str(exc)) from None
    print(f"islider explorer on http://{args.address}:{port}/ (Ctrl-C stops it)", flush=True)
    try:
        serve(
            port=port, address=args.address, show=not args.no_browser, allow_hosts=args.allow_host
        )
    except OSError as exc:
        raise CliError(f"cannot serve on {args.address}:{port}: {exc.strerror or exc}") from None
    return 0
