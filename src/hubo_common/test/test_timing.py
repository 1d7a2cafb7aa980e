"""The fixed-rate sample grid: catch-up, drops, clock jumps, grid indices."""

from hubo_common.timing import NS_PER_S, SampleGrid


def test_sample_grid_catches_up_and_restarts():
    grid = SampleGrid(200.0, origin_ns=10_000, max_catch_up=3)
    assert grid.period_ns == 5_000_000
    assert grid.due(10_000) == ([10_000], 0)
    assert grid.due(10_000 + 4_900_000) == ([], 0)            # next sample not due yet
    assert grid.due(10_000 + 5_100_000) == ([5_010_000], 0)
    stamps, dropped = grid.due(10_000 + 31_000_000)           # a 26 ms stall: 3 kept
    assert stamps == [20_010_000, 25_010_000, 30_010_000] and dropped == 2  # k = 2, 3
    assert grid.due(10_000 + 31_000_000) == ([], 0)
    assert grid.due(5_000) == ([5_000], 0)                    # clock went back: new grid


def test_sample_grid_restarts_on_a_clock_jump():
    grid = SampleGrid(1000.0, origin_ns=0, max_catch_up=100)
    assert grid.due(2_300_000) == ([2_000_000], 0)  # a late first call starts the grid
    assert grid.due(1000 * 1_000_000_000) == ([1000 * 1_000_000_000], 0)  # sim time started
    assert grid.jumps == 1
    assert grid.due(1000 * 1_000_000_000 + 1_000_000) == ([1000 * 1_000_000_000 + 1_000_000], 0)


def test_index_counts_from_the_current_origin():
    grid = SampleGrid(1000.0, origin_ns=0, max_catch_up=100)
    stamps, _ = grid.due(0)
    assert [grid.index(s) for s in stamps] == [0]
    stamps, _ = grid.due(10_400_000)                           # a 10 ms tick: ten samples
    assert [grid.index(s) for s in stamps] == list(range(1, 11))
    stamps, _ = grid.due(5 * NS_PER_S)                          # a jump: k = 0 again
    assert stamps == [5 * NS_PER_S] and grid.index(stamps[0]) == 0 and grid.jumps == 1


def test_a_tick_slower_than_the_grid_gets_every_sample_once():
    grid = SampleGrid(1000.0, origin_ns=7, max_catch_up=1000)
    seen = []
    for tick in range(50):                                      # 100 Hz ticks, jittered late
        stamps, dropped = grid.due(7 + tick * 10_000_000 + (tick * 37_000) % 900_000)
        assert dropped == 0
        seen += stamps
    assert seen == [7 + k * 1_000_000 for k in range(len(seen))] and len(seen) == 491


def test_a_stall_beyond_max_catch_up_drops_the_oldest():
    grid = SampleGrid(100.0, origin_ns=0, max_catch_up=5)
    grid.due(0)
    stamps, dropped = grid.due(200_000_000)                     # 20 samples due, 5 kept
    assert dropped == 15 and stamps == [k * 10_000_000 for k in range(16, 21)]
