"""ksurv: plan paths for expendable robots through random traps, maximising k-survivability.

Errors: bad input raises ``ValueError`` whose message is the one ``ksurv`` (the CLI) prints
after ``error:``, of the form ``FILE: FIELD: what is wrong``. Problem files name themselves;
problems built in code are ``<code>`` (or ``label=``); options of ``plan`` and ``evaluate`` are
``<options>`` (named by their Python argument); paths given to ``evaluate`` are ``<paths>``.
A problem or map file that does not exist raises ``FileNotFoundError`` (a subclass of
``OSError``; other unreadable files raise ``OSError``), with the CLI's message (as the exception's
only argument, so ``str(e)`` is that message and ``e.filename`` is ``None``). Numbers and
vertices of the wrong kind (a negative count, ``2.5`` robots, a string start) raise
``ValueError`` too; a string option (``generate``, ``method``, ...) that is not a string raises
``TypeError``. Planning, evaluating, sampling, loading and rendering release the GIL (threads run
them in parallel); Ctrl-C (``KeyboardInterrupt``) interrupts a plan or an evaluation at once.

``Problem``, ``Plan`` and ``Evaluation`` are values: they pickle and copy (so they travel to
``multiprocessing`` and ``ProcessPoolExecutor`` workers) and come back with the same figures. A
problem pickles as the call that made it, with copies of its arrays; one read from a file
pickles as that file's absolute path, which the other process must be able to read. Plans and
evaluations compare with ``==`` (equal problems, the same paths and figures), so a pickled plan
equals its original. Problems compare by value (map, traps, robots, ``k``, defence block and node
labels; their labels aside) and hash consistently.

``Problem.defend`` solves the reverse problem of ``ksurv defend``: where to place at most
``budget`` hazards so that the team's best Survive_k is as low as possible; its ``Defence`` holds
the JSON ``ksurv defend`` prints, the defended problem and the attacker's plan on it.
"""

import os
from typing import (
    Any,
    Callable,
    Dict,
    Hashable,
    List,
    Literal,
    Mapping,
    Optional,
    Sequence,
    Tuple,
    Union,
    final,
    overload,
)

import numpy as np
import numpy.typing as npt

__all__ = ["__version__", "Problem", "Plan", "Evaluation", "Defence", "evaluate", "_restore"]

__version__: str

_Vertex = Union[int, Tuple[int, int], Tuple[float, float], Sequence[float]]
_PathLike = Union[str, "os.PathLike[str]"]
_Path = Union[Sequence[int], Sequence[Sequence[float]], npt.ArrayLike]
_Counts = npt.NDArray[np.unsignedinteger[Any]]
_Generate = str  # "penalty" | "random-tree" | "k-shortest"
_Select = str  # "first-n" | "random" | "remote-clique" | "remote-edge" | "remote-pseudoforest" | "survivability"
_Search = str  # "auto" | "greedy" | "double-oracle" | "exhaustive"

