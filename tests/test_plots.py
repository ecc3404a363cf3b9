"""The figures' labels stay readable: apart from each other and inside the axes."""

import itertools

from wectool.domain.plots import _labels_apart, _pyplot


def test_speed_accuracy_labels_do_not_overlap():
    """Rows of near-equal runtime and error (the linear frequency-domain and Cummins models:
    0.2 and 0.3 ms, 15.1 and 14.9 %) and one at the right edge (an SPH run) get labels whose
    boxes neither intersect nor leave the axes."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 5.5))
    points = [(2.1e-4, 0.151, "frequency domain: linear"), (3.3e-4, 0.149, "Cummins: linear"),
              (2.1e-4, 0.109, "frequency domain: corrected"), (3.5e-4, 0.107, "Cummins: corrected"),
              (0.27, 0.140, "BEM: 960 panels (0.15 m)"), (0.49, 0.145, "BEM: 1680 panels (0.1 m)"),
              (2.1e3, 0.038, "SPH: dp = 0.1 m")]
    for x, y, _ in points:
        ax.loglog(x, y, "o")
    _labels_apart(ax, points)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in ax.texts]
    frame = ax.get_window_extent(renderer)
    plt.close(fig)
    assert len(boxes) == len(points)
    for a, b in itertools.combinations(boxes, 2):
        assert not a.overlaps(b), (a, b)
    for box in boxes:
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1
