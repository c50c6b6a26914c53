"""``sketchify compare``: run any set of methods on any set of photos and write one report.

A *method* maps a float32 RGB photo in [0, 1] to a :class:`Output`: the rendered drawing (gray,
paper = 1) that a person looks at, optionally a soft edge map (for the boundary benchmark) and,
for vector methods, the SVG with its stroke / segment counts. The registry :data:`METHODS`
holds every style of this toolkit, its vector output re-rendered, and outside baselines
(``cv2.pencilSketch``, ``cv2.stylization``, and the tracers potrace, autotrace centerline and
vtracer run on the same line map as Sketchify's vectorizer). An outside tool that is missing is
skipped with a line in the report.

The report (``report.md``, ``report.html``, ``results.json``, ``sheets/*.jpg``, ``pr.png``):

* always: a labelled contact sheet per photo, time per method, stroke/segment/byte counts of
  vector methods;
* with BSDS-style ground truth (``--bsds ROOT --split val`` or ``--gt DIR`` of ``.mat`` files):
  ODS/OIS/AP per edge method (pyEdgeEval) and a precision-recall plot with iso-F curves at the
  published test-split ODS of Canny, Structured Edges, HED and humans;
* with photo -> sketch pairs (``--pairs DIR`` with ``photos/`` + ``sketches/``, or ``--cufs ROOT``
  for the held-out CUFS pairs): SSIM and edge F per method.
"""

from __future__ import annotations

import dataclasses
import html
import json
import shutil
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

__all__ = ["Output", "Method", "METHODS", "method_status", "compare", "PUBLISHED_ODS"]

#: published BSDS500 *test* ODS (the data README): reference iso-F curves on the PR plot
PUBLISHED_ODS = {"Canny": 0.611, "Structured Edges": 0.743, "HED": 0.788, "human": 0.80}


@dataclass
class Output:
    """What a method gives for one photo."""

    rendered: np.ndarray  # (H, W) gray, paper = 1
    edges: np.ndarray | None = None  # (H, W) soft boundary strength in [0, 1], or None
    svg: str | None = None
    paths: int | None = None
    segments: int | None = None


@dataclass(frozen=True)
class Method:
    """A registry entry: ``run(photo) -> Output``; ``needs()`` says why it cannot run (or None)."""

    name: str
    kind: str  # "raster", "vector" or "outside"
    description: str
    run: Callable[[np.ndarray], Output] = dataclasses.field(repr=False)
    needs: Callable[[], str | None] = dataclasses.field(default=lambda: None, repr=False)


def _gray(img):
    from sketchcore.checks import as_gray

    return as_gray(img).astype(np.float32)


def _style(name, edge_method=None):
    def run(photo):
        import sketchify

        from ._methods import edge_method as get

        res = sketchify.sketch(photo, style=name)
        edges = get(edge_method)(photo) if edge_method else res.ink
        return Output(res.rendered, edges)
    return run


def _edge_only(name):
    def run(photo):
        from ._methods import edge_method

        e = edge_method(name)(photo)
        return Output((1.0 - e).astype(np.float32), e)
    return run


def _needs_model():
    try:
        import torch  # noqa: F401

        from gan import DEFAULT_MODEL
    except ImportError:
        return "torch is not installed (pip install 'sketchify[torch]')"
    return None if DEFAULT_MODEL.exists() else f"the shipped model {DEFAULT_MODEL} is missing"


def _learned_tone(photo):
    from .cufs import _learned_tone as tone

    r = np.clip(tone(photo), 0, 1).astype(np.float32)
    return Output(r, None)


def _cv2_pencil(photo):
    import cv2

    bgr = (photo[..., ::-1] * 255 + 0.5).astype(np.uint8)
    gray, _ = cv2.pencilSketch(bgr, sigma_s=60, sigma_r=0.07, shade_factor=0.05)
    r = gray.astype(np.float32) / 255.0
    return Output(r, 1.0 - r)


def _cv2_stylization(photo):
    import cv2

    bgr = (photo[..., ::-1] * 255 + 0.5).astype(np.uint8)
    out = cv2.stylization(bgr, sigma_s=60, sigma_r=0.45)
    r = _gray(out[..., ::-1].astype(np.float32) / 255.0)
    return Output(r, None)


