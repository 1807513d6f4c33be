"""The library's design, prediction, fold and curvature entropy, as Python objects.

Every call goes to the Rust library (``softfold._softfold``) with the GIL released; its reports
are the bytes the command line writes (``to_json()``), and the objects here only read them.
Errors raise ``ValueError`` with the library's one-line message.
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _softfold

Progress = Callable[[str, int, int], Any]

# The keys of design.json and prediction.json that make their sequence (SEQ.json), as
# `softfold simulate design.json` reads them.
_SEQUENCE_KEYS = ("cells", "magnet_force_n", "sim", "initial_joint_angles_deg")


def _sequence_of(design: Dict[str, Any]) -> Dict[str, Any]:
    """The SEQ.json part of a design (or of one chain of several): its cells, force and sim."""
    return {k: design[k] for k in _SEQUENCE_KEYS if k in design}


def _target(target: Any, name: Optional[str], closed: bool) -> _softfold.Target:
    """A target from a built-in name, a path, a boolean image or an (n, 2) array of points."""
    if isinstance(target, (str, os.PathLike)):
        return _softfold.Target.load(os.fspath(target))
    array = np.asarray(target)
    if array.dtype == bool:
        if array.ndim != 2:
            raise ValueError(f"a boolean image must be 2-D, got shape {array.shape}")
        height, width = array.shape
        pixels = np.ascontiguousarray(array, dtype=np.uint8).tobytes()
        return _softfold.Target.from_pixels(name or "image", width, height, pixels)
    if array.ndim == 2 and array.shape[1] == 2 and np.issubdtype(array.dtype, np.number):
        points = array.astype(np.float64).tolist()
        return _softfold.Target.from_points(name or "points", points, closed)
    raise ValueError(
        "a target is a built-in name, a path, a 2-D boolean image or an (n, 2) array of points; "
        f"got {type(target).__name__} of shape {array.shape} and dtype {array.dtype}"
    )


def _config(config: Optional[Mapping[str, Any]]) -> Optional[str]:
    if config is None:
        return None
    if not isinstance(config, Mapping):
        raise ValueError(f"config must be a dict of design parameters, got {type(config).__name__}")
    return json.dumps(dict(config))


class _Report:
    """A report of the library: its JSON text, as the command line writes it, and its content."""

    def __init__(self, text: str) -> None:
        self._text = text
        self.report: Dict[str, Any] = json.loads(text)

    def to_json(self) -> str:
        """The report as the command line writes it (pretty JSON, newline-terminated)."""
        return self._text

    def __getitem__(self, key: str) -> Any:
        return self.report[key]

    def __eq__(self, other: object) -> bool:
        return type(other) is type(self) and other._text == self._text  # type: ignore[attr-defined]

    def __hash__(self) -> int:
        return hash(self._text)

    def __getstate__(self) -> str:
        return self._text

    def __setstate__(self, text: str) -> None:
        self.__init__(text)  # type: ignore[misc]


class _Sequenced(_Report):
    """A design or a prediction: a report whose sequence ``softfold simulate`` folds."""

    def sequence(self) -> Dict[str, Any]:
        """The cell sequence as a SEQ.json dict (cells, magnet_force_n, sim)."""
        return _sequence_of(self.report)

    @property
    def cells(self) -> int:
        return len(self.report["cells"])

    @property
    def magnet_force_n(self) -> float:
        return self.report["magnet_force_n"]

    @property
    def cell_types(self) -> List[str]:
        """Every cell's magnet type (A, B, C or D)."""
        return [c["type"] for c in self.report["cells"]]

    @property
    def softness_m_per_n(self) -> np.ndarray:
        """Every cell's softness, m/N (presets resolved to their values)."""
        cells = _softfold.resolved_cells(self._text)
        return np.array([softness for _, _, softness in cells])

    @property
    def pressure_constants(self) -> np.ndarray:
        """Every cell's pressure constant C, N, as simulated."""
        cells = _softfold.resolved_cells(self._text)
        return np.array([c for _, c, _ in cells])

    @property
    def warnings(self) -> List[Dict[str, Any]]:
        """The report's warnings, as it writes them: objects whose ``kind`` names the warning
        (docs/formats.md)."""
        return list(self.report["warnings"])

    @property
    def seed(self) -> int:
        return self.report["seed"]