@final
class Problem:
    """A kSP instance: map, trap model, robots and k (immutable)."""

    @staticmethod
    def from_file(path: _PathLike, k: Optional[int] = None) -> "Problem":
        """Reads a problem file (as ``ksurv plan PROBLEM``); ``k`` overrides the file's k."""
    @staticmethod
    def grid(
        occupancy: npt.ArrayLike,
        start: _Vertex,
        goal: _Vertex,
        robots: int = 5,
        k: int = 1,
        radius: Optional[float] = None,
        p: Optional[float] = None,
        neighborhood: int = 4,
        *,
        model: str = "disc",
        lethality: Optional[Dict[str, Any]] = None,
        risk: Optional[npt.ArrayLike] = None,
        label: Optional[str] = None,
        threshold: Optional[float] = None,
    ) -> "Problem":
        """A grid map from a 2-D numpy array of bools or integers (``True`` or non-zero =
        blocked, so a uint8 image or a 0/1 mask works as it is; indexed ``[y, x]``).

        ``start`` and ``goal`` are cells ``(x, y)`` (or vertex ids); ``robots`` robots all go
        from ``start`` to ``goal``. Traps: ``model="disc"`` (a disc of ``radius`` cells about
        every free cell, each present with probability ``p``) or ``"variable-disc"``
        (``radius`` is the mean radius). ``neighborhood`` is 4 or 8. The defaults are those of
        ``ksurv plan --map`` (``radius`` 5 and ``p`` 0.004 when left out).

        Soft hazards: ``lethality`` (a profile dict such as
        ``{"profile": "linear", "radius": 4, "peak": 0.8}``; profiles ``step``, ``linear``,
        ``exponential`` with ``scale``, ``table`` with ``distances`` and ``values``) makes every
        free cell the centre of a hazard of presence ``p`` with that profile, in place of
        ``radius``. ``risk`` (a float array of the occupancy's shape, presence probabilities
        per cell, obstacles included) makes each cell of positive value a hazard with the
        ``lethality`` profile, in place of ``radius`` and ``p``.

        ``threshold``: cells whose value is greater than it are blocked, and ``occupancy`` may
        then hold floats (occupancy probabilities, grey levels; NaN is refused). Without it,
        bools or integers only (non-zero = blocked).
        """
    @staticmethod
    def graph(
        vertices: npt.ArrayLike,
        edges: npt.ArrayLike,
        start: _Vertex,
        goal: _Vertex,
        robots: int = 5,
        k: int = 1,
        radius: Optional[float] = None,
        p: float = 0.004,
        *,
        model: str = "disc",
        lethality: Optional[Dict[str, Any]] = None,
        label: Optional[str] = None,
    ) -> "Problem":
        """An explicit graph: ``vertices`` ``(N, 2)`` coordinates, ``edges`` ``(M, 2)`` vertex
        ids (length: the distance of the endpoints) or ``(M, 3)`` with lengths. ``start`` and
        ``goal`` are vertex ids, or points ``(x, y)`` (their nearest vertex)."""
    @staticmethod
    def from_networkx(
        G: Any,
        start: Hashable,
        goal: Hashable,
        *,
        pos: Union[str, Mapping[Any, Any]] = "pos",
        weight: Union[str, Callable[[Any, Any, Dict[Any, Any]], Optional[float]], None] = "weight",
        robots: int = 5,
        k: int = 1,
        radius: Optional[float] = None,
        p: float = 0.004,
        model: str = "disc",
        lethality: Optional[Dict[str, Any]] = None,
        label: Optional[str] = None,
    ) -> "Problem":
        """An explicit graph from an undirected networkx graph: vertex ``i`` is the ``i``-th
        node of ``G.nodes`` (any hashable labels; ``node_labels`` lists them, ``Plan.node_paths``
        gives paths as nodes). ``start``/``goal`` are nodes; ``pos`` is the node attribute of
        ``(x, y)`` or a mapping ``{node: (x, y)}``; ``weight`` the edge attribute of the length
        (missing: the distance), a callable ``weight(u, v, data)``, or ``None``. A ``G`` that
        is not a networkx graph raises ``TypeError`` (networkx is never imported)."""
    @staticmethod
    def from_rustworkx(
        G: Any,
        start: int,
        goal: int,
        *,
        pos: Union[str, Mapping[int, Any], Callable[[Any], Any]] = "pos",
        weight: Union[str, Callable[[Any], Optional[float]], None] = "weight",
        robots: int = 5,
        k: int = 1,
        radius: Optional[float] = None,
        p: float = 0.004,
        model: str = "disc",
        lethality: Optional[Dict[str, Any]] = None,
        label: Optional[str] = None,
    ) -> "Problem":
        """An explicit graph from a rustworkx ``PyGraph``: vertex ``i`` is the ``i``-th of
        ``G.node_indices()`` (the labels). ``pos``: the key of ``(x, y)`` in each node payload
        (a dict), a mapping ``{index: (x, y)}`` or a callable ``pos(payload)``; ``weight``: the
        key of the length in each edge payload (a dict; else the distance), a callable
        ``weight(payload)``, or ``None``."""
    @property
    def node_labels(self) -> Optional[List[Any]]:
        """The node of each vertex id (``from_networkx``, ``from_rustworkx``), else ``None``."""
    @property
    def n(self) -> int:
        """Number of robots."""
    @property
    def k(self) -> int:
        """The survivability parameter."""
    @property
    def label(self) -> str:
        """The problem's name in error messages: its file, or ``<code>``."""
    @property
    def num_vertices(self) -> int: ...
    @property
    def num_edges(self) -> int: ...
    @property
    def grid_size(self) -> Optional[Tuple[int, int]]:
        """``(width, height)`` of a grid map, else ``None``."""
    @property
    def vertices(self) -> npt.NDArray[Any]:
        """Every vertex in the map's notation, ``(V, 2)`` by vertex id: int64 cells ``(x, y)``
        on grid maps, float64 coordinates elsewhere (as ``Plan.paths``)."""
    @property
    def coords(self) -> npt.NDArray[np.float64]:
        """Every vertex's coordinates, float64 ``(V, 2)`` by vertex id (world metres on ROS
        grids, ``[lon, lat]`` on OSM maps, cells on other grids)."""
    @property
    def occupancy(self) -> Optional[npt.NDArray[np.bool_]]:
        """A grid's occupancy, bool ``[y, x]`` with ``True`` = blocked (as ``Problem.grid``
        takes it); ``None`` for other maps."""
    @property
    def robots(self) -> List[Tuple[int, int]]:
        """Each robot's ``(start, goal)`` vertex ids."""
    def path(self, vertices: _Path) -> List[int]:
        """A path given by cells, points or ids, as vertex ids."""
    def __eq__(self, value: object, /) -> bool:
        """The same map, traps, robots, k, defence block and node labels (labels aside)."""
    def __hash__(self) -> int: ...
    def __copy__(self) -> "Problem": ...
    def __deepcopy__(self, memo: Any, /) -> "Problem": ...
    def defend(
        self,
        budget: Optional[int] = None,
        sites: Union[str, Sequence[_Vertex], npt.ArrayLike, None] = None,
        p: Optional[float] = None,
        lethality: Optional[Dict[str, Any]] = None,
        *,
        k: Optional[int] = None,
        seed: int = 1,
        time_limit: Optional[float] = None,
        attacker_time_limit: Optional[float] = None,
        node_limit: Optional[int] = None,
        replan: int = 4,
        search: _Search = "auto",
    ) -> "Defence":
        """Places at most ``budget`` hazards (presence ``p``, profile ``lethality``) at
        ``sites`` (``"all"`` or vertices) so that the attacker's best Survive_k is as low as
        possible, as ``ksurv defend`` does; the problem file's ``defence`` block gives the
        fields left out. The attacker is ``Problem.plan(seed=seed)`` on the defended problem.
        """
    def plan(
        self,
        k: Optional[int] = None,
        seed: int = 1,
        candidates: int = 100,
        local_maxima: int = 3,
        generate: _Generate = "penalty",
        select: _Select = "first-n",
        improve: str = "joint",
        method: str = "heuristic",
        time_limit: Optional[float] = None,
        *,
        penalty_factor: float = 2.0,
        window: int = 24,
        max_routes: int = 12,
        node_limit: Optional[int] = None,
    ) -> "Plan":
        """Plans one path per robot maximising Survive_k, as ``ksurv plan`` does with the
        same options: the same problem and seed give the same plan, bit for bit.

        ``method="heuristic"`` is the paper's Algorithm 1 (``improve="joint"`` or
        ``"paper"``); ``method="exact"`` is the complete search seeded with the heuristic
        plan (at most 12 robots; ``node_limit`` and ``time_limit`` stop it with a proven
        ``upper_bound``). ``time_limit`` (seconds) returns the best plan found so far.
        ``k`` overrides the problem's k.
        """
    def sample(
        self, paths: Union["Plan", "Evaluation", Sequence[_Path]], seed: int = 1
    ) -> Dict[str, Any]:
        """One realisation of the traps (the one ``Plan.svg(traps_seed=seed)`` draws) and each
        robot's fate: ``{"seed", "traps", "arrived", "destroyed", "survivors"}``, each trap
        ``{"at": (x, y), "radius": r}`` (discs, in the map's notation) or ``{"vertices": [...],
        "ids": [...]}``."""
    @overload
    def evaluate(
        self,
        paths: Sequence[_Path],
        k: Optional[int] = None,
        method: str = "exact",
        samples: Optional[int] = None,
        seed: Optional[int] = None,
        *,
        return_samples: Literal[False] = False,
    ) -> "Evaluation":
        """``ksurv.evaluate(self, paths, ...)``."""
    @overload
    def evaluate(
        self,
        paths: Sequence[_Path],
        k: Optional[int] = None,
        method: str = "exact",
        samples: Optional[int] = None,
        seed: Optional[int] = None,
        *,
        return_samples: Literal[True],
    ) -> Tuple["Evaluation", _Counts]:
        """``ksurv.evaluate(self, paths, ..., return_samples=True)``."""

