"""
Workspace of one leg within the joint limits (report section C, Fig. 3): samples and a plot.

Pure numpy; the plot uses matplotlib's Agg backend (no display needed).

>>> sample_workspace('left', 4, np.random.default_rng(0)).shape
(4, 3)
"""

from hubo_description import registry
import numpy as np

from .kinematics import foot_position, get_leg

LEG_COLOURS = {registry.LEG_LEFT: 'tab:blue', registry.LEG_RIGHT: 'tab:red'}
FIGURE_DPI = 110    # the resolution of the report's figures


def sample_joint_space(leg, n, rng=None):
    """``n`` uniform random in-limit configurations (n, 6) [rad] (rng: Generator or int seed)."""
    leg = get_leg(leg)
    rng = np.random.default_rng(rng) if not isinstance(rng, np.random.Generator) else rng
    return rng.uniform(leg.lower, leg.upper, size=(int(n), 6))


def sample_workspace(leg, n, rng=None, return_q=False):
    """
    Foot-tip positions (n, 3) [m] in dh_base of ``n`` uniform random in-limit configurations.

    With ``return_q`` also returns the configurations (n, 6) [rad].
    """
    q = sample_joint_space(leg, n, rng)
    p = foot_position(leg, q)
    return (p, q) if return_q else p


def plot_workspace(out_path, legs=registry.LEGS, n=20000, rng=0):
    """
    Write report Fig. 3 to ``out_path`` (PNG): ``n`` sampled foot-tip positions per leg.

    Left a 3-D view, right the front view (x-z), both in dh_base [m]. ``rng``: Generator or
    int seed; the legs draw from it in turn. Returns ``out_path``.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(rng)
    fig = plt.figure(figsize=(12, 5.5))
    ax3 = fig.add_subplot(1, 2, 1, projection='3d')
    ax2 = fig.add_subplot(1, 2, 2)
    for leg in legs:
        p = sample_workspace(leg, n, rng)
        colour = LEG_COLOURS[leg]
        ax3.scatter(p[:, 0], p[:, 1], p[:, 2], s=0.5, alpha=0.3, color=colour,
                    label=f'{leg} leg')
        ax2.scatter(p[:, 0], p[:, 2], s=0.5, alpha=0.3, color=colour, label=f'{leg} leg')
    ax3.set_xlabel('x (left) [m]')
    ax3.set_ylabel('y (backward) [m]')
    ax3.set_zlabel('z (up) [m]')
    ax3.set_title(f'Foot workspace, {n} samples per leg (dh_base)')
    ax3.legend(markerscale=10)
    ax2.set_xlabel('x (left) [m]')
    ax2.set_ylabel('z (up) [m]')
    ax2.set_title('Front view (x-z)')
    ax2.set_aspect('equal')
    ax2.legend(markerscale=10)
    ax2.grid(alpha=0.3)
    fig.suptitle('Workspace of the legs within the joint limits (report Fig. 3)')
    fig.tight_layout()
    fig.savefig(out_path, dpi=FIGURE_DPI)
    plt.close(fig)
    return out_path
