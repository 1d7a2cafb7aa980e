"""Fig. 17 plot: the command writes a PNG; the function draws recorded data too."""

from hubo_vibration.plot import figure17, main, plot_vibration
import numpy as np

PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def test_figure17_writes_a_png(tmp_path):
    path = tmp_path / 'fig17.png'
    assert figure17(str(path), angle=0.05, duration=0.5) == str(path)
    assert path.read_bytes()[:8] == PNG_MAGIC and path.stat().st_size > 10000


def test_plot_vibration_from_samples(tmp_path, capsys):
    t = np.linspace(0.0, 1.0, 101)
    path = tmp_path / 'rec.png'
    plot_vibration(t, np.exp(-t), np.cos(t), None, np.sin(t), str(path))
    assert path.read_bytes()[:8] == PNG_MAGIC
    out = tmp_path / 'cli.png'
    main([str(out), '--duration', '0.3', '--roll-num', '496.4'])
    assert out.read_bytes()[:8] == PNG_MAGIC and str(out) in capsys.readouterr().out
