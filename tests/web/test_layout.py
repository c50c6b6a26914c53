"""The web package stays readable: every module under 400 lines, every function under 100 (the
aim is 60), one router per concern, all of them included by create_app."""

from __future__ import annotations

import ast
from pathlib import Path

import sketchify

WEB = Path(sketchify.__file__).parent / "web"


def test_modules_and_functions_stay_short():
    for f in sorted(WEB.glob("*.py")):
        text = f.read_text(encoding="utf-8")
        assert len(text.splitlines()) <= 400, f"{f.name}: {len(text.splitlines())} lines"
        for n in ast.walk(ast.parse(text)):
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef)):
                assert n.end_lineno - n.lineno < 100, f"{f.name}: {n.name} is {n.end_lineno - n.lineno + 1} lines"


def test_every_router_is_included_and_shares_one_state():
    from sketchify.web import _server, create_app
    from sketchify.web._state import AppState

    app = create_app()
    paths = {(r.path, m) for router in _server.ROUTERS for r in router.routes for m in r.methods}
    served = set(app.openapi()["paths"]) | {"/"}
    assert {p for p, _ in paths} <= served
    assert isinstance(app.state.web, AppState) and app.state.jobs is app.state.web.jobs
    app.state.web.close()