class Design(_Sequenced):
    """A verified design: design.json's content (``report``, ``to_json()``), its scores as
    attributes and its cell centres as numpy arrays."""

    @property
    def _verification(self) -> Dict[str, Any]:
        return self.report["verification"]

    @property
    def iou(self) -> float:
        """Intersection over union of the verified fold's cells with the target."""
        return self._verification["iou"]

    @property
    def membrane_iou(self) -> float:
        return self._verification["membrane_iou"]

    @property
    def hausdorff_pitch(self) -> float:
        """Hausdorff distance of the verified fold from the target, in cell pitches."""
        return self._verification["hausdorff_pitch"]

    @property
    def rmsd_pitch(self) -> float:
        return self._verification["rmsd_pitch"]

    @property
    def entropy_bits(self) -> float:
        """Curvature entropy of the verified fold, bits."""
        return self._verification["entropy_bits"]

    @property
    def settled(self) -> bool:
        return self._verification["settled"]

    @property
    def predicted_iou(self) -> float:
        return self.report["predicted"]["iou"]

    @property
    def predicted_hausdorff_pitch(self) -> float:
        return self.report["predicted"]["hausdorff_pitch"]

    @property
    def centers_target(self) -> np.ndarray:
        """The verified fold's cell centres placed on the target, target units, shape (n, 2)."""
        return np.array(self._verification["centers_target"], dtype=np.float64)

    @property
    def predicted_centers_target(self) -> np.ndarray:
        """The fold table's prediction of the cell centres on the target, shape (n, 2)."""
        return np.array(self.report["predicted"]["centers_target"], dtype=np.float64)

    @property
    def cell_radius_target(self) -> float:
        return self._verification["cell_radius_target"]

    @property
    def success_estimate(self) -> float:
        """The fold table's estimate of the fraction of fabricated copies (drawn from
        ``parameters.spread``) that fold within both tolerances; every design has it."""
        return self.report["robustness"]["estimate"]["fraction"]

    @property
    def robustness_fraction(self) -> Optional[float]:
        """Fraction of the simulated fabricated copies within both tolerances (None without
        copies)."""
        simulated = self.report["robustness"].get("simulated")
        return None if simulated is None else simulated["within_fraction"]

    def perturbed_sequences(self) -> List[Dict[str, Any]]:
        """The simulated copies as SEQ.json dicts (their softness, magnet force, release bends
        and damping), for ``simulate``; empty without copies."""
        simulated = self.report["robustness"].get("simulated")
        if simulated is None:
            return []
        base = self.sequence()
        copies = []
        for copy in simulated["per_copy"]:
            seq = json.loads(json.dumps(base))
            for cell, softness in zip(seq["cells"], copy["softness_m_per_n"]):
                cell.pop("pressure_constant", None)
                cell["softness"] = softness
            draw = copy["draw"]
            seq["magnet_force_n"] = copy["magnet_force_n"]
            seq["initial_joint_angles_deg"] = draw["release_deg"]
            seq.setdefault("sim", {})
            seq["sim"]["drag_rate"] = draw["drag_rate_per_s"]
            seq["sim"]["pivot_damping_rate"] = draw["pivot_damping_rate_per_s"]
            copies.append(seq)
        return copies

    def __repr__(self) -> str:
        return (
            f"<Design of {self.report['target']['name']!r}: {self.cells} cells, IoU {self.iou:.3f}, "
            f"Hausdorff {self.hausdorff_pitch:.3f} pitch>"
        )


