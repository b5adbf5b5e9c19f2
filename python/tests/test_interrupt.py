"""Ctrl-C during a fit stops it as SIGINT stops ste_fit: what exists is kept, marked interrupted."""

import os
import signal
import threading

import pytest

import ste
from conftest import B744


def test_ctrl_c_stops_sampling_and_keeps_the_draws():
    # Interrupt once the sampling is under way, as a user's Ctrl-C would.
    started = threading.Event()

    def progress(label, fraction, finished):
        if "sampling" in label and fraction > 0.05:
            started.set()

    def interrupt():
        if started.wait(120):
            os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(ste.Interrupted) as err:
        ste.fit(B744, chains=2, warmup=1000, draws=200000, seed=5, progress=progress)
    assert isinstance(err.value, KeyboardInterrupt)
    result = err.value.result
    assert result.interrupted
    post = result.summary["posterior"]
    assert post["interrupted"] is True
    assert post["draws_per_chain"] < 200000
    assert len(result.draws) == 2 * post["draws_per_chain"]
    assert any(f["code"] == "interrupted" for f in result.findings)
