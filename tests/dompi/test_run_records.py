"""The run directory's records as ``dompi up`` writes them, read back: what is malformed is refused."""

from __future__ import annotations

import numpy as np
import pytest

from dompi.launch.monitor import TRACK_COLUMNS, read_tracks, read_truth, track_rows
from dompi.msgs import Track


def test_truth_reads_back_and_a_malformed_one_is_refused(tmp_path):
    trail = np.column_stack([np.arange(4) * 0.05, np.ones((4, 5))])
    people = np.ones((4, 2, 5))
    np.savez_compressed(tmp_path / "truth.npz", trail=trail, people=people)
    got_trail, got_people = read_truth(tmp_path / "truth.npz")
    assert np.array_equal(got_trail, trail) and np.array_equal(got_people, people)
    np.savez_compressed(tmp_path / "changed.npz", trail=trail, people=np.zeros((0, 0, 5)))
    assert read_truth(tmp_path / "changed.npz")[1].shape == (0, 0, 5)   # their number changed
    for name, bad in {"short_rows": dict(trail=trail[:, :4], people=people),
                      "people_rows": dict(trail=trail, people=people[:3]),
                      "people_cols": dict(trail=trail, people=people[..., :4])}.items():
        np.savez_compressed(tmp_path / f"{name}.npz", **bad)
        with pytest.raises(ValueError):
            read_truth(tmp_path / f"{name}.npz")
    np.savez_compressed(tmp_path / "no_people.npz", trail=trail)
    with pytest.raises(KeyError):
        read_truth(tmp_path / "no_people.npz")


def test_tracks_read_back_per_message_and_a_miscount_is_refused(tmp_path):
    msgs = [[Track(id=1, x=1.0, y=2.0, vx=0.5, vy=0.0, radius=0.3, covariance=np.eye(4).tolist(),
                   confirmed=True)],
            [],
            [Track(id=1, x=1.1, y=2.0), Track(id=2, x=-1.0, y=0.5)]]
    rows = [track_rows(m) for m in msgs]
    np.savez_compressed(tmp_path / "tracks.npz", sim_time=np.array([0.1, 0.2, 0.3]),
                        counts=np.array([1, 0, 2]), rows=np.concatenate(rows),
                        columns=np.array(TRACK_COLUMNS))
    t, got = read_tracks(tmp_path / "tracks.npz")
    assert np.array_equal(t, [0.1, 0.2, 0.3]) and [len(g) for g in got] == [1, 0, 2]
    assert got[2][1][TRACK_COLUMNS.index("x")] == -1.0 and got[0][0][10] == 1.0   # cov[0, 0]
    np.savez_compressed(tmp_path / "miscounted.npz", sim_time=np.array([0.1, 0.2, 0.3]),
                        counts=np.array([1, 0, 1]), rows=np.concatenate(rows),
                        columns=np.array(TRACK_COLUMNS))
    with pytest.raises(ValueError, match="malformed"):
        read_tracks(tmp_path / "miscounted.npz")