class Prediction(_Sequenced):
    """The fold table's best design, not simulated: prediction.json's content."""

    @property
    def iou(self) -> float:
        return self.report["predicted"]["iou"]

    @property
    def hausdorff_pitch(self) -> float:
        return self.report["predicted"]["hausdorff_pitch"]

    @property
    def rmsd_pitch(self) -> float:
        return self.report["predicted"]["rmsd_pitch"]

    @property
    def entropy_bits(self) -> float:
        return self.report["predicted"]["entropy_bits"]

    @property
    def within_tolerances(self) -> bool:
        return self.report["within_tolerances"]

    @property
    def near_tolerance(self) -> bool:
        return self.report["near_tolerance"]

    @property
    def centers_target(self) -> np.ndarray:
        return np.array(self.report["predicted"]["centers_target"], dtype=np.float64)

    def __repr__(self) -> str:
        return (
            f"<Prediction of {self.report['target']['name']!r}: {self.cells} cells, "
            f"IoU {self.iou:.3f}, Hausdorff {self.hausdorff_pitch:.3f} pitch (not simulated)>"
        )


class Assembly(_Report):
    """Several chains designed (or predicted) for one target, as ``softfold design TARGET
    --chains K`` makes them: the design.json (or prediction.json) of several chains
    (docs/formats.md), every chain's own design in ``chains``, where the assembly lays it, and
    the assembly's verification against the whole target."""

    @property
    def predicted_only(self) -> bool:
        """Whether nothing was simulated: every chain is the fold table's prediction."""
        return "softfold_prediction" in self.report

    @property
    def chains(self) -> List[Dict[str, Any]]:
        """Every chain: its own design (``cells``, ``magnet_force_n``, ``verification``,
        ``fabrication``, ...), its ``shape`` and ``piece``, its ``pose`` (absent in a prediction)
        and where the assembly lays it (``placed``)."""
        return list(self.report["chains"])

    def sequences(self) -> List[Dict[str, Any]]:
        """Every chain's cell sequence as a SEQ.json dict, for ``simulate``."""
        return [_sequence_of(c) for c in self.report["chains"]]

    @property
    def cells(self) -> int:
        """Cells of every chain together."""
        return sum(len(c["cells"]) for c in self.report["chains"])

    @property
    def iou(self) -> float:
        """IoU of every chain's cells, laid as the assembly lays them, with the whole target."""
        return self.report["verification"]["iou"]

    @property
    def hausdorff_pitch(self) -> float:
        """Hausdorff distance of the assembly from the whole target, in cell pitches."""
        return self.report["verification"]["hausdorff_pitch"]

    @property
    def within_tolerances(self) -> bool:
        return self.report["verification"]["within_tolerances"]

    @property
    def success_estimate(self) -> float:
        """The fold table's estimate of the fraction of fabricated copies of the assembly (every
        chain drawn from ``parameters.spread`` on its own) whose union folds within both
        tolerances; every assembly has it."""
        return self.report["robustness"]["estimate"]["within_fraction"]

    @property
    def robustness_fraction(self) -> Optional[float]:
        """Fraction of the simulated fabricated copies of the assembly whose union is within
        both tolerances (None without copies)."""
        simulated = self.report["robustness"].get("simulated")
        return None if simulated is None else simulated["within_fraction"]

    @property
    def warnings(self) -> List[Dict[str, Any]]:
        """The assembly's warnings (each chain's own are in its ``warnings``)."""
        return list(self.report["warnings"])

    @property
    def seed(self) -> int:
        return self.report["seed"]

    def __repr__(self) -> str:
        how = "predicted, not simulated" if self.predicted_only else "verified"
        return (
            f"<Assembly of {self.report['target']['name']!r}: {len(self.report['chains'])} chains, "
            f"{self.cells} cells, IoU {self.iou:.3f}, Hausdorff {self.hausdorff_pitch:.3f} pitch "
            f"({how})>"
        )


def _several(text: str, single: Callable[[str], _Report]) -> Any:
    """The report `text` as an Assembly if it is of several chains, else as `single` reads it."""
    return Assembly(text) if "chains_max" in json.loads(text) else single(text)


