"""Statistical shape models of B-spline curve and surface populations.

splinessm computes the covariance of *continuous* shapes (Li & Qian, *Covariance Matrix of
A Shape Population: A Tale on Spline Setting*): exactly (formulation I in closed form,
eq. 20/22/44), by Gauss quadrature, or by the mid-point rule; formulation II (eq. 12)
weights by the Jacobian of the mean shape. On top: least-squares fitting, Procrustes
alignment, shape models, correspondence by minimum description length (eq. 47) and the
quality measures of a model.

numpy in, numpy out; every computation is the Rust library's (the same numbers, defaults
and messages as the ``splinessm`` command line). Errors of input or computation raise
:class:`splinessm.Error` with the command line's message; a wrong dtype or array shape
raises ``TypeError`` or ``ValueError`` before any work.

>>> import splinessm as ssm
>>> pts = ssm.read("data/hands/hands.points.json")          # doctest: +SKIP
>>> hands = ssm.fit(pts, degree=3, control_points=20)        # doctest: +SKIP
>>> model = ssm.ShapeModel(formulation="II", align=True).fit(hands)  # doctest: +SKIP
"""

from __future__ import annotations

import os
import warnings
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import Error, Population

__all__ = [
    "Error",
    "Population",
    "read",
    "curves",
    "points",
    "fit",
    "covariance",
    "Covariance",
    "ShapeModel",
    "align",
    "optimize",
    "OptimizeResult",
    "evaluate",
    "moments",
    "Moments",
]

__version__ = _core.defaults()["version"]

PathLike = Union[str, "os.PathLike[str]"]


def _real_array(value: Any, what: str, ndims: Sequence[int]) -> np.ndarray:
    """``value`` as a C-contiguous float64 array with one of ``ndims`` dimensions, or a
    ``TypeError`` (not real numbers) or ``ValueError`` (wrong number of dimensions, empty
    axis) naming ``what``."""
    try:
        array = np.asarray(value)
    except Exception as e:  # ragged nested lists and the like
        raise ValueError(f"{what}: not an array of numbers ({e})") from None
    if array.dtype == object or not (
        np.issubdtype(array.dtype, np.floating) or np.issubdtype(array.dtype, np.integer)
    ) or array.dtype == np.bool_:
        raise TypeError(
            f"{what}: expected real numbers (a float or integer array), got dtype {array.dtype}"
        )
    if array.ndim not in ndims:
        wanted = " or ".join(str(n) for n in ndims)
        raise ValueError(
            f"{what}: expected an array of {wanted} dimensions, got shape {array.shape}"
        )
    if any(n == 0 for n in array.shape):
        raise ValueError(f"{what}: an axis of shape {array.shape} is empty")
    return np.ascontiguousarray(array, dtype=np.float64)


def _names(names: Optional[Sequence[Optional[str]]], count: int) -> Optional[List[Optional[str]]]:
    if names is None:
        return None
    names = list(names)
    if len(names) != count:
        raise ValueError(f"names: {len(names)} names for {count} shapes")
    for i, n in enumerate(names):
        if n is not None and not isinstance(n, str):
            raise TypeError(f"names: name {i} is {type(n).__name__}, not a string or None")
    return names


def _count(value: Any, what: str, minimum: int = 0, optional: bool = False) -> Optional[int]:
    if value is None and optional:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{what}: expected an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{what}: must be at least {minimum}, got {value}")
    return int(value)


def _path(path: PathLike) -> str:
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path: expected a str or os.PathLike, got {type(path).__name__}")
    return os.fspath(path)


def read(path: PathLike) -> Population:
    """Reads a population in the format of the extension of ``path``: a population file of
    curves, surfaces or points (``.json``), a numpy array ``(nS, nP, dim)`` or
    ``(nS, nu, nv, dim)`` (``.npy``), or a landmark table ``shape,x,y[,z]`` (``.csv``)."""
    return _core.read(_path(path))


