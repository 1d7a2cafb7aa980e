"""Decimated windows of the streams, and each tab's updates."""

from hubo_dashboard.live import LiveState, Series


def test_a_1khz_stream_is_kept_at_the_window_rate():
    series = Series(window_s=2.0, rate_hz=50.0)
    for k in range(10_000):                        # 10 s at 1 kHz
        series.add(k * 1e-3, [k])
    times = [t for t, _ in series.points]
    assert 99 <= len(times) <= 101                 # 2 s at 50 Hz
    assert times[-1] >= 9.98 and times[0] >= times[-1] - 2.0 - 1e-9
    assert all(0.0199 < b - a < 0.0211 for a, b in zip(times, times[1:]))


def test_a_stamp_that_goes_back_restarts_the_window():
    series = Series(window_s=1.0, rate_hz=10.0)
    series.add(100.0, [1])
    series.add(5.0, [2])                           # the suite restarted with sim time, say
    assert [t for t, _ in series.points][-1] == 5.0


def test_each_tab_gets_what_is_new_for_it():
    live = LiveState(window_s=5.0, rate_hz=100.0)
    live.joint_state(1.0, ['a', 'b'], [0.1, 0.2])
    for k in range(5):
        live.sample('torques', 1.0 + 0.01 * k, ['a', 'b'], [k, -k])
    first, since = live.update({})
    assert first['joints'] == {'stamp': 1.0, 'names': ['a', 'b'], 'positions': [0.1, 0.2]}
    assert first['torques']['t'] == [1.0, 1.01, 1.02, 1.03, 1.04]
    assert first['torques']['values'][-1] == [4.0, -4.0]
    live.sample('torques', 1.05, ['a', 'b'], [5, -5])
    second, since = live.update(since)
    assert second['torques']['t'] == [1.05] and second['vibration_state']['t'] == []
    other_tab, _ = live.update({})                 # a new tab gets the whole window
    assert len(other_tab['torques']['t']) == 6