def _line_map(photo):
    """The line map every tracer gets: the ``ink`` style, binarized as Sketchify's tracer does."""
    import sketchify
    import vectorize

    return vectorize.binarize(sketchify.sketch(photo, style="ink").ink)


def _vector(style):
    def run(photo):
        import sketchify
        import vectorize

        from ._tracers import count_paths_segments, render_svg

        strokes, ink = sketchify.vectorize(photo, style=style)
        svg, _ = vectorize.to_svg(strokes, ink.shape[1], ink.shape[0])
        ren = render_svg(svg, ink.shape[1], ink.shape[0])
        p, s = count_paths_segments(svg)
        r = np.where(ren, 0.0, 1.0).astype(np.float32)
        return Output(r, 1.0 - r, svg, p, s)
    return run


def _tracer(name):
    def run(photo):
        from ._tracers import TRACERS, count_paths_segments, render_svg

        mask = _line_map(photo)
        with tempfile.TemporaryDirectory() as tmp:
            svg = TRACERS[name](mask, tmp)
        ren = render_svg(svg, mask.shape[1], mask.shape[0])
        p, s = count_paths_segments(svg)
        r = np.where(ren, 0.0, 1.0).astype(np.float32)
        return Output(r, 1.0 - r, svg, p, s)

    def needs():
        from ._tracers import tracer_status

        return tracer_status().get(name)
    return run, needs


def _cairo_needed():
    try:
        import cairosvg  # noqa: F401
    except ImportError:
        return "cairosvg is not installed (pip install 'sketchify[render]'); it re-renders SVG"
    return None


def _registry() -> dict[str, Method]:
    m = [
        Method("photo (gray)", "raster", "the plain grayscale photo (a strong SSIM baseline)",
               lambda p: Output(_gray(p), None)),
        Method("xdog", "raster", "XDoG (Winnemöller et al. 2012), soft threshold", _style("xdog", "xdog")),
        Method("fdog", "raster", "flow-based DoG edge strength (Kang et al. 2007)", _edge_only("fdog")),
        Method("canny", "raster", "Canny edge strength, automatic thresholds", _edge_only("canny")),
        Method("sobel", "raster", "Sobel gradient magnitude", _edge_only("sobel")),
        Method("ink", "raster", "the ink style (FDoG line drawing)", _style("ink", "fdog")),
        Method("pencil", "raster", "the pencil style (Lu et al. 2012)", _style("pencil")),
        Method("learned", "raster", "the Stage B translator's outline, thinned (shipped model)",
               _style("learned", "learned"), _needs_model),
        Method("learned (tone)", "raster", "the Stage B translator's tone head (pencil shading)",
               _learned_tone, _needs_model),
        Method("ink (vector)", "vector", "ink style -> Sketchify strokes -> SVG, re-rendered",
               _vector("ink"), _cairo_needed),
        Method("cv2.pencilSketch", "outside", "OpenCV's pencil sketch (gray output)", _cv2_pencil),
        Method("cv2.stylization", "outside", "OpenCV's edge-preserving stylization (gray)", _cv2_stylization),
    ]
    for name in ("potrace", "autotrace-centerline", "vtracer"):
        run, needs = _tracer(name)
        m.append(Method(name, "outside", f"{name} on the ink style's line map, re-rendered", run,
                        lambda needs=needs: needs() or _cairo_needed()))
    return {x.name: x for x in m}


METHODS: dict[str, Method] = _registry()
DEFAULT_METHODS = ("photo (gray)", "xdog", "canny", "ink", "pencil", "learned", "ink (vector)",
                   "cv2.pencilSketch", "autotrace-centerline")


def method_status(names) -> dict[str, str | None]:
    """name -> None if the method can run here, else why not."""
    out = {}
    for n in names:
        if n not in METHODS:
            raise ValueError(f"unknown method {n!r}; choose from {', '.join(METHODS)}")
        try:
            out[n] = METHODS[n].needs()
        except Exception as e:  # noqa: BLE001 - a probe must never crash the report
            out[n] = f"cannot check: {e}"
    return out


