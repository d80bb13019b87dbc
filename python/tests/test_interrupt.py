"""Long calls release the GIL and stop on Ctrl-C (or a raising callback) with nothing returned."""
import _thread
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import metrolux
from conftest import REPO

LONG = dict(width=64, height=48, rays=2_000_000_000, patches=2000)  # minutes if not stopped


def test_ctrl_c_raises_keyboard_interrupt_soon():
    timer = threading.Timer(1.0, _thread.interrupt_main)  # as a SIGINT arriving
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        metrolux.render("cornell", **LONG)
    assert time.monotonic() - t0 < 20
    timer.join()
    # the module is usable afterwards
    assert metrolux.render("cornell", width=8, height=8, spp=1, rays=1000).shape == (8, 8, 3)


def test_callback_exception_stops_the_call():
    class Stop(Exception):
        pass

    def progress(fraction, rays_per_second, noise, phase):
        if phase == "solve":
            raise Stop()

    t0 = time.monotonic()
    with pytest.raises(Stop):
        metrolux.solve("cornell", progress=progress, **LONG)
    assert time.monotonic() - t0 < 20


def test_the_gil_is_released_while_solving():
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=ticker)
    t.start()
    t0 = time.monotonic()
    try:
        metrolux.solve("cornell", rays=2_000_000, patches=1000)
    finally:
        seconds = time.monotonic() - t0
        done.set()
        t.join()
    gaps = [b - a for a, b in zip(ticks, ticks[1:])]
    # The ticker ran all along (at 10 ms a tick, at least a third of the ticks it could have made).
    assert len(ticks) > max(5, seconds / 0.01 / 3) and max(gaps) < 0.5, (len(ticks), seconds, max(gaps))


def test_sigint_to_a_script_writes_nothing(tmp_path):
    out = tmp_path / "never.exr"
    script = (
        "import metrolux, sys\n"
        "print('started', flush=True)\n"
        f"img = metrolux.render('cornell', width=64, height=48, rays=2_000_000_000, patches=2000)\n"
        f"metrolux.write_image({str(out)!r}, img)\n"
    )
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, cwd=REPO, env=os.environ)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.5)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode != 0 and "KeyboardInterrupt" in err
    assert not out.exists()


def test_a_call_from_the_callback_is_refused_not_deadlocked():
    def progress(fraction, rays_per_second, noise, phase):
        metrolux.render("cornell", width=8, height=8, spp=1, rays=1000)

    with pytest.raises(RuntimeError, match="inside a progress callback"):
        metrolux.solve("cornell", progress=progress, **LONG)