class Fold(_Report):
    """A folded sequence: result.json's content and its measurements as numpy arrays."""

    @property
    def centers(self) -> np.ndarray:
        """Cell centres, simulation m, shape (n, 2)."""
        return np.array(self.report["centers"], dtype=np.float64)

    @property
    def turning_deg(self) -> np.ndarray:
        """Signed turning angle at every interior cell, deg (positive = left)."""
        return np.array(self.report["turning_deg"], dtype=np.float64)

    @property
    def alpha_deg(self) -> np.ndarray:
        return np.array(self.report["alpha_deg"], dtype=np.float64)

    @property
    def contact_fraction(self) -> np.ndarray:
        """Contact fraction at every joint (1 = a full quarter circumference in contact)."""
        return np.array(self.report["contact_fraction"], dtype=np.float64)

    @property
    def area_ratio(self) -> np.ndarray:
        return np.array(self.report["area_ratio"], dtype=np.float64)

    @property
    def settled(self) -> bool:
        return self.report["settled"]

    @property
    def steps(self) -> int:
        return self.report["steps"]

    def __repr__(self) -> str:
        return f"<Fold of {len(self.report['centers'])} cells, {self.steps} steps, settled {self.settled}>"


class AssemblyFold(_Report):
    """Every chain of a design (or prediction) of several chains folded from the straight chain,
    as ``softfold simulate design.json --out`` writes it: each chain's fold (``folds``, each a
    Fold with its ``piece``, ``pose`` and ``centers_target`` where the assembly lays it), and the
    union of the chains laid there scored against the whole target (``iou``, ``hausdorff_pitch``,
    ``within_tolerances``; None, with the reason in ``not_scored``, when the design's target
    cannot be loaded again by its name)."""

    @property
    def folds(self) -> List[Fold]:
        """Every chain's fold: its entry of ``chains``, result.json's fields and where it lies."""
        return [Fold(json.dumps(c, indent=2) + "\n") for c in self.report["chains"]]

    @property
    def pieces(self) -> List[str]:
        """What each chain was designed for: a shape, or a piece of one (``SHAPE/K``)."""
        return [c["piece"] for c in self.report["chains"]]

    @property
    def verification(self) -> Optional[Dict[str, Any]]:
        """The assembly's score, as design.json's ``verification``; None when not scored."""
        return self.report.get("verification")

    @property
    def not_scored(self) -> Optional[str]:
        """Why the assembly is not scored; None when it is."""
        return self.report.get("not_scored")

    def _score(self, key: str) -> Any:
        verification = self.verification
        return None if verification is None else verification[key]

    @property
    def iou(self) -> Optional[float]:
        """IoU of every folded chain's cells, laid where the assembly lays them, with the whole
        target."""
        return self._score("iou")

    @property
    def hausdorff_pitch(self) -> Optional[float]:
        """Hausdorff distance of the folded assembly from the whole target, in cell pitches."""
        return self._score("hausdorff_pitch")

    @property
    def within_tolerances(self) -> Optional[bool]:
        return self._score("within_tolerances")

    @property
    def centers_target(self) -> List[np.ndarray]:
        """Each chain's cell centres where the assembly lays it, in the whole target's source
        frame (as design.json's ``placed.centers_target``), shape (n, 2); empty when not
        scored."""
        return [
            np.array(c["centers_target"], dtype=np.float64)
            for c in self.report["chains"]
            if "centers_target" in c
        ]

    @property
    def settled(self) -> bool:
        """Whether every chain settled."""
        return all(c["settled"] for c in self.report["chains"])

    def __repr__(self) -> str:
        chains = self.report["chains"]
        cells = sum(len(c["centers"]) for c in chains)
        score = (
            f"not scored: {self.not_scored}"
            if self.verification is None
            else f"IoU {self.iou:.3f}, Hausdorff {self.hausdorff_pitch:.3f} pitch"
        )
        return f"<AssemblyFold of {len(chains)} chains, {cells} cells, {score}>"


@dataclass(frozen=True)
class Entropy:
    """Curvature entropy of a chain's turning angles (paper Supp. 3)."""

    bits: float
    nats: float
    bin_width_deg: float
    turning_angles_deg: np.ndarray
    #: (bin centre deg, count) of every bin that holds an angle.
    bins: List[Tuple[float, int]]


