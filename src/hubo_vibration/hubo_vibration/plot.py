"""
Report Fig. 17: swing-leg hip roll and pitch after an initial disturbance, with and without PD.

Console script ``vibration_plot OUT.png [--angle RAD] [--duration S] [--wc RAD_S] ...``
simulates the loops of :mod:`.simulation` with the model's plant and draws it with
:func:`plot_vibration`; :func:`plot_hip_traces` draws the same figure from recorded samples
(``hubo-report``'s ``vibration.png``). Matplotlib with the Agg backend (no display).
"""

import argparse
from typing import NamedTuple

from hubo_description.model import load_model
import numpy as np

from .config import DEFAULTS, loop_config, plant_defaults
from .plant import AXES
from .simulation import disturbance_responses

FIGURE_DPI = 110    # the resolution of the report's figures


class HipTrace(NamedTuple):
    """One hip axis over time: t (N,) [s], its angle and the commanded angle (N,) [rad]."""

    t: np.ndarray
    angle: np.ndarray
    commanded: np.ndarray


def plot_hip_traces(path, with_pd=None, without_pd=None, title=None,
                    command_label='commanded'):
    """
    Write report Fig. 17 to ``path`` (PNG); return the path.

    ``with_pd`` / ``without_pd``: ``{axis: HipTrace}`` of the swing-leg hip axes roll and pitch
    with and without the PD loop (None, or an axis missing: not drawn). Columns roll and pitch;
    top row the angles and the commanded angle (of the PD trace when there is one), bottom row
    the vibration, angle - commanded. Angles are plotted in deg.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(13, 7), sharex=True)
    for col, axis in enumerate(AXES):
        drawn = [(traces[axis], label, colour) for traces, label, colour in (
            (without_pd, 'without PD (open loop)', 'tab:red'), (with_pd, 'with PD', 'tab:blue'))
            if traces is not None and traces.get(axis) is not None]
        for trace, label, colour in drawn:
            axes[0, col].plot(trace.t, np.degrees(trace.angle), color=colour, label=label,
                              lw=0.8)
            axes[1, col].plot(trace.t, np.degrees(trace.angle - trace.commanded), color=colour,
                              label=label, lw=0.8)
        if drawn:
            trace = drawn[-1][0]
            axes[0, col].plot(trace.t, np.degrees(trace.commanded), 'k--', lw=0.8,
                              label=command_label)
        axes[0, col].set_title(f'swing-leg hip {axis}')
        axes[0, col].set_ylabel('angle [deg]')
        axes[1, col].set_title(f'hip {axis} vibration (actual - commanded)')
        axes[1, col].set_ylabel('deviation [deg]')
        axes[1, col].set_xlabel('time [s]')
        for ax in axes[:, col]:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc='upper right')
    fig.suptitle(title or 'Swing-leg vibration with and without the PD controller '
                 '(report Fig. 17)')
    fig.tight_layout()
    fig.savefig(path, dpi=FIGURE_DPI)
    plt.close(fig)
    return path


def plot_vibration(t, roll_cl, roll_ol, pitch_cl, pitch_ol, path, title=None):
    """
    Write Fig. 17 of samples at the times t [s] to ``path`` (PNG); return the path.

    Angles [rad]: ``*_cl`` with the PD loop, ``*_ol`` without; any of them may be None (not
    drawn). The command is the rest angle 0 (a disturbance response, as
    :func:`.simulation.disturbance_responses` gives). See :func:`plot_hip_traces`.
    """
    def traces(roll, pitch):
        return {axis: HipTrace(t, angle, np.zeros_like(angle))
                for axis, angle in zip(AXES, (roll, pitch)) if angle is not None}

    return plot_hip_traces(path, traces(roll_cl, pitch_cl), traces(roll_ol, pitch_ol), title)


def figure17(path, angle=0.05, duration=1.0, values=None):
    """
    Simulate an initial hip deflection ``angle`` [rad] and plot it (see :func:`plot_vibration`).

    ``values`` overrides the design defaults / model plant (keys of :func:`.config.loop_config`).
    """
    cfg = loop_config({**DEFAULTS, **plant_defaults(load_model()), **(values or {})})
    t, resp = disturbance_responses(cfg.plants, cfg.gains, cfg.dt, duration, angle=angle)
    w = cfg.gains['roll'].wc
    return plot_vibration(t, resp['roll'][0], resp['roll'][1], resp['pitch'][0],
                          resp['pitch'][1], path,
                          title=f'Hip response to a {np.rad2deg(angle):.2g} deg initial '
                                f'deflection, PD with double pole at -{w:g} rad/s')


def main(argv=None):
    """Console script ``vibration_plot``."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('path', help='output PNG file')
    parser.add_argument('--angle', type=float, default=0.05, help='initial deflection [rad]')
    parser.add_argument('--duration', type=float, default=1.0, help='simulated time [s]')
    parser.add_argument('--wc', type=float, default=DEFAULTS['closed_loop_frequency'],
                        help='closed-loop natural frequency [rad/s]')
    parser.add_argument('--tau', type=float, default=DEFAULTS['derivative_filter_tau'],
                        help='derivative filter time constant [s]')
    parser.add_argument('--roll-num', type=float, default=None,
                        help='roll plant numerator [1/s^2] (default: model, 469.4)')
    args = parser.parse_args(argv)
    values = {'closed_loop_frequency': args.wc, 'derivative_filter_tau': args.tau}
    if args.roll_num is not None:
        values['roll_num'] = args.roll_num
    print(figure17(args.path, args.angle, args.duration, values))


if __name__ == '__main__':
    main()
