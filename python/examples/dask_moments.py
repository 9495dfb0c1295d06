"""The shape model of a population too large for one process, by mergeable moments on Dask.

Each shard of the population is mapped to its moments (count, mean and scatter of the
control points on one basis) by a worker; the moments are reduced by merging (Chan, Golub
and LeVeque's pairwise update, ``a + b``); the model follows from the merged moments, equal
to the model of the whole population to rounding. Run from the repository root:

    python python/examples/dask_moments.py [SHARDS]

It splits the 6376 worms of data/worms into SHARDS shards (8 by default) on a LocalCluster
of two worker processes, and prints the first eigenvalues beside those of the single-process
model. Moments pickle through their file bytes, so the same map-reduce runs on any cluster
Dask reaches; with Ray it is ``ray.get([remote_moments.remote(s) for s in shards])`` and a
``functools.reduce``, with Spark ``rdd.map(shard_moments).reduce(operator.add)``.
"""

import functools
import operator
import sys
from pathlib import Path

import numpy as np

import splinessm as ssm

ROOT = Path(__file__).resolve().parents[2]
WORMS = ROOT / "data" / "worms" / "worms-6376.bspline.json"


def shards_of(pop, count):
    """The population as `count` shards of arrays: (control points, knots, degree)."""
    control = pop.control_points()
    knots = pop.knots()[0]
    degree = pop.degrees()[0]
    return [(part, knots, degree) for part in np.array_split(control, count)]


def shard_moments(shard):
    """What a worker does: the moments of one shard."""
    control, knots, degree = shard
    return ssm.moments(ssm.curves(control, knots, degree))


def main(count=8):
    from dask.distributed import Client, LocalCluster

    pop = ssm.read(WORMS)
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        with Client(cluster) as client:
            parts = client.gather(client.map(shard_moments, shards_of(pop, count)))
    merged = functools.reduce(operator.add, parts)
    sharded = merged.model(formulation="II")
    whole = ssm.ShapeModel(formulation="II").fit(pop)
    print(f"{merged.count} shapes in {count} shards on 2 worker processes")
    print("eigenvalues, sharded:", sharded.eigenvalues_[:4])
    print("eigenvalues, whole:  ", whole.eigenvalues_[:4])
    worst = np.max(np.abs(sharded.eigenvalues_ - whole.eigenvalues_)) / whole.eigenvalues_[0]
    print(f"largest difference: {worst:.1e} of the first eigenvalue")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 8)
