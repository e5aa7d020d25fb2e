#!/usr/bin/env bash
# The engine on a GPU against the same machine's CPU, in one call of a few minutes (benchmarks/accelerator.py has
# the list). On a machine that can reach pip and has an NVIDIA driver, it installs JAX's CUDA wheels for the
# driver (the cuda12 or cuda13 extra) unless JAX sees a GPU already; a lent device machine, which has JAX with
# CUDA installed and cannot reach pip, skips the install:
#     bash benchmarks/accelerator.sh            # writes tt_jax/data/benchmarks/accelerator_<device>.json
# Without a GPU it says so in one line and measures nothing. Where $OUT is set (a lent device, whose files come
# back only from $OUT), the JSON is copied there.
set -euo pipefail
cd "$(dirname "$0")/.."
export PYTHONPATH="$PWD${PYTHONPATH:+:$PYTHONPATH}"
if ! command -v nvidia-smi > /dev/null 2>&1; then
    echo "accelerator.sh: no GPU found (no nvidia-smi on this machine); nothing measured"
    exit 0
fi
sees_gpu() { python -c "import jax, sys; sys.exit(0 if jax.default_backend() == 'gpu' else 1)" 2> /dev/null; }
if ! sees_gpu; then
    cuda=$(nvidia-smi | sed -n 's/.*CUDA Version: \([0-9]*\).*/\1/p' | head -1)
    extra=$([ "${cuda:-12}" -ge 13 ] && echo cuda13 || echo cuda12)
    echo "accelerator.sh: the driver speaks CUDA ${cuda:-unknown}: pip install -e '.[$extra]'"
    pip install -q -e ".[$extra]"
fi
python -c "import jax; print('devices:', jax.devices())"
python benchmarks/accelerator.py "$@"
if [ -n "${OUT:-}" ]; then cp tt_jax/data/benchmarks/accelerator_*.json "$OUT"/ 2> /dev/null || true; fi
