"""Mergeable moments from Python: shards merged equal the whole population's model, in one
process and mapped over a Dask LocalCluster of two worker processes."""

import functools
import operator
import pickle
import sys
from pathlib import Path

import numpy as np
import pytest

import splinessm as ssm

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "python" / "examples"))

import dask_moments  # noqa: E402  (the documented example, run by this test)

WORMS = ROOT / "data" / "worms" / "worms-200.bspline.json"


def same_model(a, b, tol=1e-12):
    top = b.eigenvalues_[0]
    assert a.eigenvalues_.shape == b.eigenvalues_.shape
    assert np.max(np.abs(a.eigenvalues_ - b.eigenvalues_)) <= tol * top
    ma, mb = a.mean_.control_points(), b.mean_.control_points()
    assert np.max(np.abs(ma - mb)) <= tol * np.max(np.abs(mb))


@pytest.fixture(scope="module")
def worms():
    return ssm.read(WORMS)


@pytest.mark.parametrize("formulation", ["I", "II"])
def test_eight_shards_merged_give_the_model_of_the_whole(worms, formulation):
    parts = [dask_moments.shard_moments(s) for s in dask_moments.shards_of(worms, 8)]
    merged = functools.reduce(operator.add, parts)
    assert merged.count == len(worms)
    whole = ssm.ShapeModel(formulation=formulation).fit(worms)
    same_model(merged.model(formulation=formulation), whole)
    # The merge is a union: any order, and a.merge(b) is a + b.
    other = parts[3].merge(functools.reduce(operator.add, parts[:3] + parts[4:]))
    same_model(other.model(formulation=formulation), whole)


def test_moments_pickle_save_and_refuse_what_they_cannot_hold(worms, tmp_path):
    m = ssm.moments(worms)
    again = pickle.loads(pickle.dumps(m))
    assert again.to_bytes() == m.to_bytes()
    m.save(tmp_path / "w.moments")
    assert ssm.Moments.load(tmp_path / "w.moments").to_bytes() == m.to_bytes()
    points = ssm.points(np.zeros((3, 4, 2)))
    with pytest.raises(ssm.Error, match="not of points"):
        ssm.moments(points)
    with pytest.raises(TypeError):
        ssm.moments(42)
    with pytest.raises(ssm.Error):
        ssm.Moments.from_bytes(b"not a moments file")


def test_a_dask_local_cluster_of_two_processes_maps_and_merges_the_shards(worms):
    from dask.distributed import Client, LocalCluster

    shards = dask_moments.shards_of(worms, 8)
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with Client(cluster) as client:
            assert len(client.scheduler_info()["workers"]) == 2
            parts = client.gather(client.map(dask_moments.shard_moments, shards))
    merged = functools.reduce(operator.add, parts)
    assert merged.count == len(worms)
    for formulation in ["I", "II"]:
        whole = ssm.ShapeModel(formulation=formulation).fit(worms)
        same_model(merged.model(formulation=formulation), whole)
