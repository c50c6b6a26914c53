"""Human labels of the style parameters: a name and a one-line meaning for each, shown by the
web page beside its sliders and by ``sketchify styles --params`` (the unit and the range come
from the parameter's :class:`sketchify.Param`)."""

from __future__ import annotations

__all__ = ["PARAM_LABELS", "param_label"]

#: parameter -> (label, what it does)
PARAM_LABELS = {
    # FDoG (ink, contour, shaded)
    "sigma_c": ("line thickness", "scale of the difference of Gaussians across the edges"),
    "rho": ("detail", "how much of the weak edges is kept (0.9-1.0 usual)"),
    "sigma_m": ("line coherence", "smoothing along the edge flow: longer, smoother lines"),
    "tau": ("ink threshold", "larger draws more ink"),
    "phi": ("line sharpness", "steepness of the ink ramp: larger, crisper lines"),
    "pre_sigma": ("pre-smoothing", "blur of the photo first: less texture, less detail"),
    "etf_radius": ("flow radius", "neighbourhood of the edge tangent flow (flow_field=etf)"),
    "etf_iterations": ("flow passes", "smoothing passes of the edge tangent flow (flow_field=etf)"),
    "flow_field": ("flow", "structure tensor (fast) or the paper's edge tangent flow"),
    "tensor_sigma": ("flow smoothing", "smoothing of the structure tensor: a calmer flow"),
    "along": ("along the flow", "cascade (fast) or the paper's traced curves"),
    "threshold": ("ink edge", "soft (anti-aliased), hard (binary) or none (the raw response)"),
    # pencil
    "kernel_fraction": ("stroke length", "pencil strokes as a fraction of the longer side"),
    "line_width": ("line width", "width of the drawn lines"),
    "stroke_gamma": ("stroke darkness", "gamma of the stroke map: larger, lighter strokes"),
    "texture_lambda": ("shading weight", "how strongly the tone follows the photo"),
    "texture_angle": ("shading angle", "direction of the graphite texture"),
    "weights": ("tone histogram", "weights of the bright, mid and dark tone layers"),
    "directions": ("stroke directions", "number of pencil stroke directions"),
    "tone_blur": ("tone blur", "smoothing of the tone before shading"),
    # xdog
    "sigma": ("line scale", "scale of the inner Gaussian"),
    "k": ("scale ratio", "outer to inner scale of the difference of Gaussians"),
    "p": ("sharpening", "large: dark tone areas; small: thin lines"),
    "epsilon": ("threshold", "level of the sharpened image where ink starts"),
    # shaded
    "tone_levels": ("tone levels", "number of flat tone levels (0: smooth)"),
    "tone_weight": ("tone strength", "darkness of the shading under the lines"),
    "tone_gamma": ("tone gamma", "larger: lighter mid-tones"),
    # learned
    "line_low": ("faint lines", "confidence above which a line continues (hysteresis low)"),
    "line_high": ("sure lines", "confidence where a line starts (hysteresis high)"),
    "gap": ("gap bridging", "largest gap between line ends that is closed"),
    "min_length": ("shortest line", "lines shorter than this are dropped"),
    "face_low": ("faint face lines", "hysteresis low inside the faces"),
    "face_high": ("sure face lines", "hysteresis high inside the faces"),
    "face_width": ("face line width", "width of the lines inside faces"),
    "line_weight": ("line darkness", "how dark the lines are over the tone"),
    "photo_detail": ("photo detail", "how much of the photo's own detail shows in the tone"),
    "texture_strength": ("graphite texture", "0 flat tone .. 1 full graphite grain"),
    "multiscale": ("multi-scale", "run the network at three scales (3x the time)"),
    "nms": ("thinning", "ridge or gradient non-maximum suppression"),
    "lines": ("which lines", "artists' lines in faces, boundaries elsewhere (auto)"),
    "faces": ("faces", "find faces and draw them as artists do (auto) or not (off)"),
    "render": ("strokes", "pen strokes (tapered) or discs"),
    "texture": ("tone texture", "graphite or flat tone"),
    "rng": ("seed", "random seed of the texture"),
}


def param_label(name: str) -> tuple[str, str]:
    """(label, meaning) of a style parameter; its own name and no meaning when unknown."""
    return PARAM_LABELS.get(name, (name.replace("_", " "), ""))
