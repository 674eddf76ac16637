"""mountscreen.analyze against `screen analyze --json`."""

import math
import tomllib

import pytest

from conftest import NOMINAL, cli_json, mountscreen, run_screen, same


def test_nominal_setup_equals_the_cli_json():
    expected = cli_json("analyze", "--json", NOMINAL)
    got = mountscreen.analyze(str(NOMINAL))
    assert list(got) == list(expected)  # same keys in the same (schema) order
    assert same(got, expected)
    assert got["status"] == "ok"


def test_path_text_and_dict_give_the_same_analysis():
    by_path = mountscreen.analyze(NOMINAL)  # a pathlib.Path
    by_text = mountscreen.analyze(NOMINAL.read_text())
    with open(NOMINAL, "rb") as f:
        by_dict = mountscreen.analyze(tomllib.load(f))
    assert same(by_text, by_path)
    assert same(by_dict, by_path)


def test_a_dict_takes_numpy_values():
    np = pytest.importorskip("numpy")
    with open(NOMINAL, "rb") as f:
        setup = tomllib.load(f)
    expected = mountscreen.analyze(setup)
    setup["powertrain"]["mass"] = np.float64(setup["powertrain"]["mass"])
    setup["mount"][0]["stiffness"] = np.array(setup["mount"][0]["stiffness"])
    assert same(mountscreen.analyze(setup), expected)


def test_an_undefined_setup_gives_nan_where_the_cli_writes_null(tmp_path):
    # One mount stiff only vertically: K is singular, every quantity undefined.
    path = tmp_path / "singular.toml"
    path.write_text(
        "[powertrain]\nmass = 275.0\ninertia = [[20.0,0,0],[0,10.0,0],[0,0,17.0]]\n"
        "cg = [0.0, 0.0, 0.0]\n\n[[mount]]\nname = \"only\"\nposition = [0.0, 0.0, 100.0]\n"
        "stiffness = [0.0, 0.0, 400.0]\ndamping = [0.0, 0.0, 1.0]\n"
    )
    expected = cli_json("analyze", "--json", path)
    got = mountscreen.analyze(path)
    assert got["status"] == expected["status"] != "ok"
    assert math.isnan(got["VDV"]) and expected["VDV"] is None
    assert same(got, expected)


def test_errors_carry_their_positions_and_the_cli_text(tmp_path):
    text = NOMINAL.read_text().replace("mass = 275.0", "mass = -275.0")
    line = 1 + text.splitlines().index("mass = -275.0")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.analyze(path)
    _, cli_stderr = run_screen("analyze", path, expect=2)
    assert str(caught.value) == cli_stderr
    [d] = caught.value.diagnostics
    assert d["file"] == str(path) and d["line"] == line and d["column"] == len("mass = ") + 1
    assert d["code"].startswith("setup-") and d["message"] and "hint" in d
    assert isinstance(caught.value, ValueError)


def test_a_dict_error_points_into_its_toml_text():
    with open(NOMINAL, "rb") as f:
        setup = tomllib.load(f)
    del setup["powertrain"]["mass"]
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.analyze(setup)
    d = caught.value.diagnostics[0]
    assert d["code"] == "setup-missing-key" and d["file"] == "<setup dict>"
    assert "mass" in d["message"]


def test_a_value_toml_cannot_hold_is_a_type_error():
    with pytest.raises(TypeError, match=r"setup\['powertrain'\]\['mass'\]"):
        mountscreen.analyze({"powertrain": {"mass": object()}})
