"""Type stubs of splinessm: statistical shape models of B-spline curve and surface populations."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = npt.ArrayLike

__version__: str

class Error(Exception):
    """An error of splinessm, with the command line's message (shape, field, file)."""

class Population:
    """A population of curves, surfaces or point sets."""
    def __len__(self) -> int: ...
    @property
    def kind(self) -> str:
        """``"curves"``, ``"surfaces"``, ``"closed"`` (closed curves) or ``"points"``."""
    @property
    def names(self) -> List[Optional[str]]: ...
    @property
    def dim(self) -> int: ...
    @property
    def reparameterized(self) -> bool: ...
    @property
    def fit_report(self) -> Optional[Dict[str, Any]]:
        """The fit report of a population made by :func:`fit`."""
    def write(self, path: PathLike) -> None:
        """Writes the population in the format of the extension of ``path``."""
    def to_json(self) -> str: ...
    def sample(self, count: int, scheme: str = "uniform") -> np.ndarray:
        """``(nS, count, dim)`` for curves, ``(nS, count, count, dim)`` for surfaces."""
    def sample_population(self, count: int, scheme: str = "uniform") -> "Population": ...
    def control_points(self) -> Union[np.ndarray, List[np.ndarray]]: ...
    def knots(self) -> Optional[List[Any]]: ...
    def degrees(self) -> Optional[List[Any]]: ...
    def __eq__(self, other: object) -> bool: ...

def read(path: PathLike) -> Population: ...
def curves(
    control_points: Union[ArrayLike, Sequence[ArrayLike]],
    knots: Union[ArrayLike, Sequence[ArrayLike]],
    degree: Union[int, Sequence[int]],
    names: Optional[Sequence[Optional[str]]] = ...,
) -> Population: ...
def points(array: ArrayLike, names: Optional[Sequence[Optional[str]]] = ...) -> Population: ...
def fit(
    points: Union[Population, ArrayLike],
    degree: Optional[int] = ...,
    control_points: Optional[int] = ...,
    parameterization: Optional[str] = ...,
    knots: Optional[str] = ...,
    interpolate_ends: bool = ...,
    closed: bool = ...,
) -> Population: ...

class Covariance:
    summary: Dict[str, Any]
    matrix: Optional[np.ndarray]
    eigenvalues: np.ndarray
    explained_variance: np.ndarray
    frobenius: float
    formulation: str
    method: str
    points: Optional[int]

def covariance(
    pop: Population,
    formulation: str = ...,
    method: Optional[str] = ...,
    points: Optional[int] = ...,
) -> Covariance: ...

class ShapeModel:
    formulation: str
    align: bool
    scale: bool
    n_modes: Optional[int]
    method: Optional[str]
    points: Optional[int]
    eigenvalues_: np.ndarray
    explained_variance_ratio_: np.ndarray
    n_modes_: int
    mean_: Population
    components_: Population
    scores_: np.ndarray
    provenance_: Dict[str, Any]
    def __init__(
        self,
        formulation: str = ...,
        align: bool = ...,
        scale: bool = ...,
        n_modes: Optional[int] = ...,
        method: Optional[str] = ...,
        points: Optional[int] = ...,
    ) -> None: ...
    def get_params(self, deep: bool = ...) -> Dict[str, Any]: ...
    def set_params(self, **params: Any) -> "ShapeModel": ...
    def fit(self, pop: Population, y: Any = ...) -> "ShapeModel": ...
    def fit_transform(self, pop: Population, y: Any = ...) -> np.ndarray: ...
    def transform(self, pop: Population) -> np.ndarray: ...
    def residuals(self, pop: Population) -> np.ndarray: ...
    def project(self, pop: Population) -> Tuple[np.ndarray, np.ndarray]: ...
    def to_frame(self, pop: Population) -> Population: ...
    def inverse_transform(
        self, scores: ArrayLike, names: Optional[Sequence[Optional[str]]] = ...
    ) -> Population: ...
    def variations(self, k: float = ..., n_modes: int = ...) -> Population: ...
    def summary(self) -> str: ...
    def save(self, path: PathLike) -> None: ...
    @classmethod
    def load(cls, path: PathLike) -> "ShapeModel": ...

class Moments:
    """Mergeable moments (count, mean, scatter) of curves or surfaces on one basis."""
    @property
    def count(self) -> int: ...
    def merge(self, other: Moments) -> Moments: ...
    def __add__(self, other: Moments) -> Moments: ...
    def model(
        self,
        formulation: str = ...,
        method: Optional[str] = ...,
        points: Optional[int] = ...,
        n_modes: Optional[int] = ...,
    ) -> ShapeModel: ...
    def to_bytes(self) -> bytes: ...
    @classmethod
    def from_bytes(cls, data: bytes) -> Moments: ...
    def save(self, path: PathLike) -> None: ...
    @classmethod
    def load(cls, path: PathLike) -> Moments: ...

def moments(pop: Union[Population, PathLike]) -> Moments: ...

def align(
    pop: Population,
    scale: bool = ...,
    reference: Union[str, Population, "ShapeModel"] = ...,
    start: str = ...,
    orientation: str = ...,
) -> Population: ...

class OptimizeResult:
    population: Population
    history: Dict[str, np.ndarray]
    report: Dict[str, Any]

def optimize(
    pop: Population,
    formulation: str = ...,
    method: Optional[str] = ...,
    reparam_coefficients: int = ...,
    max_iterations: Optional[int] = ...,
    progress: bool = ...,
    points: Optional[int] = ...,
    landmarks: Optional[int] = ...,
    reparam_degree: int = ...,
    lambda_cut: Optional[float] = ...,
    search: str = ...,
    restarts: int = ...,
) -> OptimizeResult: ...
def evaluate(
    pop: Population,
    landmarks: Optional[int] = ...,
    samples: Optional[int] = ...,
    seed: Optional[int] = ...,
    weights: str = ...,
    modes: Optional[int] = ...,
) -> Dict[str, Any]: ...