def _sheet(photo, outs: dict, path: Path, height: int = 200):
    from sketchcore.io import save_image
    from sketchify.demo import contact_sheet, stack_rows

    tiles = [photo] + [o.rendered for o in outs.values()]
    labels = ["photo"] + list(outs)
    per_row = 5
    rows = [contact_sheet(tiles[i : i + per_row], labels[i : i + per_row], height=height)
            for i in range(0, len(tiles), per_row)]
    save_image(path, stack_rows(rows), quality=85)


def _cufs_pairs(cufs):
    """stem -> (photo, sketch gray) of the held-out CUFS pairs."""
    from .cufs import load_pairs

    return {name.split("/")[-1]: (photo, sk) for name, photo, sk in load_pairs(cufs, "val")}


def compare(photos, methods=DEFAULT_METHODS, out_dir="compare-report", *, bsds=None, split="val",
            gt_dir=None, pairs_dir=None, cufs=None, subset=None, thresholds=15, nproc=1,
            max_side=None, progress=True) -> dict:
    """Run ``methods`` on ``photos`` (paths) and write the report into ``out_dir``.

    Ground truth (optional, at most one kind): ``bsds`` root + ``split`` (the photos default to
    that split's images), ``gt_dir`` of BSDS ``.mat`` files named like the photos, ``pairs_dir``
    (``photos/`` + ``sketches/``; the photos default to its photos), or ``cufs`` root (the
    held-out pairs). Returns the results dict also written to ``results.json``.
    """
    from tqdm import tqdm

    from sketchcore.io import load_image, save_image

    out = Path(out_dir)
    (out / "sheets").mkdir(parents=True, exist_ok=True)
    status = method_status(methods)
    run_methods = [m for m in methods if status[m] is None]
    skipped = {m: why for m, why in status.items() if why is not None}
    photos = [Path(p) for p in photos]
    sketches: dict = {}
    if pairs_dir:
        pd = Path(pairs_dir)
        if not photos:
            photos = sorted(q for q in (pd / "photos").iterdir() if q.is_file())
        for q in (pd / "sketches").iterdir():
            sketches[q.stem] = q
    cufs_pairs = _cufs_pairs(cufs) if cufs else {}
    if bsds and not photos:
        from .bsds import list_bsds_images

        photos = list_bsds_images(bsds, split)
    if subset:
        photos = photos[:subset]
    items = [(p.stem, p) for p in photos] + [(k, None) for k in cufs_pairs]
    results: dict = {"methods": {m: {"kind": METHODS[m].kind, "description": METHODS[m].description}
                                 for m in run_methods},
                     "skipped": skipped, "failures": [], "photos": {}}
    times = {m: [] for m in run_methods}
    vec = {m: {"paths": [], "segments": [], "svg_bytes": []} for m in run_methods}
    sim = {m: {"ssim": [], "edge_f": []} for m in run_methods}
    edge_dir = Path(tempfile.mkdtemp(prefix="sketchify-compare-"))
    try:
        for stem, path in tqdm(items, desc="compare", unit="photo", disable=not progress):
            try:
                photo = load_image(path, max_side=max_side) if path is not None else cufs_pairs[stem][0]
            except Exception as e:  # noqa: BLE001 - report and go on with the rest
                results["failures"].append({"photo": str(path), "method": None, "error": str(e)})
                continue
            sk = None
            if stem in sketches:
                sk = load_image(sketches[stem], mode="gray")
            elif stem in cufs_pairs:
                sk = cufs_pairs[stem][1]
            outs = {}
            for m in run_methods:
                t0 = time.perf_counter()
                try:
                    o = METHODS[m].run(photo)
                except Exception as e:  # noqa: BLE001
                    results["failures"].append({"photo": str(path or stem), "method": m,
                                                "error": f"{type(e).__name__}: {e}",
                                                "trace": traceback.format_exc(limit=2)})
                    continue
                times[m].append(time.perf_counter() - t0)
                outs[m] = o
                if o.svg is not None:
                    vec[m]["paths"].append(o.paths)
                    vec[m]["segments"].append(o.segments)
                    vec[m]["svg_bytes"].append(len(o.svg.encode()))
                if o.edges is not None and (bsds or gt_dir):
                    d = edge_dir / m.replace(" ", "_").replace("(", "").replace(")", "")
                    d.mkdir(exist_ok=True)
                    save_image(d / f"{stem}.png", np.clip(o.edges, 0, 1))
                if sk is not None and sk.shape == o.rendered.shape:
                    from .cufs import edge_f, ssim

                    sim[m]["ssim"].append(ssim(o.rendered, sk))
                    sim[m]["edge_f"].append(edge_f(o.rendered, sk))
            _sheet(photo, outs, out / "sheets" / f"{stem}.jpg")
            results["photos"][stem] = {"sheet": f"sheets/{stem}.jpg", "methods": list(outs)}
        table = {}
        for m in run_methods:
            row = {"seconds_per_photo": float(np.median(times[m])) if times[m] else None, "n": len(times[m])}
            if vec[m]["segments"]:
                row.update({k: float(np.mean(v)) for k, v in vec[m].items()})
            if sim[m]["ssim"]:
                row.update(ssim=float(np.mean(sim[m]["ssim"])), edge_f=float(np.mean(sim[m]["edge_f"])),
                           n_pairs=len(sim[m]["ssim"]))
            table[m] = row
        if bsds or gt_dir:
            _score_boundaries(table, edge_dir, bsds, split, gt_dir, thresholds, nproc, out, results)
        results["table"] = table
        results["protocol"] = {"thresholds": thresholds, "subset": subset, "split": split,
                               "bsds": str(bsds) if bsds else None, "gt_dir": str(gt_dir) if gt_dir else None,
                               "pairs": str(pairs_dir or cufs) if (pairs_dir or cufs) else None,
                               "n_photos": len(results["photos"])}
    finally:
        shutil.rmtree(edge_dir, ignore_errors=True)
    _write_report(results, out)
    return results


