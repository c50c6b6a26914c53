"""``sketchify serve``: a local web page to sketch, trace and paint photos.

Needs the ``web`` extra (``pip install 'sketchify[web]'``: FastAPI, uvicorn). Everything the
page uses (script, style sheet) is served by this package; nothing is fetched from the
internet. :func:`main` is the command; :func:`create_app` the FastAPI app (for tests, or to
run under another ASGI server).

Example::

    sketchify serve                  # http://127.0.0.1:8000, this machine only
    python -c "import sys, sketchify.web as w; sys.exit(w.main(['--port', '8080']))"
"""

from __future__ import annotations

from sketchcore.lazy import lazy_exports

import argparse
import socket
import sys

__all__ = ["main", "create_app", "Limits", "KEY_PARAMS", "build_parser"]


# FastAPI is imported only when the app is built
__getattr__, __dir__ = lazy_exports(__name__, {name: "_server" for name in ("create_app", "Limits", "KEY_PARAMS")})


def _port(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 65535], got {text!r}") from None
    if not 0 <= v <= 65535:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, 65535], got {v}")
    return v


def _positive(lo: int, hi: int):
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be an integer in [{lo}, {hi}], got {text!r}") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"must be an integer in [{lo}, {hi}], got {v}")
        return v

    return parse


def build_parser(prog: str = "sketchify serve") -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog=prog,
        description="Start a local web page to sketch, trace (SVG) and paint photos. "
                    "It works offline; photos stay in this server's memory.",
        epilog="Only this machine can reach the default address. To let other machines on "
               "your network in, use --host 0.0.0.0 (there is no login: anyone who can reach "
               "the port can use it).")
    ap.add_argument("--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1)")
    ap.add_argument("--port", type=_port, default=8000, help="port (default: 8000; 0 = any free port)")
    ap.add_argument("--jobs", type=_positive(1, 16), default=1, metavar="N",
                    help="worker threads for long jobs (SVG, painting); default 1")
    ap.add_argument("--max-upload-mb", type=_positive(1, 1024), default=25, metavar="MB",
                    help="largest photo upload in MiB (default 25)")
    return ap


def main(argv=None) -> int:
    """Run the server until Ctrl-C. Returns the exit status (0 after a clean stop, 2 for a bad
    option, a missing extra or an address that cannot be used)."""
    ap = build_parser()
    try:
        args = ap.parse_args(argv)
    except SystemExit as e:  # --help (0) or a bad option (2)
        return int(e.code or 0)
    try:
        import uvicorn

        from ._server import Limits, create_app
    except ImportError as exc:
        print(f"sketchify serve: {exc}; install the web extra: pip install 'sketchify[web]'",
              file=sys.stderr)
        return 2
    try:
        info = socket.getaddrinfo(args.host, args.port, type=socket.SOCK_STREAM)[0]
        sock = socket.socket(info[0], socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(info[4])
        sock.listen(128)
    except OSError as exc:
        print(f"sketchify serve: cannot listen on {args.host}:{args.port}: {exc.strerror or exc}",
              file=sys.stderr)
        return 2
    host, port = sock.getsockname()[:2]
    shown = f"[{host}]" if ":" in host else host
    print(f"Sketchify is serving on http://{shown}:{port}/  (Ctrl-C to stop)")
    if host in ("127.0.0.1", "::1", "localhost"):
        print("Only this machine can open it. To let other machines on your network in, run "
              "`sketchify serve --host 0.0.0.0` (no login: anyone who reaches the port can use it).")
    else:
        print(f"Other machines reach it at http://<this machine's address>:{port}/ (no login).")
    sys.stdout.flush()
    limits = Limits(max_upload_bytes=args.max_upload_mb * 1024 * 1024)
    app = create_app(limits=limits, job_workers=args.jobs)
    config = uvicorn.Config(app, log_level="warning", access_log=False)
    server = uvicorn.Server(config)
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:
        pass
    finally:
        sock.close()
    return 0