def curves(
    control_points: Any,
    knots: Any,
    degree: Union[int, Sequence[int]],
    names: Optional[Sequence[Optional[str]]] = None,
) -> Population:
    """A population of B-spline curves.

    ``control_points`` is an array ``(nS, n, dim)`` with one shared knot vector ``knots``
    (``n + degree + 1`` numbers, clamped or not), or a list of ``(n_i, dim)`` arrays with a
    list of knot vectors (and a degree per shape, or one for all) for mixed bases. Knots on
    any range are mapped onto ``[0, 1]``; the geometry is unchanged."""
    if isinstance(control_points, (list, tuple)) and len(control_points) > 0 and not isinstance(
        control_points[0], (int, float)
    ) and np.asarray(control_points[0]).ndim == 2:
        nets = [
            _real_array(c, f"control_points[{i}]", (2,)) for i, c in enumerate(control_points)
        ]
        if not isinstance(knots, (list, tuple)) or len(knots) != len(nets):
            raise ValueError(
                f"knots: a list of {len(nets)} knot vectors is needed for {len(nets)} arrays "
                "of control points"
            )
        knot_list = [_real_array(k, f"knots[{i}]", (1,)) for i, k in enumerate(knots)]
    else:
        array = _real_array(control_points, "control_points", (3,))
        nets = [array[i] for i in range(array.shape[0])]
        shared = _real_array(knots, "knots", (1,))
        knot_list = [shared] * len(nets)
    if isinstance(degree, (list, tuple, np.ndarray)):
        degrees = [_count(d, f"degree[{i}]", 1) for i, d in enumerate(degree)]
        if len(degrees) != len(nets):
            raise ValueError(f"degree: {len(degrees)} degrees for {len(nets)} shapes")
    else:
        degrees = [_count(degree, "degree", 1)] * len(nets)
    return _core.curves(
        [np.ascontiguousarray(n) for n in nets], knot_list, degrees, _names(names, len(nets))
    )


def points(array: Any, names: Optional[Sequence[Optional[str]]] = None) -> Population:
    """A population of point sets: ``(nS, nP, dim)`` ordered points per shape (landmarks
    along a curve), or ``(nS, nu, nv, dim)`` grids (samples of surfaces, u-major)."""
    a = _real_array(array, "array", (3, 4))
    return _core.points(a, _names(names, a.shape[0]))


_DEFAULTS = _core.defaults()


def fit(
    points: Union[Population, Any],
    degree: Optional[int] = None,
    control_points: Optional[int] = None,
    parameterization: Optional[str] = None,
    knots: Optional[str] = None,
    interpolate_ends: bool = False,
    closed: bool = False,
) -> Population:
    """Least-squares B-spline fits (no smoothing) of point sets: a curve per point list, a
    surface per grid. ``parameterization`` is ``"uniform"``, ``"chord"`` or
    ``"centripetal"``; ``knots`` is ``"uniform"`` or ``"average"``. With ``closed=True``
    every point list is a closed outline, fitted by a closed B-spline on periodic uniform
    knots (as ``splinessm fit --closed``: a last point that repeats the first is dropped;
    not for grids, ``knots="average"`` or ``interpolate_ends``). The fit report (RMS and
    maximum error per shape, as ``splinessm fit --report``) is ``result.fit_report``.

    Every default is the library's, as ``splinessm fit`` has them (``degree=3``,
    ``control_points=10``, ``"chord"``, ``"uniform"``). The command line's warnings (fits
    that swing between the points; closed outlines reversed to one orientation) are
    emitted as Python warnings (``UserWarning``)."""
    if not isinstance(points, Population):
        points = globals()["points"](points)
    result = _core.fit(
        points,
        _count(_DEFAULTS["fit_degree"] if degree is None else degree, "degree", 1),
        _count(
            _DEFAULTS["fit_control_points"] if control_points is None else control_points,
            "control_points",
            1,
        ),
        _DEFAULTS["fit_parameterization"] if parameterization is None else parameterization,
        _DEFAULTS["fit_knots"] if knots is None else knots,
        bool(interpolate_ends),
        bool(closed),
    )
    for w in (result.fit_report or {}).get("warnings", []):
        warnings.warn(w, UserWarning, stacklevel=2)
    return result


class Covariance:
    """The ``nS x nS`` covariance of a population (eq. 6) and its spectrum.

    Attributes: ``matrix`` (nS, nS) (``None`` beyond the library's matrix limit),
    ``eigenvalues`` (descending), ``explained_variance``, ``frobenius`` (eq. 48),
    ``formulation``, ``method``, ``points``."""

    def __init__(self, summary: Dict[str, Any]):
        self.summary = summary
        self.matrix = np.array(summary["matrix"], dtype=np.float64) if summary["matrix"] else None
        self.eigenvalues = np.array(summary["eigenvalues"], dtype=np.float64)
        self.explained_variance = np.array(summary["explained_variance"], dtype=np.float64)
        self.frobenius = float(summary["frobenius"])
        self.formulation = summary["formulation"]
        self.method = summary["method"]
        self.points = summary["points"]

    def __repr__(self) -> str:
        return (
            f"<splinessm.Covariance of {len(self.eigenvalues)} shapes, formulation "
            f"{self.formulation} ({self.method}), |C| = {self.frobenius:.6g}>"
        )


