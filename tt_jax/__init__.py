"""tt-jax: JAX-vectorised co-evolution of turn-taking agents (Iizuka & Ikegami 2004)."""

import os as _os
import sys as _sys


def _use_one_cpu_device_per_core() -> None:
    """On a CPU-only machine the engine splits each generation's games over one XLA host device per core: on
    the project's 2-core machine two devices ran a generation about 1.7x faster than one device with XLA's own
    threading. JAX takes the count (`jax_num_cpu_devices`) only before its backends start, which importing
    `jax` does not do: so this works whether or not `jax` was imported first. The user's own choice wins:
    TT_JAX_CPU_DEVICES=N, XLA_FLAGS=--xla_force_host_platform_device_count=N or jax_num_cpu_devices."""
    if "xla_force_host_platform_device_count" in _os.environ.get("XLA_FLAGS", ""):
        return
    import jax

    if jax.config.jax_num_cpu_devices != -1:
        return
    cores = len(_os.sched_getaffinity(0)) if hasattr(_os, "sched_getaffinity") else (_os.cpu_count() or 1)
    count = int(_os.environ.get("TT_JAX_CPU_DEVICES") or cores)
    try:
        jax.config.update("jax_num_cpu_devices", count)
    except RuntimeError:  # a JAX computation ran before tt_jax was imported: the backends are fixed now
        if count > 1 and jax.default_backend() == "cpu" and jax.local_device_count() < count:
            print(f"tt_jax: JAX started before tt_jax was imported and uses {jax.local_device_count()} CPU device(s);"
                  f" for the faster setting of {count} (one per core), import tt_jax before any JAX computation or "
                  f"set XLA_FLAGS=--xla_force_host_platform_device_count={count}", file=_sys.stderr)


_use_one_cpu_device_per_core()
