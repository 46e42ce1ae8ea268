"""fit releases the GIL: two threads give the serial results, faster than serially on 2+ cores."""

import os
import threading
import time

import pytest

import gaitcal


@pytest.fixture(scope="module")
def batches():
    # The fit is fast (milliseconds for a handful of trials); 300 trials a call take a few
    # hundred milliseconds, so that the timing is not thread start-up noise. Each is its own
    # trial: a fit refuses a trial given twice.
    trials = [gaitcal.simulate_stepup(100 + i, sensitivity=0.66, lab_seed=1)[0] for i in range(600)]
    return trials[:300], trials[300:]


def run(trials):
    return gaitcal.fit(trials, height=0.202, distance=0.30, rates=[1000, 500, 200, 100])


def test_two_threads_match_serial_results_and_run_in_parallel(batches):
    assert (os.cpu_count() or 1) >= 2, "the parallel speed-up needs two cores"
    run(batches[0])  # warm up
    best_serial = best_threaded = float("inf")
    for _ in range(9):
        t0 = time.perf_counter()
        serial = [run(b) for b in batches]
        best_serial = min(best_serial, time.perf_counter() - t0)

        results = [None, None]

        def work(i):
            results[i] = run(batches[i])

        threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
        t0 = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        best_threaded = min(best_threaded, time.perf_counter() - t0)
        assert [r.to_dict() for r in results] == [r.to_dict() for r in serial]
    print(f"serial {best_serial:.3f} s, two threads {best_threaded:.3f} s")
    # With the GIL held the two threads would take the serial time or more (≥ 1.0); released,
    # about 0.55–0.65 here. 0.9 leaves room for a busy shared 2-core machine (0.81 seen once).
    assert best_threaded < 0.9 * best_serial, (best_threaded, best_serial)
