"""mountscreen.read and mountscreen.write: our Parquet and CSV codec from Python.

The independent reference: pandas.read_csv of the CSV that `screen convert` makes of
our Parquet file.
"""

import numpy as np
import pytest

from conftest import mountscreen, run_screen

pandas = pytest.importorskip("pandas")


def columns():
    rng = np.random.default_rng(5)
    n = 1000
    return {
        "x": rng.normal(size=n),
        "y32": rng.normal(size=n).astype(np.float32),
        "k": rng.integers(-(2**40), 2**40, size=n),
        "k32": rng.integers(-1000, 1000, size=n).astype(np.int32),
        "flag": rng.random(n) < 0.5,
        "name": np.array([f"setup-{i}" for i in range(n)], dtype=object),
    }


def test_write_then_read_round_trips_every_type(tmp_path):
    data = columns()
    for name in ("t.parquet", "t.csv"):
        mountscreen.write(tmp_path / name, data)
        back = mountscreen.read(tmp_path / name)
        assert list(back) == list(data)
        for c in ("x", "k", "flag", "name"):
            np.testing.assert_array_equal(back[c], data[c], err_msg=f"{name} {c}")
    back = mountscreen.read(tmp_path / "t.parquet")
    assert back["y32"].dtype == np.float32 and back["k32"].dtype == np.int32
    np.testing.assert_array_equal(back["y32"], data["y32"])


def test_what_we_write_pandas_reads_through_the_cli(tmp_path):
    data = columns()
    mountscreen.write(tmp_path / "t.parquet", data)
    run_screen("convert", tmp_path / "t.parquet", tmp_path / "t.csv")
    frame = pandas.read_csv(tmp_path / "t.csv", float_precision="round_trip")
    np.testing.assert_array_equal(frame["x"].to_numpy(), data["x"])
    np.testing.assert_array_equal(frame["k"].to_numpy(), data["k"])
    np.testing.assert_array_equal(frame["name"].to_numpy(), data["name"])


def test_columns_and_as_pandas(tmp_path):
    data = columns()
    mountscreen.write(tmp_path / "t.parquet", data)
    frame = mountscreen.read(tmp_path / "t.parquet", columns=["k", "x"], as_pandas=True)
    assert list(frame.columns) == ["k", "x"]
    np.testing.assert_array_equal(frame["x"].to_numpy(), data["x"])


def test_nulls_read_as_nan_and_none(tmp_path):
    path = tmp_path / "nulls.csv"
    path.write_text("a,b,s\n1,2.5,x\n,NaN,\n3,,z\n")
    back = mountscreen.read(path)
    assert back["a"].dtype == np.float64  # an integer column with a NULL
    np.testing.assert_array_equal(back["a"], [1.0, np.nan, 3.0])
    np.testing.assert_array_equal(back["b"], [2.5, np.nan, np.nan])
    assert list(back["s"]) == ["x", None, "z"]


def test_unknown_column_and_bad_files_are_input_errors(tmp_path):
    mountscreen.write(tmp_path / "t.parquet", {"alpha": np.zeros(3)})
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.read(tmp_path / "t.parquet", columns=["alpah"])
    assert caught.value.diagnostics[0]["hint"] == "did you mean 'alpha'?"
    (tmp_path / "junk.parquet").write_bytes(b"not parquet at all")
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.read(tmp_path / "junk.parquet")
    assert caught.value.diagnostics[0]["code"].startswith("parquet-")


def test_columns_of_different_lengths_are_refused(tmp_path):
    with pytest.raises(ValueError, match="rows"):
        mountscreen.write(tmp_path / "t.parquet", {"a": np.zeros(3), "b": np.zeros(4)})
    assert not (tmp_path / "t.parquet").exists()
