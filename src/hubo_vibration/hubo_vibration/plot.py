"""
Report Fig. 17: swing-leg hip roll and pitch after an initial disturbance, with and without PD.

Console script ``vibration_plot OUT.png [--angle RAD] [--duration S] [--wc RAD_S] ...``
simulates the loops of :mod:`.simulation` with the model's plant; :func:`plot_vibration` draws the
same figure from any (e.g. recorded) samples. Matplotlib with the Agg backend (no display).
"""

import argparse

from hubo_description.model import load_model
import numpy as np

from .config import DEFAULTS, loop_config, plant_defaults
from .simulation import disturbance_responses


def plot_vibration(t, roll_cl, roll_ol, pitch_cl, pitch_ol, path, title=None):
    """
    Write the two-panel figure to ``path`` (PNG): t [s], angles [rad] (plotted in deg).

    ``*_cl`` with the PD loop, ``*_ol`` without; any of them may be None (not drawn).
    Returns the path.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8.0, 6.0), sharex=True)
    for ax, name, cl, ol in ((axes[0], 'roll', roll_cl, roll_ol),
                             (axes[1], 'pitch', pitch_cl, pitch_ol)):
        if ol is not None:
            ax.plot(t, np.rad2deg(ol), color='tab:gray', lw=1.0, label='without PD (open loop)')
        if cl is not None:
            ax.plot(t, np.rad2deg(cl), color='tab:blue', lw=2.0,
                    label='with PD (critically damped)')
        ax.axhline(0.0, color='k', lw=0.5)
        ax.set_title(f'Swing-leg hip {name}')
        ax.set_ylabel(f'hip {name} angle [deg]')
        ax.grid(True, alpha=0.3)
        ax.legend(loc='upper right')
    axes[1].set_xlabel('time [s]')
    fig.suptitle(title or 'Critically damping roll and pitch angles with the PD controller '
                 '(report Fig. 17)')
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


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
