"""Several processes, one run (jax.distributed): every process runs the same host loop on the same data and
its share of each generation's games; only process 0 touches the run folder.

On one machine: start N copies of the same command with `--coordinator 127.0.0.1:PORT --num-processes N
--process-id I` (CPU collectives over gloo). On a cluster: one process per host, the coordinator's address
reachable by all, the run folder on a filesystem process 0 can write (the others never read or write it:
process 0 sends them the resume state). With one process every function here is the identity. The placement
of a generation's arrays (`global_input`, `to_host`, `multi`) lives below, in tt_jax.placement, where
the batch evaluation uses it; they are importable from here as before.
"""

from __future__ import annotations

import jax
import numpy as np

from tt_jax.placement import global_input, multi, to_host  # noqa: F401  (re-exported: the batch layer's)


def initialize(coordinator: str, num_processes: int, process_id: int, heartbeat_timeout: int = 100) -> None:
    """Join the run's processes; call before any JAX computation. CPU devices talk over gloo (accelerators
    use their own collectives, whatever this setting says). A process whose heartbeats stop for
    `heartbeat_timeout` seconds counts as lost, and the coordination service then stops the others (natively:
    `tt_jax.cli.supervise` turns that into one line)."""
    jax.config.update("jax_cpu_collectives_implementation", "gloo")
    jax.distributed.initialize(coordinator, num_processes=num_processes, process_id=process_id,
                               heartbeat_timeout_seconds=heartbeat_timeout)


def is_writer() -> bool:
    """Whether this process writes the run folder (process 0)."""
    return jax.process_index() == 0


def barrier(name: str) -> None:
    if multi():
        from jax.experimental import multihost_utils

        multihost_utils.sync_global_devices(name)


def from_writer(tree):
    """Process 0's value of `tree` (numpy arrays and numbers), on every process."""
    if not multi():
        return tree
    from jax.experimental import multihost_utils

    return jax.tree.map(np.asarray, multihost_utils.broadcast_one_to_all(tree))


def stop_requested(requested: bool) -> bool:
    """True on every process when any process was asked to stop (Ctrl-C, SIGTERM), so all stop together."""
    if not multi():
        return requested
    from jax.experimental import multihost_utils

    return bool(np.any(multihost_utils.process_allgather(np.asarray(requested))))
