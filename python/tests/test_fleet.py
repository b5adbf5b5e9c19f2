"""fit_many: a fleet over a dask LocalCluster gives the table of one ste_fit run over its manifest."""

import threading
import time

import pandas as pd
import pytest

import ste
from conftest import B744, EXAMPLES, run_tool

distributed = pytest.importorskip("dask.distributed")


def test_a_four_type_fleet_on_a_local_cluster_is_the_manifest_run(tmp_path):
    manifest = EXAMPLES / "manifest.csv"
    done = run_tool("ste_fit", "--quiet", "--map-only", "--out", tmp_path / "cli", manifest)
    assert done.returncode == 0, done.stderr
    cli = pd.read_csv(tmp_path / "cli" / "drag_polar_table.csv")
    assert len(cli) == 4
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        fleet = ste.fit_many(manifest, client=client, map_only=True)
    assert not fleet.errors and sorted(fleet.results) == sorted(cli["typecode"])
    table = ste.drag_polar_table(fleet)
    pd.testing.assert_frame_equal(table.sort_values("typecode").reset_index(drop=True),
                                  cli.sort_values("typecode").reset_index(drop=True))


def test_a_group_that_fails_is_reported_not_raised():
    bad = pd.read_csv(B744).head(30).assign(altitude="high", callsign="BROKEN")
    fleet = ste.fit_many({"good": B744, "bad": bad}, map_only=True)  # its own LocalCluster
    assert list(fleet.results) == ["good"] and fleet.errors["bad"]["kind"] == "data"
    assert len(fleet.drag_polar_table) == 1


def test_the_gil_is_released_during_a_fit():
    """Another Python thread runs while a fit samples."""
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=tick)
    t.start()
    started = time.monotonic()
    ste.fit(B744, chains=2, draws=400, warmup=400, seed=2)
    elapsed = time.monotonic() - started
    stop.set()
    t.join()
    during = [x for x in ticks if started <= x <= started + elapsed]
    # a thread held off by the GIL would tick a few times at most; free, about every 10 ms
    assert len(during) >= 0.3 * elapsed / 0.01
