"""An animation of one game: both agents with their rear scopes (the wedge behind each in which the partner has
its turn) and their trails; an agent is filled while it has the turn."""

from __future__ import annotations

import numpy as np

from tt_jax.study.common import figure


def animate(result: dict, config, path, every: int = 5, tail: int = 200, fps: int = 20):
    """Write result (trails' 'noise_free' entry for one pair: a, b [steps + 1, 2], headings, turn flags) to
    path (.gif with Pillow, .mp4 with ffmpeg)."""
    import matplotlib.animation as animation
    from matplotlib.patches import Circle, Wedge

    fig, ax = figure(figsize=(5, 5))
    pos = np.concatenate([result["a"], result["b"]])
    pad = config.game.rear_scope_r
    ax.set_xlim(pos[:, 0].min() - pad, pos[:, 0].max() + pad)
    ax.set_ylim(pos[:, 1].min() - pad, pos[:, 1].max() + pad)
    ax.set_aspect("equal")
    r, phi = config.game.rear_scope_r, np.degrees(config.game.rear_scope_phi)
    artists = {}
    for who, colour in (("a", "tab:red"), ("b", "tab:blue")):
        artists[who] = dict(
            trail=ax.plot([], [], color=colour, lw=0.8)[0],
            body=ax.add_patch(Circle((0, 0), config.vehicle.radius * 2, color=colour)),  # twice R: visible
            heading=ax.plot([], [], color="k", lw=1)[0],
            scope=ax.add_patch(Wedge((0, 0), r, 0, 1, color=colour, alpha=0.12)),
        )
    title = ax.set_title("", fontsize=8)
    frames = range(0, len(result["a"]), every)

    def draw(t):
        for who in ("a", "b"):
            p, theta = result[who][t], result[f"theta_{who}"][t]
            has_turn = bool(result[f"turn_{who}"][t - 1]) if t else False
            art = artists[who]
            art["trail"].set_data(*result[who][max(0, t - tail): t + 1].T)
            art["body"].center = tuple(p)
            art["body"].set_fill(has_turn)
            tip = p + 3 * config.vehicle.radius * np.array([np.cos(theta), np.sin(theta)])
            art["heading"].set_data([p[0], tip[0]], [p[1], tip[1]])
            back = np.degrees(theta) + 180  # the rear scope is centred on the direction straight behind
            art["scope"].set_center(tuple(p))
            art["scope"].set_theta1(back - phi)
            art["scope"].set_theta2(back + phi)
        title.set_text(f"step {t}")
        return [a for d in artists.values() for a in d.values()] + [title]

    anim = animation.FuncAnimation(fig, draw, frames=frames, blit=False)
    writer = animation.PillowWriter(fps=fps) if str(path).endswith(".gif") else animation.FFMpegWriter(fps=fps)
    anim.save(str(path), writer=writer)
    return len(frames)
