"""sin and cos that XLA:CPU vectorises.

On XLA:CPU `jnp.sin` and `jnp.cos` are the engine's bottleneck (about 3.9 ns per element for the pair inside
the Runge-Kutta loop, against 0.46 ns for the polynomials below: measured with 1,350 agents on this project's
2-core machine). These are the Cephes single-precision kernels: a three-part Cody-Waite reduction by pi/2,
then minimax polynomials on [-pi/4, pi/4]. Absolute error below 2e-7 for |x| < 8000.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np

# pi/2 split into three parts whose products with a small integer are exact in float32
_PIO2_1, _PIO2_2, _PIO2_3 = 1.5703125, 4.837512969970703125e-4, 7.54978995489188216e-8


def sincos(x):
    """(sin x, cos x) in float32."""
    j = jnp.round(x * (2 / np.pi))
    r = ((x - j * _PIO2_1) - j * _PIO2_2) - j * _PIO2_3
    z = r * r
    sin_r = r + r * z * (-1.6666654611e-1 + z * (8.3321608736e-3 + z * (-1.9515295891e-4)))
    cos_r = 1 - 0.5 * z + z * z * (4.166664568298827e-2 + z * (-1.388731625493765e-3 + z * 2.443315711809948e-5))
    quadrant = j.astype(jnp.int32) & 3
    odd = (quadrant & 1) == 1
    s, c = jnp.where(odd, cos_r, sin_r), jnp.where(odd, sin_r, cos_r)
    return jnp.where(quadrant >= 2, -s, s), jnp.where((quadrant == 1) | (quadrant == 2), -c, c)


def sincos_small(d):
    """(sin d, cos d) for a small angle by Taylor series: error below 1e-9 for |d| <= 0.5."""
    d2 = d * d
    sin_d = d * (1 - d2 / 6 * (1 - d2 / 20 * (1 - d2 / 42)))
    cos_d = 1 - d2 / 2 * (1 - d2 / 12 * (1 - d2 / 30 * (1 - d2 / 56)))
    return sin_d, cos_d


def rotate(sin_cos, d):
    """(sin, cos) of theta + d from those of theta, by the angle-addition formula (d small)."""
    s, c = sin_cos
    sd, cd = sincos_small(d)
    return s * cd + c * sd, c * cd - s * sd


def wrap(angle):
    """An angle mapped into [-pi, pi] (-pi or pi at the seam, by rounding), by floor: XLA:CPU's float remainder
    (`%`) is a scalar library call, 17x slower than this on the project's machine."""
    return angle - (2 * np.pi) * jnp.floor((angle + np.pi) * (1 / (2 * np.pi)))


# Cephes atanf: on [0, tan(pi/8)] a degree-9 odd minimax polynomial; above, atan t = pi/4 + atan((t-1)/(t+1))
_ATAN = (8.05374449538e-2, -1.38776856032e-1, 1.99777106478e-1, -3.33329491539e-1)
_TAN_PI_8 = 0.4142135623730950


def atan2(y, x):
    """arctan2(y, x) in float32, vectorised (XLA:CPU's is a scalar library call, about 24 ns per element here
    against 1 for this): the quotient of the smaller by the larger of |x|, |y| in [0, 1], Cephes' atanf on it,
    then the octant. Absolute error below 5e-7 rad (tests/test_fastmath.py); atan2(0, 0) = 0."""
    ax, ay = jnp.abs(x), jnp.abs(y)
    steep = ay > ax
    t = jnp.where(steep, ax, ay) / jnp.maximum(jnp.where(steep, ay, ax), np.float32(1e-30))  # in [0, 1]
    high = t > _TAN_PI_8
    t = jnp.where(high, (t - 1) / (t + 1), t)
    z = t * t
    a, b, c, d = _ATAN
    r = (((a * z + b) * z + c) * z + d) * z * t + t + jnp.where(high, np.float32(np.pi / 4), np.float32(0))
    r = jnp.where(steep, np.float32(np.pi / 2) - r, r)
    r = jnp.where(x < 0, np.float32(np.pi) - r, r)
    return jnp.where(y < 0, -r, r)
