"""Where a generation's arrays live when several processes share a run (jax.distributed): a host array as the
same global array on every process, and a global result back as one numpy array on each. With one process
both are the identity. The batch evaluation needs them; the run's processes (tt_jax.run.distributed) join,
synchronise and stop together on top of them."""

from __future__ import annotations

import jax
import numpy as np


def multi() -> bool:
    return jax.process_count() > 1


def global_input(x, mesh):
    """A host array that every process holds alike, as a replicated global array on `mesh`."""
    if not multi():
        return x
    from jax.sharding import NamedSharding, PartitionSpec

    x = np.asarray(x)
    return jax.make_array_from_callback(x.shape, NamedSharding(mesh, PartitionSpec()), lambda index: x[index])


def to_host(x) -> np.ndarray:
    """A (possibly sharded over processes) array as a numpy array, whole, on every process."""
    if not multi() or getattr(x, "is_fully_addressable", True):
        return np.asarray(x)
    from jax.experimental import multihost_utils

    return np.asarray(multihost_utils.process_allgather(x, tiled=True))
