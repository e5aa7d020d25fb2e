"""tt-jax: JAX-vectorised co-evolution of turn-taking agents (Iizuka & Ikegami 2004)."""

import os as _os
import sys as _sys

# On a CPU-only machine the engine splits each generation's games over one XLA host device per core: measured
# on a 2-core machine, two devices ran the Runge-Kutta games 1.3x (N=1,350 agents) to 1.5x (N=2,700) faster
# than one device with XLA's own threading. The flag only adds CPU devices and must be set before JAX starts,
# so it is set only when JAX is not imported yet and the user has not chosen a count (TT_JAX_CPU_DEVICES=1
# keeps a single device).
if "jax" not in _sys.modules and "xla_force_host_platform_device_count" not in _os.environ.get("XLA_FLAGS", ""):
    _count = _os.environ.get("TT_JAX_CPU_DEVICES") or str(len(_os.sched_getaffinity(0)) if hasattr(_os, "sched_getaffinity") else _os.cpu_count())
    _os.environ["XLA_FLAGS"] = f"{_os.environ.get('XLA_FLAGS', '')} --xla_force_host_platform_device_count={_count}".strip()
