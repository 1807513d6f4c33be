"""The Rust extension of softfold: the library's functions, returning its reports as JSON text.

Use the ``softfold`` package's functions (``softfold.design`` and the rest), which turn these
into objects. Every error is a ValueError carrying the library's one-line message; long calls
release the GIL, report to ``progress(stage, done, total)`` and stop on Ctrl-C.
"""
from typing import Any, Callable, List, Optional, Sequence, Tuple

__version__: str
#: The magnet forces of the shipped fold table, N, which `softfold characterize table` sweeps.
TABLE_FORCES_N: List[float]

Progress = Callable[[str, int, int], Any]

class Target:
    """A target shape, loaded and checked."""

    @staticmethod
    def load(spec: str) -> Target:
        """A built-in target by name, or a .png, .svg or .json polyline file; a picture of
        several shapes (or the built-in ``EPFL``) is split into them."""
    @staticmethod
    def from_pixels(name: str, width: int, height: int, pixels: bytes) -> Target:
        """A boolean image, width x height, row-major from the top row; a non-zero byte is the
        shape (the target of the image saved as a black-on-white PNG), of one shape or several."""
    @staticmethod
    def from_points(name: str, points: Sequence[Tuple[float, float]], closed: bool) -> Target:
        """A polyline of (x, y) points, y up."""
    @property
    def name(self) -> str: ...
    @property
    def shapes(self) -> int:
        """Its separate shapes, each designed a chain at least."""

def design(
    target: Target,
    *,
    config: Optional[str] = None,
    model: Optional[str] = None,
    cells: Optional[int] = None,
    softness: Optional[str] = None,
    seed: Optional[int] = None,
    robustness: int = 0,
    chains: int = 1,
    backend: str = "fast",
    jobs: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> str:
    """Designs a chain for `target`, or at most `chains` (at least one per shape); returns
    design.json, of several chains if more than one (config: JSON of its ``parameters``)."""

def predict(
    target: Target,
    *,
    config: Optional[str] = None,
    model: Optional[str] = None,
    cells: Optional[int] = None,
    softness: Optional[str] = None,
    seed: Optional[int] = None,
    chains: int = 1,
    jobs: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> str:
    """The fold table's best design of `target` (or of at most `chains` chains), not simulated;
    returns prediction.json."""

def simulate(
    input: str,
    text: Optional[str] = None,
    *,
    steps: Optional[int] = None,
    membrane_bodies: Optional[int] = None,
    substeps: Optional[int] = None,
    until_settled: bool = False,
    backend: str = "fast",
    jobs: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> str:
    """Folds the sequence in the file `input` (or `text`, named `input`); returns result.json.
    A design of several chains has every chain folded (on `jobs` threads), laid where the
    assembly lays it and scored against the whole target: ``softfold simulate design.json``'s
    report."""

def resolved_cells(text: str) -> List[Tuple[str, float, float]]:
    """Every cell of a sequence as simulated: (magnet type, pressure constant N, softness m/N)."""

def targets() -> List[Tuple[str, str]]:
    """The built-in targets: (name, description)."""

def entropy(
    points: Sequence[Tuple[float, float]], *, closed: bool = False, bins_deg: float = 5.0
) -> Tuple[float, float, List[float], List[Tuple[float, int]]]:
    """Curvature entropy: (bits, nats, turning angles deg, [(bin centre deg, count)])."""

def table_runs(forces: Sequence[float], levels: int) -> int:
    """Number of three-cell folds of the fold table."""

def table_fold_at(
    forces: Sequence[float], levels: int, index: int, *, backend: str = "fast"
) -> Tuple[float, float, float]:
    """Fold `index` of the table: (turning deg, pitch before m, pitch after m)."""

def table_assemble(
    forces: Sequence[float],
    levels: int,
    folds: Sequence[Tuple[float, float, float]],
    *,
    backend: str = "fast",
) -> str:
    """The table of these folds, in the table's order, as JSON."""

def table(
    forces: Sequence[float],
    levels: int,
    *,
    backend: str = "fast",
    jobs: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> str:
    """The whole table on this machine's threads, as JSON."""