def design(
    target: Any,
    *,
    cells: Optional[int] = None,
    softness: Optional[str] = None,
    seed: Optional[int] = None,
    robustness: int = 0,
    chains: int = 1,
    config: Optional[Mapping[str, Any]] = None,
    model: Optional[str] = None,
    backend: str = "fast",
    jobs: Optional[int] = None,
    name: Optional[str] = None,
    closed: bool = False,
    progress: Optional[Progress] = None,
) -> Union[Design, Assembly]:
    """Designs a chain of cells that folds into `target`, verified by full simulation.

    target: a built-in name (see ``targets()``), a .png, .svg or .json polyline path, a 2-D boolean
        numpy image (True is the shape, row 0 at the top) or an (n, 2) array of points (y up;
        ``closed=True`` for a loop); ``name`` names an array target in the report.
    cells: most cells the chain may have (default 16, or config's max_cells).
    softness: "continuous" (default) or "presets" (the five fabricable ring thicknesses).
    seed: seed of the search (default 0); the same seed gives the same design.
    robustness: K fabricated copies simulated, drawn from the fabrication spread (config's
        ``spread``: softness per cell, magnet force, release bends, damping), as ``softfold
        design --robustness K``; 0: none (the fold table's estimate is always made).
    chains: the most chains, as ``softfold design --chains K``: 1 (default) designs one chain;
        more may cut the target where one chain cannot fold it, using the fewest that meet both
        tolerances at the target success. A target of several shapes (``"EPFL"``, a picture of
        separate shapes) gets a chain per shape at least. A design of several chains is an Assembly (the paper's cells
        only), whose robustness copies fabricate every chain on its own and score their union.
    config: design parameters (design.json's ``parameters``: any field, the rest default; unknown
        fields are an error); cells, softness and seed override it.
    model: the cells designed for, "paper" (the paper's simulator, default) or "hardware" (the
        twin of the fabricated cells, with its own fold table), as ``softfold design --model``;
        None keeps config's ``sim.model``.
    backend: the verification's integrator, "fast" (default) or "rapier".
    jobs: worker threads (default: all cores); the result does not depend on it.
    progress: called as progress(stage, done, total) while the design runs: "search" in
        generations, "screening" and "verification" in folds (at least every quarter second
        while folds run), then "robustness" in copies; an exception it raises stops the design
        and is raised.

    Returns a Design (an Assembly for several chains) whose ``to_json()`` is the design.json
    ``softfold design`` writes for the same inputs and seed (timing aside). Raises ValueError on
    bad input; Ctrl-C stops the design within a simulation step and raises KeyboardInterrupt.
    """
    text = _softfold.design(
        _target(target, name, closed),
        config=_config(config),
        model=model,
        cells=cells,
        softness=softness,
        seed=seed,
        robustness=robustness,
        chains=chains,
        backend=backend,
        jobs=jobs,
        progress=progress,
    )
    return _several(text, Design)


def predict(
    target: Any,
    *,
    cells: Optional[int] = None,
    softness: Optional[str] = None,
    seed: Optional[int] = None,
    chains: int = 1,
    config: Optional[Mapping[str, Any]] = None,
    model: Optional[str] = None,
    jobs: Optional[int] = None,
    name: Optional[str] = None,
    closed: bool = False,
    progress: Optional[Progress] = None,
) -> Union[Prediction, Assembly]:
    """The fold table's best design of `target` and its verdict, in about a second and without
    simulating (``softfold design --predict-only``); the keywords are ``design``'s. Its
    ``to_json()`` is that command's prediction.json; ``simulate(prediction)`` folds it. Several
    chains (``chains`` above 1, or a target of several shapes) give an Assembly of predictions,
    the command's prediction.json of several chains."""
    text = _softfold.predict(
        _target(target, name, closed),
        config=_config(config),
        model=model,
        cells=cells,
        softness=softness,
        seed=seed,
        chains=chains,
        jobs=jobs,
        progress=progress,
    )
    return _several(text, Prediction)