def covariance(
    pop: Population,
    formulation: str = "I",
    method: Optional[str] = None,
    points: Optional[int] = None,
) -> Covariance:
    """The covariance of a population in formulation ``"I"`` or ``"II"``, by ``method``
    ``"analytic"`` (formulation I's closed form, the default for I), ``"gauss"`` (the
    default for II) or ``"midpoint"``, with ``points`` Gauss points per span or mid-points;
    point sets use the discrete forms (eq. 7a, 28-30)."""
    _population(pop)
    return Covariance(
        _core.covariance(pop, formulation, method, _count(points, "points", 1, optional=True))
    )


def _population(pop: Any) -> Population:
    if not isinstance(pop, Population):
        raise TypeError(f"expected a splinessm.Population, got {type(pop).__name__}")
    return pop


class ShapeModel:
    """A statistical shape model (eq. 6, 9) with scikit-learn conventions.

    ``ShapeModel(formulation="I", align=False, scale=False, n_modes=None, method=None,
    points=None).fit(pop)`` computes the covariance of the continuous shapes (after
    generalized Procrustes alignment when ``align``), the eigenvalues and the modes as
    B-splines on the shapes' common basis. Then:

    - ``eigenvalues_``, ``explained_variance_ratio_``, ``n_modes_``;
    - ``mean_``: a Population of one shape; ``components_``: the modes as a Population
      (B-spline displacements, ``mode-1``, ...), ``components_.control_points()`` as numpy;
    - ``scores_``: the scores of the shapes it was fitted on, in standard deviations;
    - ``transform(pop)`` -> scores ``(nS, n_modes)``; ``inverse_transform(scores)`` ->
      Population; ``residuals(pop)``: each shape's distance from the model's span;
    - ``save(path)`` / ``ShapeModel.load(path)``: the command line's model file.
    """

    def __init__(
        self,
        formulation: str = "I",
        align: bool = False,
        scale: bool = False,
        n_modes: Optional[int] = None,
        method: Optional[str] = None,
        points: Optional[int] = None,
    ):
        self.formulation = formulation
        self.align = align
        self.scale = scale
        self.n_modes = n_modes
        self.method = method
        self.points = points

    # scikit-learn's estimator protocol.
    def get_params(self, deep: bool = True) -> Dict[str, Any]:
        """The constructor's parameters."""
        return {
            "formulation": self.formulation,
            "align": self.align,
            "scale": self.scale,
            "n_modes": self.n_modes,
            "method": self.method,
            "points": self.points,
        }

    def set_params(self, **params: Any) -> "ShapeModel":
        """Sets constructor parameters; returns ``self``."""
        for k, v in params.items():
            if k not in self.get_params():
                raise ValueError(f"invalid parameter {k!r} for ShapeModel")
            setattr(self, k, v)
        return self

    def fit(self, pop: Population, y: Any = None) -> "ShapeModel":
        """Fits the model to the population ``pop``; returns ``self``."""
        _population(pop)
        if self.scale and not self.align:
            raise ValueError("scale=True needs align=True (scale is part of the alignment)")
        self._model = _core._Model.fit(
            pop,
            self.formulation,
            self.method,
            _count(self.points, "points", 1, optional=True),
            bool(self.align),
            bool(self.scale),
            _count(self.n_modes, "n_modes", 0, optional=True),
        )
        self._publish()
        return self

    def _publish(self) -> None:
        m = self._model
        self.eigenvalues_ = m.eigenvalues
        self.explained_variance_ratio_ = m.explained_variance
        self.n_modes_ = m.n_modes
        self.mean_ = m.mean()
        self.components_ = m.modes()
        self.scores_ = m.scores
        self.provenance_ = m.provenance

    def _fitted(self) -> Any:
        if not hasattr(self, "_model"):
            raise ValueError("this ShapeModel is not fitted yet: call fit(pop) first")
        return self._model

    def fit_transform(self, pop: Population, y: Any = None) -> np.ndarray:
        """``fit(pop)`` then the scores of the shapes it was fitted on: ``scores_``."""
        return np.array(self.fit(pop).scores_, copy=True)

    def transform(self, pop: Population) -> np.ndarray:
        """The scores ``(nS, n_modes)`` of the shapes of ``pop``, in standard deviations
        (``x = mean + sum_m b_m sqrt(lambda_m) phi_m + residual``, in the metric of the
        model's covariance). A model fitted with ``align=True`` measures every shape in its
        frame: each is first moved rigidly onto the model's mean (with scale where
        ``scale=True``; a closed outline also to the mean's orientation and best start
        point), as ``splinessm project --align`` does, so a moved copy of a shape gets that
        shape's scores."""
        return self.project(pop)[0]

    def residuals(self, pop: Population) -> np.ndarray:
        """Each shape's distance from the model's span (``(nS,)``), in the metric of the
        model's covariance (the root of the integrated squared distance in formulation I),
        in the model's frame as :meth:`transform` takes it."""
        return self.project(pop)[1]

    def project(self, pop: Population):
        """``(scores, residuals)`` of the shapes of ``pop`` (``splinessm project``, with
        ``--align`` for a model fitted with ``align=True``)."""
        return self._fitted().project(_population(pop), bool(self.align))

    def to_frame(self, pop: Population) -> Population:
        """The shapes of ``pop`` moved into the model's frame: rigidly onto the model's
        mean (with scale where the model was aligned with scale), closed outlines also to
        its orientation and best start point (``splinessm align --reference MODEL``)."""
        return self._fitted().to_frame(_population(pop))

    def inverse_transform(
        self, scores: Any, names: Optional[Sequence[Optional[str]]] = None
    ) -> Population:
        """The shapes ``mean + sum_m b_m sqrt(lambda_m) phi_m`` of the rows ``b`` of
        ``scores`` (``(nS, k)`` with ``k <= n_modes``, or one row ``(k,)``), as a
        Population (``splinessm reconstruct``)."""
        model = self._fitted()
        array = _real_array(scores, "scores", (1, 2))
        if array.ndim == 1:
            array = array[np.newaxis, :]
        if array.shape[1] > model.n_modes:
            raise ValueError(
                f"scores: {array.shape[1]} columns, but the model has {model.n_modes} modes"
            )
        return model.reconstruct(
            np.ascontiguousarray(array), _names(names, array.shape[0])
        )

    def variations(self, k: float = 2.0, n_modes: int = 3) -> Population:
        """The mean and ``mean +- k sqrt(lambda_m) phi_m`` of the first ``n_modes`` modes."""
        return self._fitted().variations(float(k), _count(n_modes, "n_modes", 0))

    def summary(self) -> str:
        """The one-screen summary ``splinessm model`` prints."""
        return self._fitted().summary()

    def save(self, path: PathLike) -> None:
        """Writes the model file (as ``splinessm model -o``), atomically."""
        self._fitted().save(_path(path))

    @classmethod
    def load(cls, path: PathLike) -> "ShapeModel":
        """Reads a model file written by ``save`` or ``splinessm model -o``."""
        inner = _core._Model.load(_path(path))
        p = inner.provenance
        method = None if p["method"] == "discrete" else p["method"]
        model = cls(formulation=p["formulation"], align=p["aligned"],
                    scale=bool(p.get("scaled", False)), method=method,
                    points=p["points"] if method in ("gauss", "midpoint") else None)
        model._model = inner
        model._publish()
        return model

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"ShapeModel({params})"


