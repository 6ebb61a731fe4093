"""Long calls release the GIL and stop on Ctrl-C."""

import subprocess
import sys
import textwrap
import threading
import time

import numpy as np

import stiffness

LONG_FIT = textwrap.dedent(
    """
    import os, signal, sys, threading, time
    import numpy as np
    import stiffness
    # Small enough that one EM iteration is short even in a debug build: the
    # latency is at most one iteration plus the 50 ms poll.
    x = np.random.default_rng(0).normal(size=(20_000, 6))
    g = stiffness.GaussianMixture(10, tol=0.0, max_iter=100_000, random_state=0)
    sent = []
    def interrupt():
        time.sleep(1.5)
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)
    threading.Thread(target=interrupt, daemon=True).start()
    try:
        g.fit(x)
    except KeyboardInterrupt:
        print(f"interrupted after {time.perf_counter() - sent[0]:.3f}")
        sys.exit(0)
    print("not interrupted")
    sys.exit(1)
    """
)


def test_ctrl_c_stops_a_long_fit():
    out = subprocess.run([sys.executable, "-c", LONG_FIT], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    delay = float(out.stdout.split()[-1])
    assert delay < 0.5, f"KeyboardInterrupt {delay} s after SIGINT"


def test_fit_releases_the_gil():
    x = np.random.default_rng(0).normal(size=(50_000, 4))
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    start = time.perf_counter()
    stiffness.GaussianMixture(8, tol=0.0, max_iter=30, random_state=0).fit(x)
    elapsed = time.perf_counter() - start
    stop.set()
    t.join()
    # The counter ran during the fit (it would be stuck with the GIL held).
    assert elapsed < 0.05 or len(ticks) > 5
