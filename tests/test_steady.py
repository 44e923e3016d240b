"""The steady test: its measure (drift over one window, with the particle noise halved)
and its verdict (that measure under the tolerance over a whole window of checks)."""
from collections import deque

import numpy as np

from mpsflow.loop import SAMPLES_PER_WINDOW, settled, steady_change


def _window(values):
    return deque(values, maxlen=2 * SAMPLES_PER_WINDOW)


def test_a_steady_drift_reads_as_the_change_over_one_window():
    base = np.array([1.0, 2.0, 4.0])
    drift = np.array([0.01, -0.02, 0.04])  # per window
    samples = [base + drift * k / SAMPLES_PER_WINDOW for k in range(2 * SAMPLES_PER_WINDOW)]
    new_mean = np.mean(samples[SAMPLES_PER_WINDOW:], axis=0)
    expected = np.sqrt(np.mean(drift**2)) / np.abs(new_mean).max()
    assert np.isclose(steady_change(_window(samples)), expected, rtol=1e-12)


def test_noise_alone_reads_half_of_what_two_samples_a_window_apart_read():
    rng = np.random.default_rng(7)
    sigma, n = 0.004, 200
    window_means, sample_pairs = [], []
    for _ in range(2000):
        samples = [1.0 + sigma * rng.standard_normal(n) for _ in range(2 * SAMPLES_PER_WINDOW)]
        window_means.append(steady_change(_window(samples)))
        last = samples[-1]
        sample_pairs.append(np.sqrt(np.mean((last - samples[-1 - SAMPLES_PER_WINDOW]) ** 2))
                            / np.abs(last).max())
    # independent noise: sqrt(2 / 4) sigma against sqrt(2) sigma
    ratio = np.mean(window_means) / np.mean(sample_pairs)
    assert abs(ratio - 0.5) < 0.02


def test_the_long_mean_of_the_interface_averages_out_what_one_window_carries():
    """diagnostics.interval_mean: the intervals from valid_from on, weighted by their
    samples, and never fewer than one window's."""
    from mpsflow.diagnostics import interface_flatness, interval_mean

    W = 1.0
    x = np.linspace(0.0, 5.0, 200, endpoint=False) + 0.0125
    counts = np.full(x.size, 40.0)
    ends = 0.1 * np.arange(1, 41)
    # a flat interface at 0.5 W carrying a wave whose sign changes every interval
    wave = 0.004 * np.sin(2 * np.pi * x / 1.5)
    intervals = [((0.5 + (-1) ** k * wave) * W * counts, counts) for k in range(40)]
    h, start = interval_mean(intervals, ends, valid_from=1.0, at_least=4)
    assert np.isclose(start, 1.0)  # the interval that begins at 1.0 is the first taken
    assert interface_flatness(x, h, W, 5.0) < 1e-12
    # one window, and a valid_from later than one window before the end: the same
    last_window = interval_mean(intervals, ends, valid_from=3.9, at_least=4)
    assert np.isclose(last_window[1], 3.6)
    assert interface_flatness(x, last_window[0], W, 5.0) < 1e-12  # four intervals cancel
    three = interval_mean(intervals[:-1], ends[:-1], valid_from=3.6, at_least=3)
    assert interface_flatness(x, three[0], W, 5.0) > 0.002  # an odd count keeps the wave
    # the samples weigh each interval: a second interval of three times the samples
    pair = [(0.4 * counts, counts), (0.6 * 3 * counts, 3 * counts)]
    h_pair, _ = interval_mean(pair, [0.1, 0.2], valid_from=0.0, at_least=1)
    assert np.allclose(h_pair, 0.55)


def _quarter_means(signal, quarters):
    """Quarter-window means of signal(t), t in windows, over quarters 0..quarters-1."""
    fine = 64
    return [np.mean([signal((k + (j + 0.5) / fine) / SAMPLES_PER_WINDOW)
                     for j in range(fine)], axis=0) for k in range(quarters)]


def test_a_swing_of_two_windows_hides_from_single_checks_but_not_from_a_window_of_them():
    """A swing whose period is two windows (mu1/mu2 = 100's interface): at the phases
    where both windows straddle it alike, the two window means agree and one check
    reads almost no change; across a window of checks it cannot hide."""
    tol = 0.005
    amplitude = 0.02 * np.linspace(0.5, 1.5, 6)  # the swing, on part of the signal
    samples = _quarter_means(lambda t: np.concatenate(
        [np.ones(6), 1.0 + amplitude * np.sin(np.pi * t)]), 12 * SAMPLES_PER_WINDOW)
    window, changes, verdicts = deque(maxlen=2 * SAMPLES_PER_WINDOW), [], []
    for sample in samples:
        window.append(sample)
        if len(window) == window.maxlen:
            changes.append(steady_change(window))
            verdicts.append(settled(changes, tol))
    assert min(changes) < 0.1 * tol  # a single check would call it steady
    assert max(changes) > 3 * tol
    assert not any(verdicts)


def test_the_verdict_needs_a_whole_window_of_checks_under_the_tolerance():
    # mu1/mu2 = 100 at 12,500 particles: the last window of checks before its old stop
    # at 2.15 flow-through times, and one from 2.55 to 2.7
    assert not settled([0.0145, 0.0151, 0.0088, 0.0042], 0.005)
    assert settled([0.0145, 0.0038, 0.0041, 0.0039, 0.0039], 0.005)
    assert not settled([0.001] * (SAMPLES_PER_WINDOW - 1), 0.005)  # not yet a window
    assert not settled([0.001, 0.001, 0.001, 0.005], 0.005)  # strictly under
