"""graph_builder=voronoi: the navigational Voronoi graph of the explored free space.

The GVD skeleton of free space (obstacles = occupied cells and the explored/unexplored
border, inflated; see ``common.gvd``), its largest component (``components: largest``, as
in the paper) or every component with at least ``min_component_length`` metres of
skeleton (``components: all``, the default), short spurs pruned, then
sparsified: junctions and dead ends joined by their chains, resampled every
``node_spacing`` metres (``common.skeleton_graph``). Nodes carry ``pos`` (world metres),
``cell`` (map cell) and ``clearance`` (metres to the nearest obstacle); edges ``length``
(metres of skeleton arc).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from momallm_pipeline.config import StageConfig
from momallm_pipeline.data import MapState, NavGraph
from momallm_pipeline.errors import UserError
from momallm_pipeline.hookspecs import StageImpl, hookimpl


@dataclass
class VoronoiConfig(StageConfig):
    """``obstacle_inflation``: metres every non-free cell is grown by before the skeleton
    (keeps the graph off walls and out of gaps narrower than twice this).
    ``node_spacing``: metres of arc between resampled nodes on a chain.
    ``min_spur_length``: metres; dead-end branches shorter than this that hang off a
    junction are thinning artefacts of jagged walls and are removed.
    ``skeleton``: ``medial_axis`` (ridges of the distance transform: the GVD, with a
    branch into every room corner) or ``thin`` (topological thinning: ~3x faster, fewer
    branches, but it leaves open room interiors without nodes).
    ``components``: ``largest`` keeps only the largest connected piece of the skeleton;
    ``all`` also keeps every piece with at least ``min_component_length`` metres. An open
    door leaf standing in a narrow corridor, or clutter, can cut the explored free space
    in two; with ``largest`` the rooms beyond the cut vanish and their objects are
    forced into rooms they are not in (on the igibson_like house Merom_1, fully explored:
    6 rooms for 12 and 0.49 object-room accuracy with ``largest``, 14 rooms and 0.99 with
    ``all``; ``benchmarks/eval_scene_graph_igibson.py``)."""

    impl: str = "voronoi"
    obstacle_inflation: float = 0.15
    node_spacing: float = 0.6
    min_spur_length: float = 0.3
    skeleton: str = "medial_axis"
    components: str = "all"
    min_component_length: float = 1.5


def build_voronoi_graph(map_state: MapState, obstacle_inflation: float = 0.15,
                        node_spacing: float = 0.6, min_spur_length: float = 0.3,
                        skeleton: str = "medial_axis", components: str = "all",
                        min_component_length: float = 1.5) -> NavGraph:
    """The sparse Voronoi graph of ``map_state`` (empty graph if nothing is traversable)."""
    import networkx as nx

    from momallm_pipeline_plugins.common.gvd import free_space_skeleton
    from momallm_pipeline_plugins.common.skeleton_graph import keep_components, prune_spurs, sparsify

    frame = map_state.frame
    cell = frame.cell_size
    graph = nx.Graph()
    inflation = int(round(obstacle_inflation / cell))
    fs = free_space_skeleton(map_state.occupancy, inflation, skeleton)
    if fs is None or not fs.skeleton.any():
        return NavGraph(graph=graph, frame=frame)
    min_pixels = None if components == "largest" else max(1, int(round(min_component_length / cell)))
    skel = keep_components(fs.skeleton, min_pixels)
    skel = prune_spurs(skel, min_spur_length / cell)
    sg = sparsify(skel, node_spacing / cell)
    offset = np.asarray(fs.offset)
    cells = sg.pixels + offset
    pos = frame.to_world(cells)
    clear = fs.clearance[sg.pixels[:, 0], sg.pixels[:, 1]] * cell
    graph.add_nodes_from(
        (k, {"pos": (float(pos[k, 0]), float(pos[k, 1])), "cell": (int(cells[k, 0]), int(cells[k, 1])),
             "clearance": float(clear[k])})
        for k in range(len(cells)))
    graph.add_edges_from((int(a), int(b), {"length": float(w * cell)})
                         for (a, b), w in zip(sg.edges, sg.lengths))
    return NavGraph(graph=graph, frame=frame)


class VoronoiGraphBuilder:
    """The ``GraphBuilder`` stage: rebuilds the graph from the current map at every step
    (the build is cheap enough that incremental upkeep would buy nothing)."""

    def __init__(self, config, context=None) -> None:
        self.obstacle_inflation = float(config.obstacle_inflation)
        self.node_spacing = float(config.node_spacing)
        self.min_spur_length = float(config.min_spur_length)
        self.skeleton = str(config.skeleton)
        if self.skeleton not in ("medial_axis", "thin"):
            raise UserError(f"graph_builder.skeleton: must be medial_axis|thin, got {self.skeleton!r}")
        self.components = str(config.components)
        if self.components not in ("all", "largest"):
            raise UserError(f"graph_builder.components: must be all|largest, got {self.components!r}")
        self.min_component_length = float(config.min_component_length)
        for name in ("obstacle_inflation", "node_spacing"):
            if getattr(self, name) <= 0:
                raise UserError(f"graph_builder.{name}: must be > 0 metres, got {getattr(self, name)}")
        if self.min_spur_length < 0:
            raise UserError(f"graph_builder.min_spur_length: must be >= 0 metres, got {self.min_spur_length}")

    def build(self, map_state: MapState) -> NavGraph:
        return build_voronoi_graph(map_state, self.obstacle_inflation, self.node_spacing,
                                   self.min_spur_length, self.skeleton, self.components,
                                   self.min_component_length)


@hookimpl
def momallm_graph_builders():
    return [StageImpl(name="voronoi", factory=VoronoiGraphBuilder, schema=VoronoiConfig,
                      description="GVD medial axis of explored free space, sparsified (networkx)")]
