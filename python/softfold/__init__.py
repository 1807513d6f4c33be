"""softfold from Python: inverse design of self-folding chains of soft robotic cells.

Target shape in, cell sequence (magnet type and softness per cell) out, verified by full
simulation, with the library's own functions (the same results as the ``softfold`` command line
for the same inputs and seed). Batches run one task per item on a Dask cluster.

    >>> import softfold
    >>> d = softfold.design("L")
    >>> d.iou, d.hausdorff_pitch
"""
from ._softfold import __version__
from .api import (
    Assembly,
    AssemblyFold,
    Design,
    Entropy,
    Fold,
    Prediction,
    design,
    entropy,
    predict,
    simulate,
    targets,
)
from .scale import characterize_table, design_many, simulate_many

__all__ = [
    "__version__",
    "Assembly",
    "AssemblyFold",
    "Design",
    "Entropy",
    "Fold",
    "Prediction",
    "design",
    "design_many",
    "entropy",
    "predict",
    "simulate",
    "simulate_many",
    "characterize_table",
    "targets",
]
