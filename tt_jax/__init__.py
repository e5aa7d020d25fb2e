"""tt-jax: JAX-vectorised co-evolution of turn-taking agents (Iizuka & Ikegami 2004)."""

import os as _os
import sys as _sys


def _use_one_cpu_device_per_core() -> tuple[str, str] | None:
    """On a CPU-only machine the engine splits each generation's games over one XLA host device per core: on
    the project's 2-core machine two devices ran a generation about 1.7x faster than one device with XLA's own
    threading. JAX takes the count (`jax_num_cpu_devices`) only before its backends start, which importing
    `jax` does not do: so this works whether or not `jax` was imported first. The user's own choice wins:
    TT_JAX_CPU_DEVICES=N, XLA_FLAGS=--xla_force_host_platform_device_count=N or jax_num_cpu_devices. Too late
    (a JAX computation ran first), it returns what that costs and the flag that would have avoided it."""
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
            return (f"it uses {jax.local_device_count()} CPU device(s), not the faster {count} (one per core)",
                    f"--xla_force_host_platform_device_count={count}")
    return None



CPU_ISA = "AVX2"  # the instruction set every committed result was computed with (x86-64, with FMA)


def _pin_cpu_instruction_set() -> tuple[str, str] | None:
    """XLA compiles for the CPU it runs on, so one seed and config gave another archive from generation 0 when
    the compiler was held to AVX instead of AVX2 (tests/test_machine_bytes.py): vector width and fused
    multiply-add change the last bits of a game, which chaos then grows. Holding XLA to one instruction set
    (`--xla_cpu_max_isa`) makes every x86-64 CPU that has it compile the same code. The user's choice wins:
    XLA_FLAGS=--xla_cpu_max_isa=..., or TT_JAX_CPU_ISA=native for whatever the CPU has. Like the device count,
    XLA reads the flag only when its CPU backend starts: too late, it returns what that costs and the flag."""
    import platform

    flags = _os.environ.get("XLA_FLAGS", "")
    isa = _os.environ.get("TT_JAX_CPU_ISA", CPU_ISA)
    if "xla_cpu_max_isa" in flags or isa.lower() == "native" or platform.machine().lower() not in ("x86_64", "amd64"):
        return None
    from jax._src import xla_bridge

    if xla_bridge.backends_are_initialized():  # too late: record nothing that is not in effect
        return ("XLA compiles for this CPU's own instruction set and results may differ in the last bits from other "
                "machines'", f"--xla_cpu_max_isa={isa}")
    _os.environ["XLA_FLAGS"] = f"{flags} --xla_cpu_max_isa={isa}".strip()
    return None


def _say_what_came_too_late(*late: tuple[str, str] | None) -> None:
    """One line for everything a JAX computation before the import fixed, and how to avoid it."""
    late = [found for found in late if found]
    if late:
        print(f"tt_jax: JAX started before tt_jax was imported, so {'; and '.join(cost for cost, _ in late)}; import "
              f"tt_jax before any JAX computation or set XLA_FLAGS=\"{' '.join(flag for _, flag in late)}\"",
              file=_sys.stderr)


def cpu_isa() -> str:
    """The instruction set XLA is held to (`native` when it is not), as run.json's computed_on records it."""
    for flag in _os.environ.get("XLA_FLAGS", "").split():
        if flag.startswith("--xla_cpu_max_isa="):
            return flag.split("=", 1)[1]
    return "native"


_say_what_came_too_late(_pin_cpu_instruction_set(), _use_one_cpu_device_per_core())