def _score_boundaries(table, edge_dir, bsds, split, gt_dir, thresholds, nproc, out, results):
    from .bsds import score_bsds

    root = Path(bsds) if bsds else None
    tmp_root = None
    if gt_dir:  # wrap a plain folder of .mat files as a BSDS root
        tmp_root = Path(tempfile.mkdtemp(prefix="sketchify-gt-"))
        (tmp_root / "groundTruth").mkdir()
        (tmp_root / "groundTruth" / split).symlink_to(Path(gt_dir).resolve(), target_is_directory=True)
        root = tmp_root
    curves = {}
    try:
        for m, row in table.items():
            d = edge_dir / m.replace(" ", "_").replace("(", "").replace(")", "")
            if not d.is_dir():
                continue
            gt = root / "groundTruth" / split
            stems = [p.stem for p in d.glob("*.png") if (gt / f"{p.stem}.mat").exists()]
            if not stems:
                continue
            r = score_bsds(d, root, split, names=sorted(stems), thresholds=thresholds, nproc=nproc,
                           save_dir=d / "eval")
            curves[m] = _read_curve(d / "eval")
            row.update(ODS=r["ODS_f1"], OIS=r["OIS_f1"], AP=r["AP"], n_gt=len(stems))
    finally:
        if tmp_root:
            shutil.rmtree(tmp_root, ignore_errors=True)
    if curves:
        _pr_plot(curves, table, out / "pr.png")
        results["pr_plot"] = "pr.png"


def _read_curve(d: Path):
    f = d / "eval_bdry_thr.txt"
    if not f.exists():
        return None
    a = np.loadtxt(f)
    return a[:, 1:3].tolist() if a.ndim == 2 and a.shape[1] >= 3 else None  # (recall, precision)


def _pr_plot(curves, table, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 5), dpi=100)
    r = np.linspace(0.01, 1, 200)
    for name, f in PUBLISHED_ODS.items():
        p = f * r / np.maximum(2 * r - f, 1e-9)
        ok = (p > 0) & (p <= 1)
        ax.plot(r[ok], p[ok], ":", color="gray", lw=0.8)
        k = np.argmin(np.abs(r - p) + ~ok * 9)
        ax.annotate(f"{name} {f:.3f}", (r[k], p[k]), fontsize=7, color="gray")
    for m, c in curves.items():
        if not c:
            continue
        c = np.asarray(c)
        ax.plot(c[:, 0], c[:, 1], lw=1.5, label=f"{m} (ODS {table[m].get('ODS', float('nan')):.3f})")
    ax.set(xlim=(0, 1), ylim=(0, 1), xlabel="recall", ylabel="precision",
           title="BSDS500 boundaries (iso-F: published test ODS)")
    ax.legend(fontsize=7, loc="lower left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _fmt(v, nd=3):
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{nd}f}"
    return str(v)


