"""``sketchify compare``: run any set of methods on any set of photos and write one report.

The methods are the records of the registry :data:`METHODS` (see :mod:`evaluation._methods`):
every style of this toolkit, its vector output re-rendered, and outside baselines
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

The command line is :func:`main` (``sketchify compare ...``, or ``python -m evaluation compare``).
"""

from __future__ import annotations

import html
import json
import shutil
import sys
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np

from ._methods import DEFAULT_METHODS, METHODS, Method, Output, method_status

__all__ = ["Output", "Method", "METHODS", "DEFAULT_METHODS", "method_status", "compare", "main",
           "build_parser", "PUBLISHED_ODS"]

#: published BSDS500 *test* ODS (the data README): reference iso-F curves on the PR plot
PUBLISHED_ODS = {"Canny": 0.611, "Structured Edges": 0.743, "HED": 0.788, "human": 0.80}


def _sheet(photo, outs: dict, path: Path, height: int = 200):
    from sketchcore import contact_sheet, save_image, stack_rows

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


def _edge_folder(edge_dir: Path, method: str) -> Path:
    return edge_dir / method.replace(" ", "_").replace("(", "").replace(")", "")


def _inputs(photos, pairs_dir, cufs, bsds, split, subset):
    """(items: [(stem, path or None)], sketch files by stem, CUFS pairs by stem)."""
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
    return items, sketches, cufs_pairs


class _Tally:
    """Per-method measurements over the photos: time, vector counts, similarity to sketches."""

    def __init__(self, methods):
        self.times = {m: [] for m in methods}
        self.vec = {m: {"paths": [], "segments": [], "svg_bytes": []} for m in methods}
        self.sim = {m: {"ssim": [], "edge_f": []} for m in methods}

    def add(self, m: str, o: Output, seconds: float, sketch) -> None:
        self.times[m].append(seconds)
        if o.svg is not None:
            self.vec[m]["paths"].append(o.paths)
            self.vec[m]["segments"].append(o.segments)
            self.vec[m]["svg_bytes"].append(len(o.svg.encode()))
        if sketch is not None and sketch.shape == o.rendered.shape:
            from .cufs import edge_f, ssim

            self.sim[m]["ssim"].append(ssim(o.rendered, sketch))
            self.sim[m]["edge_f"].append(edge_f(o.rendered, sketch))

    def table(self) -> dict:
        table = {}
        for m, times in self.times.items():
            row = {"seconds_per_photo": float(np.median(times)) if times else None, "n": len(times)}
            if self.vec[m]["segments"]:
                row.update({k: float(np.mean(v)) for k, v in self.vec[m].items()})
            sim = self.sim[m]
            if sim["ssim"]:
                row.update(ssim=float(np.mean(sim["ssim"])), edge_f=float(np.mean(sim["edge_f"])),
                           n_pairs=len(sim["ssim"]))
            table[m] = row
        return table


def _run_methods(photo, methods, stem, label, tally: _Tally, sketch, edge_dir: Path | None, failures) -> dict:
    """Every method on one photo: name -> Output (a failure is listed and skipped); edge maps
    go to ``edge_dir/<method>/<stem>.png`` when the boundaries are scored."""
    from sketchcore import save_image

    outs = {}
    for m in methods:
        t0 = time.perf_counter()
        try:
            o = METHODS[m].run(photo)
        except Exception as e:  # noqa: BLE001 - report and go on with the rest
            failures.append({"photo": label, "method": m, "error": f"{type(e).__name__}: {e}",
                             "trace": traceback.format_exc(limit=2)})
            continue
        tally.add(m, o, time.perf_counter() - t0, sketch)
        outs[m] = o
        if o.edges is not None and edge_dir is not None:
            d = _edge_folder(edge_dir, m)
            d.mkdir(exist_ok=True)
            save_image(d / f"{stem}.png", np.clip(o.edges, 0, 1))
    return outs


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

    from sketchcore import load_image

    out = Path(out_dir)
    (out / "sheets").mkdir(parents=True, exist_ok=True)
    status = method_status(methods)
    run_methods = [m for m in methods if status[m] is None]
    items, sketches, cufs_pairs = _inputs(photos, pairs_dir, cufs, bsds, split, subset)
    results: dict = {"methods": {m: {"kind": METHODS[m].kind, "description": METHODS[m].description}
                                 for m in run_methods},
                     "skipped": {m: why for m, why in status.items() if why is not None},
                     "failures": [], "photos": {}}
    tally = _Tally(run_methods)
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
            outs = _run_methods(photo, run_methods, stem, str(path or stem), tally, sk,
                                edge_dir if (bsds or gt_dir) else None, results["failures"])
            _sheet(photo, outs, out / "sheets" / f"{stem}.jpg")
            results["photos"][stem] = {"sheet": f"sheets/{stem}.jpg", "methods": list(outs)}
        table = tally.table()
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
            d = _edge_folder(edge_dir, m)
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
    from sketchcore import atomic_write_bytes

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


