"""Type stubs of the Rust core (georibbon._georibbon). Use the functions of the
georibbon package; these are its building blocks."""

from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]

class Error(Exception):
    """Any error of georibbon; the message is the command line's."""

class InputError(Error):
    """Bad arguments or input data given from Python."""

class GisError(Error):
    """Reading GIS inputs (Shapefile, CSV, DEM), draping or tying failed."""

class GocadError(Error):
    """Reading or writing GOCAD ASCII failed."""

class CurveError(Error):
    """A curve could not be built or evaluated."""

class PipelineError(Error):
    """A pipeline stage (orient, ribbon, skeleton) failed."""

class SurfaceError(Error):
    """A triangle mesh was invalid, or DSI failed."""

class Dem:
    """A DEM held in memory."""

    @staticmethod
    def open(path: str) -> "Dem":
        """Read a DEM file (.asc, .tif) with the command line's reader."""
    @staticmethod
    def from_array(
        array: F64,
        x0: float,
        y0: float,
        dx: float,
        dy: float,
        nodata: Optional[float] = None,
        crs_wkt: Optional[str] = None,
        epsg: Optional[int] = None,
    ) -> "Dem":
        """A DEM from a 2D array (row 0 = north), its top-left corner and cell sizes."""
    @property
    def shape(self) -> Tuple[int, int]:
        """(ncols, nrows)."""
    @property
    def transform(self) -> Tuple[float, float, float, float]:
        """(x0, y0, dx, dy)."""
    @property
    def epsg(self) -> Optional[int]:
        """The EPSG code, when known."""
    @property
    def crs_wkt(self) -> Optional[str]:
        """The CRS as WKT, when known."""
    @property
    def path(self) -> Optional[str]:
        """The file it was read from."""
    @property
    def label(self) -> str:
        """The file, or "(array)"."""
    @property
    def tiles(self) -> Optional[Tuple[int, int, int]]:
        """For a tiled GeoTIFF opened by path: (tiles in the file, tiles decoded so far,
        most held at once); None for a DEM held whole."""

def drape_lines(
    lines: Sequence[F64],
    dem: Dem,
    labels: Optional[Sequence[str]] = None,
    spacing: Optional[float] = None,
    outside: str = "error",
    sampling: str = "bilinear",
    z_offset: float = 0.0,
) -> Tuple[List[F64], List[int], int]:
    """Draped pieces, the line of each, and the number of pieces dropped."""

def tie_table(
    traces: str,
    stations: str,
    buffer: float,
    dem: Optional[str] = None,
    max_angle: Optional[float] = None,
    all: bool = False,
    options: Optional[Dict[str, str]] = None,
) -> Dict[str, list]:
    """The columns of `georibbon tie`, and "warnings"."""

def build_model(toml_text: str, base_dir: str, name: str) -> dict:
    """A pipeline configuration's model, in memory."""

def run_pipeline(
    path: Optional[str] = None,
    toml_text: Optional[str] = None,
    base_dir: Optional[str] = None,
    out_dir: Optional[str] = None,
) -> str:
    """Run a pipeline; its report as JSON."""

def gocad_read(path: str) -> List[dict]:
    """Every object of a GOCAD file as dicts."""

def gocad_write(path: str, objects: Sequence[dict]) -> None:
    """Write objects (dicts) as GOCAD ASCII."""

def dsi(mesh: dict, options: Optional[Dict[str, float]] = None) -> F64:
    """DSI-smoothed vertices of a TSurf."""

class Curve:
    """A fitted curve."""

    def __init__(
        self,
        nodes: F64,
        kind: str,
        closed: bool = False,
        options: Optional[Dict[str, str]] = None,
        weights: Optional[F64] = None,
        tension: Optional[F64] = None,
        bias: Optional[F64] = None,
        continuity: Optional[F64] = None,
        start_tangent: Optional[Sequence[float]] = None,
        end_tangent: Optional[Sequence[float]] = None,
    ) -> None: ...
    def domain(self) -> Tuple[float, float]:
        """The parameter domain."""
    def is_closed(self) -> bool:
        """Whether the curve is closed."""
    def eval_many(self, t: F64) -> F64:
        """Points at parameters."""
    def derivative_many(self, t: F64, order: int) -> F64:
        """Derivatives at parameters."""
    def sample(
        self, n: Optional[int] = None, by_arc_length: bool = False, tolerance: Optional[float] = None
    ) -> Tuple[List[float], F64]:
        """Samples (t, points)."""
    def length(self, accuracy: float = 1e-9) -> float:
        """Arc length."""
    def intermediate_nodes(self) -> F64:
        """Intermediate Bézier nodes."""
    def to_nurbs(self) -> Tuple[int, List[float], F64, List[float]]:
        """Degree, knots, control points, weights."""

def version() -> str:
    """The package's version."""