SequenceLike = Union[str, "os.PathLike[str]", Mapping[str, Any], Design, Prediction, Assembly]


def _sequence_source(sequence: SequenceLike) -> Tuple[str, Optional[str]]:
    """(input name, JSON text or None to read the file at the name)."""
    if isinstance(sequence, (str, os.PathLike)):
        return os.fspath(sequence), None
    if isinstance(sequence, _Sequenced):
        kind = "design" if isinstance(sequence, Design) else "prediction"
        return f"<{kind} of {sequence.report['target']['name']}>", sequence.to_json()
    if isinstance(sequence, Assembly):
        return f"<assembly of {sequence.report['target']['name']}>", sequence.to_json()
    if isinstance(sequence, Mapping):
        return "<sequence>", json.dumps(dict(sequence))
    raise ValueError(
        "a sequence is a SEQ.json, design.json or prediction.json path, a SEQ.json or design.json "
        f"dict, a Design, a Prediction or an Assembly; got {type(sequence).__name__}"
    )


def simulate(
    sequence: SequenceLike,
    *,
    steps: Optional[int] = None,
    membrane_bodies: Optional[int] = None,
    substeps: Optional[int] = None,
    until_settled: bool = False,
    backend: str = "fast",
    jobs: Optional[int] = None,
    progress: Optional[Progress] = None,
) -> Union[Fold, AssemblyFold]:
    """Folds a cell sequence from the straight chain and measures it (``softfold simulate``).

    sequence: a SEQ.json, design.json or prediction.json path, a SEQ.json dict (as
        ``Design.sequence()`` gives), a Design or a Prediction; or a design of several chains:
        an Assembly, its design.json (or prediction.json) as a path or a dict, whose chains are
        all folded, laid where the assembly lays them and scored as one union against the whole
        target, as ``softfold simulate design.json`` does.
    steps, membrane_bodies, substeps, until_settled: override the sequence's ``sim`` (every
        chain's) as the command's --steps, --membrane-bodies, --substeps and --until-settled do.
    backend: "fast" (default) or "rapier".
    jobs: worker threads folding the chains of several at once (default: all cores); a single
        chain folds on one. The result does not depend on it.
    progress: called as progress("fold", step, planned steps) about a hundred times (the steps
        of all chains counted together).

    Returns a Fold (an AssemblyFold for several chains) whose ``to_json()`` is the command's
    result.json for a path (timing aside; its ``input`` names the path, or the object for one
    given in memory). Raises ValueError on bad input or an unstable fold; Ctrl-C interrupts the
    call.
    """
    input_name, text = _sequence_source(sequence)
    result = _softfold.simulate(
        input_name,
        text,
        steps=steps,
        membrane_bodies=membrane_bodies,
        substeps=substeps,
        until_settled=until_settled,
        backend=backend,
        jobs=jobs,
        progress=progress,
    )
    return AssemblyFold(result) if "chains" in json.loads(result) else Fold(result)


def targets() -> Dict[str, str]:
    """The built-in targets: name -> description (``softfold targets``)."""
    return dict(_softfold.targets())


def entropy(
    points: Union[np.ndarray, Design, Prediction, Fold, Any],
    *,
    closed: bool = False,
    bins_deg: float = 5.0,
) -> Entropy:
    """Curvature entropy of cell centres (``softfold entropy``): an (n, 2) array, a Design (its
    verified centres), a Prediction (its predicted ones) or a Fold; bins ``bins_deg`` wide,
    centred on multiples of it."""
    if isinstance(points, (Design, Prediction)):
        points = points.centers_target
    elif isinstance(points, Fold):
        points = points.centers
    array = np.asarray(points, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"points must be an (n, 2) array, got shape {array.shape}")
    bits, nats, angles, bins = _softfold.entropy(array.tolist(), closed=closed, bins_deg=bins_deg)
    return Entropy(bits, nats, bins_deg, np.array(angles, dtype=np.float64), list(bins))