@final
class Plan:
    """One path per robot, its exact survivor distribution and the planner's report."""

    @property
    def survivability(self) -> float:
        """Survive_k: the probability that at least k robots arrive."""
    @property
    def distribution(self) -> List[float]:
        """``distribution[j]``: the probability that exactly j robots arrive (j = 0..n)."""
    @property
    def paths(self) -> List[npt.NDArray[np.generic]]:
        """Each path as an ``(L, 2)`` array: cells ``(x, y)`` (int64) on grid maps, map
        coordinates (float64: graph coordinates, or ``[lon, lat]`` on OSM maps) otherwise."""
    @property
    def vertices(self) -> List[List[int]]:
        """Each path as vertex ids."""
    @property
    def node_paths(self) -> List[List[Any]]:
        """Each path as node labels (``Problem.from_networkx``/``from_rustworkx``), else ids."""
    @property
    def coords(self) -> List[List[Tuple[float, float]]]:
        """Each path in map notation, as the JSON's ``coords`` (world metres on ROS maps)."""
    @property
    def survival(self) -> List[float]:
        """Pr(P_i): the probability that each path alone is not blocked."""
    @property
    def lengths(self) -> List[float]: ...
    @property
    def optimal(self) -> bool:
        """True only when the complete search proved the plan optimal."""
    @property
    def upper_bound(self) -> Optional[float]:
        """The complete search's proven bound on the optimum; None for the heuristic."""
    @property
    def k(self) -> int: ...
    @property
    def n(self) -> int: ...
    @property
    def exact(self) -> bool: ...
    @property
    def evaluator(self) -> str: ...
    @property
    def phases(self) -> List[dict]:
        """The planner's phases: ``{"name", "ms", "survivability"}``."""
    @property
    def stopped_early(self) -> bool:
        """Did ``time_limit`` cut the plan short?"""
    def to_json(self) -> str:
        """The plan as ``ksurv plan`` writes it (only the phases' ``ms`` differ between runs)."""
    def to_dict(self) -> Dict[str, Any]:
        """``json.loads(to_json())``."""
    def __eq__(self, value: object, /) -> bool:
        """Plans of equal problems with the same paths and figures (timings aside)."""
    @property
    def problem(self) -> Problem:
        """The problem planned (for a defence's plan, the defended problem)."""
    def svg(self, traps_seed: int = 1) -> str:
        """The picture of ``ksurv plan --svg`` as text."""
    def render_svg(self, path: _PathLike, traps_seed: int = 1) -> None:
        """Writes the picture of ``ksurv plan --svg PATH`` (same bytes)."""
    @overload
    def render_png(self, path: _PathLike, traps_seed: int = 1) -> None:
        """Writes the picture of ``ksurv plan --png PATH`` (same bytes)."""
    @overload
    def render_png(self, path: None = None, traps_seed: int = 1) -> bytes:
        """The picture of ``ksurv plan --png`` as PNG bytes, when no path is given."""
    def _repr_svg_(self) -> str:
        """The picture Jupyter shows: the SVG of ``svg()``."""
    @overload
    def evaluate(
        self,
        k: Optional[int] = None,
        method: str = "exact",
        samples: Optional[int] = None,
        seed: Optional[int] = None,
        *,
        return_samples: Literal[False] = False,
    ) -> "Evaluation":
        """Evaluates the plan's paths again, e.g. by Monte Carlo."""
    @overload
    def evaluate(
        self,
        k: Optional[int] = None,
        method: str = "exact",
        samples: Optional[int] = None,
        seed: Optional[int] = None,
        *,
        return_samples: Literal[True],
    ) -> Tuple["Evaluation", _Counts]:
        """The Monte Carlo evaluation and each sample's survivor count."""