class Moments:
    """Mergeable moments of curves or surfaces on one basis: the count, the mean and the
    scatter of the control points, from which the covariance's spectrum and the shape
    model follow exactly in formulations I and II (the metric depends on the mean only).

    ``ssm.moments(pop)`` (or a ``.npz`` path, streamed in chunks) gives them;
    ``a.merge(b)`` or ``a + b`` merges two populations' moments (Chan, Golub and LeVeque's
    pairwise update); ``m.model(formulation="II")`` is the ShapeModel of all the shapes
    merged, equal to the model of the whole population to rounding (it has no scores: those
    need the shapes, ``model.transform(shard)`` shard by shard). Moments pickle through
    their file bytes, so they travel between the processes of Dask, Ray or Spark.
    """

    def __init__(self, core: Any):
        if not isinstance(core, _core._Moments):
            raise TypeError("use ssm.moments(pop) or Moments.load(path) to make moments")
        self._m = core

    @property
    def count(self) -> int:
        """The number of shapes."""
        return self._m.count

    def merge(self, other: "Moments") -> "Moments":
        """The moments of both populations (neither is changed)."""
        if not isinstance(other, Moments):
            raise TypeError(f"merge takes Moments, not {type(other).__name__}")
        return Moments(self._m.merge(other._m))

    def __add__(self, other: "Moments") -> "Moments":
        if not isinstance(other, Moments):
            return NotImplemented
        return self.merge(other)

    def model(
        self,
        formulation: str = "I",
        method: Optional[str] = None,
        points: Optional[int] = None,
        n_modes: Optional[int] = None,
    ) -> "ShapeModel":
        """The shape model of the shapes these moments came from."""
        inner = self._m.model(
            formulation,
            method,
            _count(points, "points", 1, optional=True),
            _count(n_modes, "n_modes", 0, optional=True),
        )
        model = ShapeModel(formulation=formulation, method=method, points=points,
                           n_modes=n_modes)
        model._model = inner
        model._publish()
        return model

    def to_bytes(self) -> bytes:
        """The moments file's bytes (docs/moments-format.md)."""
        return self._m.to_bytes()

    @classmethod
    def from_bytes(cls, data: bytes) -> "Moments":
        """Moments from a moments file's bytes."""
        return cls(_core._Moments.from_bytes(bytes(data)))

    def save(self, path: PathLike) -> None:
        """Writes the moments file (as ``splinessm moments -o``)."""
        self._m.save(_path(path))

    @classmethod
    def load(cls, path: PathLike) -> "Moments":
        """Reads a moments file."""
        return cls(_core._Moments.load(_path(path)))

    def __reduce__(self):
        return (Moments.from_bytes, (self.to_bytes(),))

    def __repr__(self) -> str:
        return f"<splinessm.Moments of {self.count} shapes>"


