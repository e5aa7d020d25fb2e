"""tt-jax: JAX-vectorised co-evolution of turn-taking agents (Iizuka & Ikegami 2004).

Importing tt_jax changes nothing in the process. `tt_jax.reproducible()` sets JAX up as every committed result
was computed, before the first JAX computation: the commands call it first thing (tt_jax.cli.main), `evolve()`
calls it, and a notebook calls it once, first, where it wants the commands' bytes and speed."""

import os as _os
import sys as _sys

CPU_ISA = "AVX2"  # the instruction set every committed result was computed with (x86-64, with FMA)
ISA_ORDER = ("SSE4_2", "AVX", "AVX2", "AVX512")  # XLA's --xla_cpu_max_isa values, narrowest first
# XLA:CPU options that make the games faster without changing a bit of what they compute. Region analysis lets
# copy insertion see that a scan's carried state can be updated in place: fewer copies of the state each step
# (a generation 3-7 % faster on the 2-core machine, in one process; every summary the same bytes).
SPEED_FLAGS = ("--xla_cpu_copy_insertion_use_region_analysis=true",)

_state: dict = {}  # what reproducible() found or set, once per process


def _jax_started() -> bool:
    """Whether JAX's backends have started, by public API only: the CPU device count can change only before."""
    import jax

    current = jax.config.jax_num_cpu_devices
    try:
        jax.config.update("jax_num_cpu_devices", current + 1 if current > 0 else 1)
    except RuntimeError:
        return True
    jax.config.update("jax_num_cpu_devices", current)
    return False


def cpu_best_isa() -> str | None:
    """The widest of ISA_ORDER this CPU has (from /proc/cpuinfo's flags), or None where it cannot tell."""
    try:
        flags = next((line.split(":", 1)[1].split() for line in open("/proc/cpuinfo") if line.startswith("flags")),
                     [])
    except OSError:
        return None
    has = set(flags)
    for isa, needs in (("AVX512", {"avx512f"}), ("AVX2", {"avx2", "fma"}), ("AVX", {"avx"}), ("SSE4_2", {"sse4_2"})):
        if needs <= has:
            return isa
    return None


def _flag_isa(flags: str) -> str | None:
    """The instruction set an --xla_cpu_max_isa among `flags` names, or None."""
    for flag in flags.split():
        if flag.startswith("--xla_cpu_max_isa="):
            return flag.split("=", 1)[1]
    return None


def _wanted_isa(flags: str) -> str | None:
    """The instruction set the flags ask XLA for (the user's own --xla_cpu_max_isa, else tt-jax's unless
    TT_JAX_CPU_ISA=native), or None: XLA's own choice. x86-64 only."""
    import platform

    own = _flag_isa(flags)
    if own is not None:
        return own
    isa = _os.environ.get("TT_JAX_CPU_ISA", CPU_ISA)
    if isa.lower() == "native" or platform.machine().lower() not in ("x86_64", "amd64"):
        return None
    return isa


def reproducible() -> dict:
    """Hold XLA's CPU code to one instruction set and give it one CPU device per core, as every committed result
    was computed; call it before the first JAX computation. Returns what is in effect: {cpu_isa, cpu_devices}.

    - **Instruction set.** XLA compiles for the CPU it runs on, and a game compiled for AVX gave other last bits
      than one for AVX2, which chaos then grows (tests/test_machine_bytes.py): `--xla_cpu_max_isa=AVX2` (or
      TT_JAX_CPU_ISA, or the user's own XLA_FLAGS) makes every x86-64 CPU that has it compile the same code.
      The flag is handed to XLA as its CPU backend starts here, and XLA_FLAGS is then put back as it was, so no
      subprocess inherits it. TT_JAX_CPU_ISA=native lets XLA use all the CPU has.
    - **Speed.** SPEED_FLAGS, XLA options that change no result, unless the user's XLA_FLAGS set them.
    - **Devices.** On a CPU-only machine the engine splits each generation's games over one XLA host device a
      core: on the 2-core machine two devices ran a generation about 1.7x faster than one. The user's choice
      wins: TT_JAX_CPU_DEVICES=N, --xla_force_host_platform_device_count or jax_num_cpu_devices.

    Called again, it returns what the first call set. Too late (JAX had started), it changes nothing and says in
    one line what that costs."""
    if _state:
        return dict(_state["effect"])
    import jax

    flags = _os.environ.get("XLA_FLAGS", "")
    if _jax_started():
        _state["effect"] = dict(cpu_isa=_effective(_flag_isa(flags)), cpu_devices=jax.local_device_count("cpu")
                                if jax.default_backend() == "cpu" else None)
        print("tt_jax: JAX started before tt_jax.reproducible(), so XLA compiles with the flags it started with "
              "and results may differ in the last bits from the committed ones; call tt_jax.reproducible() before "
              "any JAX computation", file=_sys.stderr)
        return dict(_state["effect"])
    if "xla_force_host_platform_device_count" not in flags and jax.config.jax_num_cpu_devices == -1:
        cores = len(_os.sched_getaffinity(0)) if hasattr(_os, "sched_getaffinity") else (_os.cpu_count() or 1)
        jax.config.update("jax_num_cpu_devices", int(_os.environ.get("TT_JAX_CPU_DEVICES") or cores))
    isa = _wanted_isa(flags)
    pinned = flags if isa is None or "xla_cpu_max_isa" in flags else f"{flags} --xla_cpu_max_isa={isa}".strip()
    pinned = " ".join([pinned, *(f for f in SPEED_FLAGS if f.split("=", 1)[0] not in flags)]).strip()  # user's wins
    _os.environ["XLA_FLAGS"] = pinned
    try:
        import jax.numpy as jnp

        jax.jit(lambda x: x + 1)(jnp.zeros(1, jnp.float32)).block_until_ready()  # XLA reads its flags now
    finally:
        if flags:
            _os.environ["XLA_FLAGS"] = flags
        else:
            _os.environ.pop("XLA_FLAGS", None)
    _state["effect"] = dict(cpu_isa=_effective(isa), cpu_devices=jax.local_device_count("cpu"))
    return dict(_state["effect"])


def _effective(isa: str | None) -> str:
    """What XLA compiles for: the pinned set, or the CPU's own widest where that is narrower (a CPU without AVX2
    held to AVX2 compiles for what it has); `native` where nothing is pinned."""
    if isa is None:
        return "native"
    best = cpu_best_isa()
    if best is None or isa not in ISA_ORDER:
        return isa
    return min(isa, best, key=ISA_ORDER.index)


def cpu_isa() -> str:
    """The instruction set XLA compiles for in this process, as run.json's computed_on records it: the set
    reproducible() held it to (narrowed to the CPU's own widest), `native` where none was, and before
    reproducible() ran, the one the flags would give."""
    if _state:
        return _state["effect"]["cpu_isa"]
    flags = _os.environ.get("XLA_FLAGS", "")
    if _jax_started():  # without reproducible(): XLA took whatever the flags held when it started
        return _effective(_flag_isa(flags))
    return _effective(_wanted_isa(flags))
