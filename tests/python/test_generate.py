"""mountscreen.generate against `screen generate`."""

import _thread
import threading

import numpy as np
import pytest

from conftest import NOMINAL, mountscreen, run_screen


def test_out_writes_the_bytes_the_cli_writes(tmp_path):
    cli = tmp_path / "cli.parquet"
    run_screen("generate", NOMINAL, "-n", 3000, "--seed", 7, "--method", "lhs", "-o", cli, "--quiet")
    ours = tmp_path / "ours.parquet"
    summary = mountscreen.generate(str(NOMINAL), n=3000, seed=7, method="lhs", threads=2, out=ours)
    assert ours.read_bytes() == cli.read_bytes()
    assert summary["rows"] == 3000 and summary["path"] == str(ours)
    assert sum(summary["rows_by_status"].values()) == 3000


def test_compression_and_row_groups_are_the_cli_options(tmp_path):
    cli = tmp_path / "cli.parquet"
    run_screen("generate", NOMINAL, "-n", 2500, "--seed", 4, "--compression", "snappy",
               "--row-group-size", 700, "-o", cli, "--quiet")
    ours = tmp_path / "ours.parquet"
    mountscreen.generate(NOMINAL, n=2500, seed=4, compression="snappy", row_group_size=700, out=ours)
    assert ours.read_bytes() == cli.read_bytes()
    zstd = tmp_path / "zstd.parquet"
    mountscreen.generate(NOMINAL, n=2500, seed=4, out=zstd)
    assert zstd.read_bytes() != cli.read_bytes()  # the options changed the file


def test_out_csv_is_the_cli_csv(tmp_path):
    cli = tmp_path / "cli.csv"
    run_screen("generate", NOMINAL, "-n", 500, "-o", cli, "--quiet")
    ours = tmp_path / "ours.csv"
    mountscreen.generate(str(NOMINAL), n=500, out=ours)
    assert ours.read_bytes() == cli.read_bytes()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cli.csv", "ours.csv"]  # no leftovers


def test_arrays_hold_the_rows_of_the_cli_dataset(tmp_path):
    cli = tmp_path / "cli.parquet"
    run_screen("generate", NOMINAL, "-n", 2000, "--seed", 3, "-o", cli, "--quiet")
    expected = mountscreen.read(cli)
    got = mountscreen.generate(NOMINAL, n=2000, seed=3, threads=1)
    assert list(got) == list(expected)
    for name, column in expected.items():
        assert got[name].dtype == column.dtype, name
        np.testing.assert_array_equal(got[name], column, err_msg=name)
    assert got["id"].dtype == np.int64 and got["VDV"].dtype == np.float64
    assert set(got["status"]) <= {"ok", "K_not_pd", "overdamped", "unstable", "ill_conditioned"}


def test_same_seed_same_arrays_whatever_the_thread_count():
    one = mountscreen.generate(NOMINAL, n=1500, threads=1)
    two = mountscreen.generate(NOMINAL, n=1500, threads=2)
    for name in one:
        np.testing.assert_array_equal(one[name], two[name], err_msg=name)


def test_bad_overrides_are_input_errors():
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.generate(NOMINAL, n=0)
    assert caught.value.diagnostics[0]["code"] == "generate-bad-option"
    with pytest.raises(mountscreen.InputError, match="sobol"):
        mountscreen.generate(NOMINAL, n=10, method="random")
    for bad in ({"compression": "lz4"}, {"row_group_size": 0}):
        with pytest.raises(mountscreen.InputError) as caught:
            mountscreen.generate(NOMINAL, n=10, out="never.parquet", **bad)
        assert caught.value.diagnostics[0]["code"] == "generate-bad-option", bad
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.generate(NOMINAL, n=10, out="x.xlsx")
    assert caught.value.diagnostics[0]["code"] == "unknown-output-format"


def test_other_python_threads_run_while_the_engine_works():
    # The call releases the GIL: this thread keeps running while generate works in
    # another. Holding it, no tick of this thread could fall inside the call.
    import threading
    import time

    span = []

    def work():
        t0 = time.perf_counter()
        data = mountscreen.generate(NOMINAL, n=20000, threads=1)
        span.extend([t0, time.perf_counter(), len(data["id"])])

    worker = threading.Thread(target=work)
    worker.start()
    ticks = []
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    t0, t1, rows = span
    assert rows == 20000 and t1 - t0 > 0.1
    inside = [t for t in ticks if t0 + 0.02 < t < t1 - 0.02]
    assert len(inside) > 10, f"{len(inside)} ticks of this thread during a {t1 - t0:.2f} s call"


def test_ctrl_c_stops_a_long_generate_and_leaves_no_file(tmp_path):
    # A Ctrl-C arriving 0.3 s into a run of a million setups (10-20 s on two cores):
    # seen only when the call returned, the file would exist by then.
    out = tmp_path / "big.parquet"
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            mountscreen.generate(NOMINAL, n=1_000_000, out=out)
    finally:
        timer.cancel()
    assert list(tmp_path.iterdir()) == []  # neither the file nor a temporary
    # The module works on after it: the next call runs to its end.
    assert mountscreen.generate(NOMINAL, n=200, out=out)["rows"] == 200