def moments(pop: Union[Population, PathLike]) -> Moments:
    """The mergeable moments of a population of curves or surfaces on one basis, or of the
    population file at a path (a ``.npz`` is streamed in chunks: memory bounded by a chunk,
    not by the number of shapes)."""
    if isinstance(pop, Population):
        return Moments(_core._Moments.of(pop))
    if isinstance(pop, (str, os.PathLike)):
        return Moments(_core._Moments.of_file(_path(pop)))
    raise TypeError(f"moments takes a Population or a path, not {type(pop).__name__}")


def align(
    pop: Population,
    scale: bool = False,
    reference: Union[str, Population, "ShapeModel"] = "mean",
    start: str = "free",
    orientation: str = "unify",
) -> Population:
    """Generalized Procrustes alignment of the continuous shapes (rotation and
    translation, and scale with ``scale``), names kept (``splinessm align``).

    ``reference`` is ``"mean"`` (generalized Procrustes, iterated), ``"first"`` (every
    shape onto the first, once), a Population (every shape onto its first shape, which
    does not move) or a fitted ShapeModel (every shape into the model's frame, scaled
    where the model was aligned with scale; ``scale`` is then the model's). Closed
    outlines: ``start="free"`` chooses each outline's start point with its rotation
    (``"keep"`` keeps them); ``orientation="unify"`` reverses outlines that run the other
    way round, with a warning (``"keep"`` refuses them)."""
    _population(pop)
    if isinstance(reference, ShapeModel):
        return reference.to_frame(pop)
    if isinstance(reference, Population):
        moved, notes = _core.align(pop, bool(scale), "mean", reference, start, orientation)
    elif isinstance(reference, str):
        moved, notes = _core.align(pop, bool(scale), reference, None, start, orientation)
    else:
        raise TypeError(
            "reference: expected \"mean\", \"first\", a Population or a ShapeModel, got "
            f"{type(reference).__name__}"
        )
    for note in notes:
        warnings.warn(note, UserWarning, stacklevel=2)
    return moved


class OptimizeResult:
    """The result of :func:`optimize`: ``population`` (every shape with its optimized
    reparameterization), ``history`` (a dict of arrays ``iteration``,
    ``description_length``, ``gradient_norm``, ``seconds``) and ``report`` (the content of
    ``report.json``)."""

    def __init__(self, raw: Dict[str, Any]):
        self.population: Population = raw["population"]
        self.history: Dict[str, np.ndarray] = raw["history"]
        self.report: Dict[str, Any] = raw["report"]

    def __repr__(self) -> str:
        r = self.report
        return (
            f"<splinessm.OptimizeResult: description length {r['initial_description_length']:.6g}"
            f" -> {r['final_description_length']:.6g} in {r['iterations']} iterations>"
        )