PROG = "sketchify compare"


def build_parser(prog: str = PROG):
    """The ``compare`` command's options (argparse)."""
    import argparse

    from sketchify.cli_tools import MAX_SIDE_LIMIT

    p = argparse.ArgumentParser(
        prog=prog, description="Run methods side by side on photos and write report.md / report.html / "
                               "results.json.")
    p.add_argument("photos", nargs="*", metavar="PHOTO", help="photos or folders (default: the ground truth's)")
    p.add_argument("-o", "--output", required=True, help="report folder")
    p.add_argument("--methods", nargs="+", default=list(DEFAULT_METHODS), help="method names, quoted where they hold spaces (default: " + ", ".join(DEFAULT_METHODS)
                   + "; all: " + ", ".join(METHODS) + ")")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--bsds", help="BSDS500 root: score boundaries (ODS/OIS/AP) on --split")
    g.add_argument("--gt", help="folder of BSDS-style .mat boundary files named like the photos")
    g.add_argument("--pairs", help="folder with photos/ and sketches/ (same names): SSIM and edge F")
    g.add_argument("--cufs", help="CUFS root: the 18 held-out photo -> sketch pairs")
    p.add_argument("--split", default="val", choices=["train", "val", "test"], help="BSDS500 split (default val)")
    p.add_argument("--subset", type=int, default=None, help="only the first N photos (>= 1)")
    p.add_argument("--thresholds", type=int, default=15, help="boundary thresholds (1..999; 99 = full protocol)")
    p.add_argument("--nproc", type=int, default=1, help="scoring processes (1..64)")
    p.add_argument("--max-side", type=int, default=None,
                   help=f"downscale photos to this longer side (1..{MAX_SIDE_LIMIT})")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    return p


def _check_args(a) -> list[Path]:
    """Every option checked before any work; the photos (folders expanded). Raises UsageError."""
    from sketchify.cli_tools import MAX_SIDE_LIMIT, UsageError, check_number, expand_inputs

    bad = [m for m in a.methods if m not in METHODS]
    if bad:
        raise UsageError(f"unknown method(s) {bad}; choose from {list(METHODS)}")
    check_number("--subset", a.subset, lo=1, integer=True)
    check_number("--thresholds", a.thresholds, lo=1, hi=999, integer=True)
    check_number("--nproc", a.nproc, lo=1, hi=64, integer=True)
    check_number("--max-side", a.max_side, lo=1, hi=MAX_SIDE_LIMIT, integer=True)
    for flag, path in (("--bsds", a.bsds), ("--gt", a.gt), ("--pairs", a.pairs), ("--cufs", a.cufs)):
        if path is not None and not Path(path).is_dir():
            raise UsageError(f"{flag} {path}: no such folder")
    photos = expand_inputs(a.photos) if a.photos else []
    if not photos and not (a.bsds or a.pairs or a.cufs):
        raise UsageError("give photos, or --bsds / --pairs / --cufs")
    if a.gt and not photos:
        raise UsageError("--gt scores the photos you give: name them (or their folder)")
    out = Path(a.output)
    if a.output in ("-", "") or (out.exists() and not out.is_dir()):
        raise UsageError(f"-o {a.output} must name a report folder")
    return photos


def _fail(exc) -> int:
    print(f"{PROG}: error: {exc}", file=sys.stderr)
    return 2


def main(argv=None) -> int:
    """``sketchify compare PHOTOS... -o REPORT_DIR [...]``: the comparison as a command.

    Exit status 0, 1 if any photo or method failed (the report lists it), 2 for a usage error
    (``sketchify compare: error: ...``, found before any work)."""
    from sketchcore import SketchifyError

    a = build_parser().parse_args(sys.argv[1:] if argv is None else argv)
    try:
        photos = _check_args(a)
    except (ValueError, SketchifyError) as exc:
        return _fail(exc)
    try:
        res = compare(photos, a.methods, a.output, bsds=a.bsds, split=a.split, gt_dir=a.gt, pairs_dir=a.pairs,
                      cufs=a.cufs, subset=a.subset, thresholds=a.thresholds, nproc=a.nproc,
                      max_side=a.max_side, progress=not a.quiet)
    except (FileNotFoundError, ValueError, OSError, SketchifyError) as exc:
        return _fail(exc)
    for m, why in res["skipped"].items():
        print(f"skipped {m}: {why}", file=sys.stderr)
    for f in res["failures"]:
        print(f"failed {f['photo']}{' / ' + f['method'] if f['method'] else ''}: {f['error']}", file=sys.stderr)
    print(f"wrote {Path(a.output) / 'report.md'} ({len(res['photos'])} photos, {len(res['table'])} methods)")
    return 1 if res["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
