"""relnav.graph_arrays / hetero_parts / to_hetero_data."""

import sys
import types

import numpy as np
import pytest

import relnav


def test_graph_arrays_drop_the_padding(env2d):
    obs, _ = env2d.reset(seed=8)
    g = relnav.graph_arrays(obs)
    n = int(obs["node_mask"].sum())
    assert g["node_category"].shape == (n,) and g["node_features"].shape == (n, 6)
    assert g["edge_index"].shape[0] == 2 and g["edge_index"].shape[1] == int(obs["edge_mask"].sum())
    assert g["node_type"][0] == env2d.spec_info["node_types"].index("room")
    with pytest.raises(ValueError):
        relnav.graph_arrays({k: v[None] for k, v in obs.items()})


def test_hetero_parts_split_by_type_and_relation(env2d):
    obs, _ = env2d.reset(seed=8)
    spec = env2d.spec_info
    nodes, edges = relnav.hetero_parts(obs, spec)
    g = relnav.graph_arrays(obs)
    assert sum(len(n["node_id"]) for n in nodes.values()) == len(g["node_type"])
    assert sum(e.shape[1] for e in edges.values()) == len(g["edge_type"])
    assert len(nodes["room"]["node_id"]) == 1 and len(nodes["plane"]["node_id"]) == 2
    assert edges[("room", "contains", "plane")].shape == (2, 2)
    # every edge maps back to its graph-wide ends
    wanted = {(int(s), int(d), spec["relations"][t]) for s, d, t in zip(*g["edge_index"], g["edge_type"])}
    got = set()
    for (st, rel, dt), index in edges.items():
        for s, d in index.T:
            got.add((int(nodes[st]["node_id"][s]), int(nodes[dt]["node_id"][d]), rel))
    assert got == wanted


def test_to_hetero_data_fills_a_hetero_data(env2d, monkeypatch):
    """With a stand-in torch_geometric (Debian has none): the stores it fills."""
    torch = pytest.importorskip("torch")

    class Store(dict):
        __getattr__ = dict.__getitem__

        def __setattr__(self, k, v):
            self[k] = v

    class HeteroData(dict):
        def __missing__(self, key):
            self[key] = Store()
            return self[key]

    fake = types.ModuleType("torch_geometric")
    fake.data = types.ModuleType("torch_geometric.data")
    fake.data.HeteroData = HeteroData
    monkeypatch.setitem(sys.modules, "torch_geometric", fake)
    monkeypatch.setitem(sys.modules, "torch_geometric.data", fake.data)
    obs, _ = env2d.reset(seed=8)
    data = relnav.to_hetero_data(obs, env2d.spec_info)
    assert data["plane"]["x"].shape == (2, 6) and data["plane"]["x"].dtype == torch.float32
    assert data[("object", "above", "plane")]["edge_index"].dtype == torch.int64 or \
        data[("object", "below", "plane")]["edge_index"].dtype == torch.int64


def test_to_hetero_data_names_what_is_missing(env2d, monkeypatch):
    monkeypatch.setitem(sys.modules, "torch_geometric", None)
    obs, _ = env2d.reset(seed=1)
    with pytest.raises(ImportError, match="torch_geometric"):
        relnav.to_hetero_data(obs, env2d.spec_info)