def _rows(results):
    t = results.get("table", {})
    cols = [("seconds_per_photo", "s/photo", 3)]
    for key, label, nd in (("ODS", "ODS", 3), ("OIS", "OIS", 3), ("AP", "AP", 3), ("ssim", "SSIM", 3),
                           ("edge_f", "edge F", 3), ("paths", "paths", 0), ("segments", "segments", 0),
                           ("svg_bytes", "SVG bytes", 0)):
        if any(key in r for r in t.values()):
            cols.append((key, label, nd))
    head = ["method", "kind"] + [c[1] for c in cols]
    body = [[m, results["methods"][m]["kind"]] + [_fmt(r.get(k), nd) for k, _, nd in cols] for m, r in t.items()]
    return head, body


def _write_report(results, out: Path):
    from sketchcore.io import atomic_write_bytes

    proto = results.get("protocol", {})
    head, body = _rows(results)
    md = ["# Sketchify comparison report", ""]
    desc = f"{proto.get('n_photos', 0)} photos"
    if proto.get("bsds") or proto.get("gt_dir"):
        desc += (f"; boundaries scored with pyEdgeEval on `{proto.get('split')}` at {proto.get('thresholds')} "
                 "thresholds" + (" (full protocol: 99 thresholds on all 100 val images)"
                                 if proto.get("thresholds") == 99 else " (a subset protocol, not the full one)"))
    if proto.get("pairs"):
        desc += "; photo -> sketch pairs: SSIM and edge F (Canny edges within 2 px) of the rendered drawing"
    md += [desc + ".", "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    md += ["| " + " | ".join(r) + " |" for r in body]
    if results.get("pr_plot"):
        md += ["", f"![precision-recall]({results['pr_plot']})"]
    if results["skipped"]:
        md += ["", "## Skipped methods", ""] + [f"- {m}: {why}" for m, why in results["skipped"].items()]
    if results["failures"]:
        md += ["", "## Failures", ""] + [f"- {f['photo']}" + (f" / {f['method']}" if f["method"] else "")
                                         + f": {f['error']}" for f in results["failures"]]
    md += ["", "## Methods", ""] + [f"- **{m}** ({v['kind']}): {v['description']}" for m, v in results["methods"].items()]
    md += ["", "## Contact sheets", ""] + [f"### {s}\n\n![{s}]({v['sheet']})\n" for s, v in results["photos"].items()]
    atomic_write_bytes(out / "report.md", ("\n".join(md) + "\n").encode())
    e = html.escape
    h = ["<!doctype html><meta charset='utf-8'><title>Sketchify comparison</title>",
         "<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
         "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}td:first-child{text-align:left}"
         "img{max-width:100%}</style>", "<h1>Sketchify comparison report</h1>", f"<p>{e(desc)}.</p>",
         "<table><tr>" + "".join(f"<th>{e(c)}</th>" for c in head) + "</tr>"]
    h += ["<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>" for r in body]
    h.append("</table>")
    if results.get("pr_plot"):
        h.append(f"<p><img src='{e(results['pr_plot'])}' alt='precision-recall'></p>")
    if results["skipped"]:
        h.append("<h2>Skipped methods</h2><ul>" + "".join(f"<li>{e(m)}: {e(w)}</li>" for m, w in results["skipped"].items()) + "</ul>")
    if results["failures"]:
        h.append("<h2>Failures</h2><ul>" + "".join(
            f"<li>{e(f['photo'])}{' / ' + e(f['method']) if f['method'] else ''}: {e(f['error'])}</li>"
            for f in results["failures"]) + "</ul>")
    h.append("<h2>Contact sheets</h2>")
    h += [f"<h3>{e(s)}</h3><img src='{e(v['sheet'])}' alt='{e(s)}'>" for s, v in results["photos"].items()]
    atomic_write_bytes(out / "report.html", "\n".join(h).encode())
    atomic_write_bytes(out / "results.json", (json.dumps(results, indent=2, default=str) + "\n").encode())
