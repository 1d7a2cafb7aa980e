"""The report's index: ``index.md`` and ``index.html`` list the figures (and the bag's topics)."""

import html
from pathlib import Path

from hubo_description import registry

DESCRIPTIONS = {
    'joint_angles.png': 'Joint angles of both legs over the recording (/joint_states); '
                        'shaded: the motions played.',
    'foot_positions.png': 'Foot positions in base_link from forward kinematics of the '
                          'recorded joint angles.',
    'walk_poses.png': "Left-leg torques during each of the walk's pose transitions "
                      '(report Figs. 10-15).',
    'vibration.png': 'Swing-leg hip roll and pitch with the PD loop and open loop, against '
                     'the commanded angle (report Fig. 17).',
    'workspace.png': 'Foot workspace of both legs sampled within the joint limits '
                     '(report Fig. 3).',
    'ik_demo.png': "Report's open-loop pinv(J) IK of the right leg, joint and foot paths "
                   '(report Fig. 5).',
}
TORQUE_FIGURES = {registry.MOTION_STAND: ' (report Fig. 7)', registry.MOTION_SWING: ' (Fig. 8)',
                  registry.MOTION_KICK: ' (Fig. 9)',
                  registry.MOTION_WALK: ' (Figs. 10-15 overview)'}


def describe(path):
    """
    One line about a figure file.

    >>> describe('out/torques_1_kick.png')
    'Joint torques of every joint while "kick" played (Fig. 9).'
    """
    name = Path(path).name
    if name.startswith('torques_'):
        motion = name[:-4].split('_', 2)[-1]
        figure = TORQUE_FIGURES.get(motion, '')
        return f'Joint torques of every joint while "{motion}" played{figure}.'
    return DESCRIPTIONS.get(name, name)


def write_index(out, figures, rec, notes):
    """Write ``index.md`` and ``index.html`` of ``figures`` into ``out``; return the .md path."""
    rows = [(Path(f).name, describe(f)) for f in figures]
    topics = sorted(rec.topics.items())
    md = [f'# HUBO FX-1 suite report: `{rec.bag}`', '',
          f'Bag: rosbag2 version {rec.version}, storage {rec.storage}.', '', '## Figures', '']
    md += [f'- [{name}]({name}): {text}' for name, text in rows]
    md += ['', '## Topics in the bag', '', '| topic | type | messages |', '|---|---|---|']
    md += [f'| {t} | {ty} | {n} |' for t, (ty, n) in topics]
    if notes:
        md += ['', '## Notes', ''] + [f'- {n}' for n in notes]
    (out / 'index.md').write_text('\n'.join(md) + '\n')
    esc = html.escape
    body = [f'<h1>HUBO FX-1 suite report</h1><p>Bag <code>{esc(str(rec.bag))}</code>: rosbag2 '
            f'version {rec.version}, storage {esc(rec.storage)}.</p><ul>']
    body += [f'<li><a href="{esc(n)}">{esc(n)}</a>: {esc(t)}<br><img src="{esc(n)}" '
             f'width="720"></li>' for n, t in rows]
    body += ['</ul><h2>Topics</h2><table border="1"><tr><th>topic</th><th>type</th>'
             '<th>messages</th></tr>']
    body += [f'<tr><td>{esc(t)}</td><td>{esc(ty)}</td><td>{n}</td></tr>'
             for t, (ty, n) in topics]
    body += ['</table>'] + [f'<p>{esc(n)}</p>' for n in notes]
    (out / 'index.html').write_text('<!DOCTYPE html><html><head><meta charset="utf-8">'
                                    '<title>HUBO FX-1 report</title></head><body>'
                                    + '\n'.join(body) + '</body></html>\n')
    return out / 'index.md'
