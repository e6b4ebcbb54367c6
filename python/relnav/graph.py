"""One observation's scene graph out of its padded arrays: as plain NumPy
arrays, or as a torch_geometric HeteroData when that package is importable."""

from __future__ import annotations

import numpy as np


def graph_arrays(obs):
    """The real (unpadded) nodes and edges of one unbatched observation."""
    node_mask = np.asarray(obs["node_mask"], dtype=bool)
    edge_mask = np.asarray(obs["edge_mask"], dtype=bool)
    if node_mask.ndim != 1:
        raise ValueError(f"graph_arrays takes one observation, not a batch (node_mask shape {node_mask.shape})")
    return {
        "node_category": np.asarray(obs["node_category"])[node_mask],
        "node_type": np.asarray(obs["node_type"])[node_mask],
        "node_features": np.asarray(obs["node_features"])[node_mask],
        "edge_index": np.asarray(obs["edge_index"])[:, edge_mask],
        "edge_type": np.asarray(obs["edge_type"])[edge_mask],
    }


def hetero_parts(obs, spec):
    """Per node type: categories, features and the graph-wide node ids; per
    (source type, relation, target type): the edge index in per-type ids. The
    pieces of a HeteroData, without torch."""
    g = graph_arrays(obs)
    node_types, relations = spec["node_types"], spec["relations"]
    local = np.full(len(g["node_type"]), -1, dtype=np.int64)
    nodes = {}
    for t, name in enumerate(node_types):
        ids = np.flatnonzero(g["node_type"] == t)
        if ids.size == 0:
            continue
        local[ids] = np.arange(ids.size)
        nodes[name] = {"category": g["node_category"][ids], "x": g["node_features"][ids], "node_id": ids}
    edges = {}
    src, dst = g["edge_index"]
    for e in range(len(g["edge_type"])):
        key = (node_types[g["node_type"][src[e]]], relations[g["edge_type"][e]], node_types[g["node_type"][dst[e]]])
        edges.setdefault(key, []).append((local[src[e]], local[dst[e]]))
    edges = {k: np.asarray(v, dtype=np.int64).T.reshape(2, -1) for k, v in edges.items()}
    return nodes, edges


def to_hetero_data(obs, spec):
    """A torch_geometric.data.HeteroData of one observation's graph: node
    stores by type name ('room', 'plane', 'object') with x (position, size),
    category and node_id; edge stores by (type, relation, type)."""
    try:
        import torch
        from torch_geometric.data import HeteroData
    except ImportError as e:
        raise ImportError(f"to_hetero_data needs torch and torch_geometric ({e}); "
                          "relnav.graph_arrays gives the same graph as NumPy arrays") from e
    nodes, edges = hetero_parts(obs, spec)
    data = HeteroData()
    for name, n in nodes.items():
        data[name].x = torch.from_numpy(np.ascontiguousarray(n["x"]))
        data[name].category = torch.from_numpy(n["category"])
        data[name].node_id = torch.from_numpy(n["node_id"])
    for key, index in edges.items():
        data[key].edge_index = torch.from_numpy(np.ascontiguousarray(index))
    return data
