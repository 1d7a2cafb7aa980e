"""
Workspace of one leg within the joint limits (report section C, Fig. 3): samples and a plot.

Pure numpy; the plot uses matplotlib's Agg backend (no display needed).

>>> sample_workspace('left', 4, np.random.default_rng(0)).shape
(4, 3)
"""

from hubo_description import registry
import numpy as np

from .kinematics import foot_position, get_leg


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
    """Write a PNG of the sampled workspace (three projections in dh_base) to ``out_path``."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    rng = np.random.default_rng(rng)
    fig, axes = plt.subplots(1, 3, figsize=(15, 5))
    views = ((0, 1, 'x (left) [m]', 'y (backward) [m]'), (0, 2, 'x (left) [m]', 'z (up) [m]'),
             (1, 2, 'y (backward) [m]', 'z (up) [m]'))
    for leg, colour in zip(legs, ('tab:blue', 'tab:red')):
        p = sample_workspace(leg, n, rng)
        for ax, (i, j, xlabel, ylabel) in zip(axes, views):
            ax.scatter(p[:, i], p[:, j], s=0.5, alpha=0.3, color=colour, label=f'{leg} leg')
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.set_aspect('equal')
    axes[0].legend(markerscale=10)
    fig.suptitle(f'HUBO FX-1 foot-tip workspace in dh_base ({n} samples per leg within limits)')
    fig.tight_layout()
    fig.savefig(out_path, dpi=100)
    plt.close(fig)
    return out_path
