"""``vpype sketchify``: a photo sketched (or a line drawing traced) into vpype's pipeline.

    vpype sketchify photo.jpg linesort write out.svg
    vpype sketchify -s shaded --max-side 600 photo.jpg layout a4 write out.svg
    vpype sketchify --trace drawing.png linemerge linesort write out.svg

Registered through vpype's plugin entry point (``[project.entry-points."vpype.plugins"]``);
needs the ``plotter`` extra (``pip install 'sketchify[plotter]'``). Layers: 1 outlines,
2 fine detail, 3 hatching; coordinates in source pixels (vpype's CSS px).
"""

from __future__ import annotations

import click
import vpype_cli


@click.command(name="sketchify")
@click.argument("image", type=click.Path(exists=True, dir_okay=False))
@click.option("-s", "--style", default=None, help="sketch style (default: ink); see 'sketchify styles'")
@click.option("--trace", "trace_", is_flag=True, help="trace an existing line drawing instead of sketching a photo")
@click.option("--max-side", type=int, default=None, help="downscale so the longer side is at most N px")
@click.option("--detail", type=click.Choice(["low", "medium", "high"]), default="medium")
@click.option("--hatching", type=click.Choice(["auto", "on", "off"]), default="auto",
              help="tone as hatching (auto: pencil, shaded, learned-pencil, xdog)")
@click.option("--hatch-spacing", type=float, default=None, help="densest hatching spacing (px)")
@click.option("--hatch-direction", type=click.Choice(["fixed", "flow"]), default="fixed")
@vpype_cli.global_processor
def sketchify(document, image, style, trace_, max_side, detail, hatching, hatch_spacing, hatch_direction):
    """Sketch IMAGE (or trace it with --trace) into layers 1 outlines, 2 detail, 3 hatching."""
    from vectorize import to_vpype_document

    from ._styles import default_style
    from ._vector import trace, vectorize

    kw = dict(detail=detail, hatching=hatching, hatch_spacing=hatch_spacing, hatch_direction=hatch_direction)
    try:
        if trace_:
            strokes, ink = trace(image, max_side=max_side, **kw)
        else:
            strokes, ink = vectorize(image, style=style or default_style(), max_side=max_side, **kw)
    except ValueError as e:
        raise click.BadParameter(str(e)) from None
    doc = to_vpype_document(strokes, ink.shape[1], ink.shape[0])
    document.extend(doc)
    if document.page_size is None:
        document.page_size = doc.page_size
    return document