@final
class Evaluation:
    """The survivor distribution of given paths (``ksurv eval``)."""

    @property
    def survivability(self) -> float: ...
    @property
    def distribution(self) -> List[float]: ...
    @property
    def survival(self) -> List[float]:
        """Pr(P_i) of each path alone (exact for every method)."""
    @property
    def confidence_interval(self) -> Optional[Tuple[float, float]]:
        """Monte Carlo: the 95% Wilson interval of Survive_k; else None."""
    @property
    def exact(self) -> bool: ...
    @property
    def evaluator(self) -> str: ...
    @property
    def k(self) -> int: ...
    @property
    def n(self) -> int: ...
    @property
    def paths(self) -> List[npt.NDArray[np.generic]]: ...
    @property
    def vertices(self) -> List[List[int]]: ...
    @property
    def node_paths(self) -> List[List[Any]]:
        """The paths as node labels, as ``Plan.node_paths``."""
    def to_json(self) -> str:
        """The evaluation as ``ksurv eval`` writes it."""
    def to_dict(self) -> Dict[str, Any]:
        """``json.loads(to_json())``."""
    def __eq__(self, value: object, /) -> bool:
        """Evaluations of equal problems with the same paths and figures."""
    @property
    def problem(self) -> Problem:
        """The problem of the paths."""