def optimize(
    pop: Population,
    formulation: str = "II",
    method: Optional[str] = None,
    reparam_coefficients: int = 16,
    max_iterations: Optional[int] = None,
    progress: bool = True,
    points: Optional[int] = None,
    landmarks: Optional[int] = None,
    reparam_degree: int = 2,
    lambda_cut: Optional[float] = None,
    search: str = "elastic",
    restarts: int = 2,
) -> OptimizeResult:
    """Correspondence optimization by minimum description length (eq. 47), as
    ``splinessm optimize``: every shape but the first is reparameterized. ``method`` is
    ``"gauss"`` or ``"midpoint"``; by default curves take mid-point landmarks scaled to
    their knots (6 per span of the finest shape, at least ``landmarks``) and surfaces
    ``landmarks x landmarks``; ``result.report["rule"]`` says which; ``progress``
    shows the iterations on standard error. Ctrl-C stops it cleanly between iterations and
    raises ``KeyboardInterrupt``. ``search`` is ``"elastic"`` (the default: open curves
    from the identity run in parallel from the identity and from the elastic
    registration by square-root velocity onto the central shape and, for small populations
    (shapes x landmarks x dimension at most 4096), also from the tangent registrations,
    a seeded random warp, and from both registrations after a continuation from 100
    lambda_cut, with a second round from the same starts, 5 more random warps and the
    two-piece fits of both registrations onto the central shape under continuations
    from 10, 100 and 1000 lambda_cut, by L-BFGS (the identity, the registrations and the
    fits also by BFGS), and a third of 12 batches of 4 random perturbations of
    the lowest run so far (a hop kept where 16 times the landmarks confirm it), where
    those runs end more than 1 % apart; the lowest description length is kept; the
    progress shows the identity's run and the first of each later round and batch;
    elsewhere one run),
    ``"local"`` (one run) or ``"global"`` (open curves: runs from the identity, both
    elastic registrations onto the central shape, the tangent registration onto the first shape
    and ``restarts`` seeded random warps, each at
    lambda_cut and after a continuation from 100 lambda_cut, the lowest description length
    kept; its runs go in parallel, and the progress and Ctrl-C see them only at the end).
    ``result.report["search_winner"]`` names the run that was kept and
    ``result.report["search_runs"]`` how many were compared."""
    _population(pop)
    if lambda_cut is not None and not (isinstance(lambda_cut, (int, float)) and lambda_cut > 0):
        raise ValueError(f"lambda_cut: expected a positive number, got {lambda_cut!r}")
    raw = _core.optimize(
        pop,
        formulation,
        method,
        _count(points, "points", 1, optional=True),
        _count(landmarks, "landmarks", 2, optional=True),
        _count(reparam_coefficients, "reparam_coefficients", 1),
        _count(reparam_degree, "reparam_degree", 1),
        None if lambda_cut is None else float(lambda_cut),
        _count(max_iterations, "max_iterations", 0, optional=True),
        bool(progress),
        search,
        _count(restarts, "restarts", 0),
    )
    return OptimizeResult(raw)


def evaluate(
    pop: Population,
    landmarks: Optional[int] = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    weights: str = "uniform",
    modes: Optional[int] = None,
) -> Dict[str, Any]:
    """Quality of the shape model on landmarks (Davies et al. 2002), as ``splinessm
    evaluate``: a dict with ``modes`` and, as arrays against the number of modes,
    ``compactness``, ``generalization``, ``specificity`` and their standard errors
    (``compactness_std_error``, ...), with the settings used (``landmarks``, ``samples``,
    ``seed``, ``weights``)."""
    _population(pop)
    d = _core.defaults()
    raw = _core.evaluate(
        pop,
        _count(landmarks, "landmarks", 1, optional=True),
        _count(d["evaluate_samples"] if samples is None else samples, "samples", 1),
        _count(d["evaluate_seed"] if seed is None else seed, "seed", 0),
        weights,
        _count(modes, "modes", 1, optional=True),
    )
    out: Dict[str, Any] = {k: v for k, v in raw.items()
                           if k not in ("compactness", "generalization", "specificity")}
    out["modes"] = np.array([m["modes"] for m in raw["compactness"]], dtype=np.int64)
    for measure in ("compactness", "generalization", "specificity"):
        out[measure] = np.array([m["value"] for m in raw[measure]], dtype=np.float64)
        out[f"{measure}_std_error"] = np.array(
            [m["std_error"] for m in raw[measure]], dtype=np.float64
        )
    return out