@final
class Defence:
    """The result of ``Problem.defend``: the chosen sites, the defended problem and the
    attacker's plan on it, with the JSON ``ksurv defend`` prints."""

    @property
    def budget(self) -> int:
        """The budget asked for."""
    @property
    def sites(self) -> List[Any]:
        """The chosen sites in the map's notation, ascending by vertex id."""
    @property
    def vertices(self) -> List[int]:
        """The chosen sites as vertex ids."""
    @property
    def attacker_survivability(self) -> float:
        """The attacker's Survive_k against the defence."""
    @property
    def attacker_upper_bound(self) -> Optional[float]:
        """The complete search's proven bound on the attacker's optimum, or ``None``."""
    @property
    def undefended_survivability(self) -> float:
        """The attacker's Survive_k without the defence."""
    @property
    def optimal(self) -> bool:
        """Are the placement and the attacker's answer both proven optimal?"""
    @property
    def stopped_early(self) -> bool:
        """Did ``time_limit`` cut the search short?"""
    @property
    def baselines(self) -> Dict[str, Dict[str, Any]]:
        """``{"random", "shortest-path", "plan-routes"}``, judged by the same attacker."""
    @property
    def problem(self) -> Problem:
        """The defended problem."""
    @property
    def plan(self) -> Plan:
        """The attacker's plan on the defended problem."""
    def to_json(self) -> str:
        """The defence as ``ksurv defend`` prints it (only the phases' ``ms`` differ)."""
    def to_dict(self) -> Dict[str, Any]:
        """``json.loads(to_json())``."""
    def __eq__(self, value: object, /) -> bool:
        """Equal defended problems, attacker paths and figures (timings aside)."""

@overload
def evaluate(
    problem: Problem,
    paths: Sequence[_Path],
    k: Optional[int] = None,
    method: str = "exact",
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    *,
    return_samples: Literal[False] = False,
) -> Evaluation:
    """The survivor distribution of one path per robot, as ``ksurv eval`` computes it.

    ``paths``: what ``Plan.paths`` gives (``(L, 2)`` cells on grids, coordinates otherwise) or
    lists of vertex ids. ``method``: ``"exact"`` (falls back to Monte Carlo, flagged
    ``exact=False``, past its limits), ``"inclusion-exclusion"`` (the paper's formula) or
    ``"monte-carlo"`` (``samples``, default 100000, and ``seed``, default 1; adds
    ``confidence_interval``). ``k`` overrides the problem's k. The evaluation runs on a worker
    thread without the GIL; Ctrl-C interrupts it (a Monte Carlo estimate within a chunk).
    """

@overload
def evaluate(
    problem: Problem,
    paths: Sequence[_Path],
    k: Optional[int] = None,
    method: str = "exact",
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    *,
    return_samples: Literal[True],
) -> Tuple[Evaluation, _Counts]:
    """With ``return_samples=True`` (Monte Carlo): also each sample's survivor count, a 1-D
    array of ``samples`` counts (uint8 up to 255 robots, uint16 up to 65535, else uint32), the
    samples the estimate counts (``np.bincount(counts) / samples == distribution``); at most
    10^8 samples."""

def _restore(kind: str, problem: Problem, paths: List[List[int]], report: str) -> Any:
    """Rebuilds a pickled ``Plan``, ``Evaluation`` or ``Defence`` (``kind`` ``"plan"``,
    ``"evaluation"`` or ``"defence"``)."""
