"""screen, compare, tune, rank, suggest against the `screen` program's --format json.

The CLI's JSON is the reference; the module must return the same dict whether the data
is the same Parquet file, a dict of NumPy arrays or a pandas DataFrame of its columns
(then only `dataset`, the data's name, and `scan`, how the file's chunks were read,
may differ).
"""

import re

import numpy as np
import pytest

from conftest import NOMINAL, RULES, cli_json, mountscreen, run_screen

BENCHMARK = RULES / "benchmark.req"
NEW = RULES / "new.req"


def without_source(result):
    """`result` without the keys that name the data or say how its file was read."""
    if isinstance(result, dict):
        return {k: without_source(v) for k, v in result.items() if k not in ("dataset", "scan")}
    if isinstance(result, list):
        return [without_source(v) for v in result]
    return result


@pytest.fixture(scope="module")
def arrays(nominal_dataset):
    return mountscreen.read(nominal_dataset)


def test_screen_of_a_parquet_file_equals_the_cli_json(nominal_dataset):
    expected = cli_json(BENCHMARK, nominal_dataset, "--limit-from", BENCHMARK, "--format", "json")
    assert mountscreen.screen(str(BENCHMARK), nominal_dataset, limit_from=BENCHMARK) == expected


def test_arrays_and_a_dataframe_screen_as_the_parquet_file(nominal_dataset, arrays):
    pandas = pytest.importorskip("pandas")
    expected = cli_json(BENCHMARK, nominal_dataset, "--limit", 380, "--format", "json")
    by_arrays = mountscreen.screen(BENCHMARK, arrays, limit=380)
    by_frame = mountscreen.screen(BENCHMARK, pandas.DataFrame(arrays), limit=380)
    assert by_arrays["dataset"] == "<arrays>" and by_frame["dataset"] == "<DataFrame>"
    assert without_source(by_arrays) == without_source(expected)
    assert without_source(by_frame) == without_source(expected)


def test_a_generated_dataset_in_memory_screens_as_the_cli_file(tmp_path):
    path = tmp_path / "lhs.parquet"
    run_screen("generate", NOMINAL, "-n", 6000, "--seed", 11, "--method", "lhs", "-o", path, "--quiet")
    data = mountscreen.generate(NOMINAL, n=6000, seed=11, method="lhs")
    expected = cli_json("compare", BENCHMARK, NEW, path, "--limit-from", BENCHMARK, "--format", "json")
    got = mountscreen.compare([BENCHMARK, NEW], data, limit_from=BENCHMARK)
    assert without_source(got) == without_source(expected)


def test_compare_with_sets_equals_the_cli(nominal_dataset):
    expected = cli_json("compare", BENCHMARK, NEW, nominal_dataset, "--set", "q=55", "--set",
                        "benchmark:c_max=12", "--limit", 370, "--format", "json")
    got = mountscreen.compare([BENCHMARK, NEW], nominal_dataset, sets={"q": 55, "benchmark:c_max": 12},
                              limit=370)
    assert got == expected


def test_rule_text_screens_as_its_file(tmp_path, arrays):
    text = "metric VDV\nparam top = 60\nrequire ea: EA_CG_z <= top\n"
    path = tmp_path / "ea.req"
    path.write_text(text)
    by_text = mountscreen.screen(text, arrays, percentile=90)
    by_file = mountscreen.screen(path, arrays, percentile=90)
    assert by_text["rules"] == "<rules>" and by_file["rules"] == str(path)
    by_text.pop("rules"), by_file.pop("rules")
    assert by_text == by_file


def test_explain_rows_are_the_cli_explain_table(tmp_path, nominal_dataset, arrays):
    pandas = pytest.importorskip("pandas")
    csv = tmp_path / "why.csv"
    run_screen(BENCHMARK, nominal_dataset, "--explain", csv)
    expected = pandas.read_csv(csv, float_precision="round_trip", keep_default_na=False, na_values=[""])
    rows = mountscreen.screen(BENCHMARK, arrays, explain=True)["rows"]
    assert list(rows) == list(expected.columns)
    np.testing.assert_array_equal(rows["id"], expected["id"].to_numpy())
    for c in ("included", "valid", "acceptable_at_limit"):
        np.testing.assert_array_equal(rows[c], expected[c].to_numpy(), err_msg=c)
    for c in ("VDV", "margin_ea", "margin_x_in_ry"):
        np.testing.assert_array_equal(rows[c], expected[c].to_numpy(), err_msg=c)
    first = expected["first_failing"].to_numpy()
    assert [None if x != x else x for x in first] == list(rows["first_failing"])


def test_tune_equals_the_cli(nominal_dataset, arrays):
    expected = cli_json("tune", NEW, nominal_dataset, "--param", "q", "--match-switchover", BENCHMARK,
                        "--format", "json")
    assert mountscreen.tune(NEW, nominal_dataset, "q", match_switchover=BENCHMARK) == expected
    assert mountscreen.tune(NEW, arrays, "q", match_switchover=BENCHMARK) == expected


def test_rank_and_suggest_equal_the_cli(nominal_dataset, arrays):
    expected = cli_json("rank", nominal_dataset, "--match-included", BENCHMARK, "--top", 5, "--format", "json")
    assert mountscreen.rank(nominal_dataset, match_included=BENCHMARK, top=5) == expected
    # Arrays carry no file metadata naming the varied parameters: they rank as quantities,
    # as the file's do with --params.
    expected = cli_json("rank", nominal_dataset, "--match-included", BENCHMARK, "--params", "--format", "json")
    got = mountscreen.rank(arrays, match_included=BENCHMARK, params=True)
    assert without_source(got) == without_source(expected)



def test_suggest_equals_the_cli(tmp_path, nominal_dataset):
    out = tmp_path / "suggested.req"
    expected = cli_json("suggest", nominal_dataset, "--match-included", BENCHMARK, "--top", 6, "--bootstrap", 20,
                        "-o", out, "--format", "json")
    cli_rule = out.read_text()
    got = mountscreen.suggest(nominal_dataset, match_included=BENCHMARK, top=6, bootstrap=20, out=out)
    assert got == expected
    # The same rule file, but for the comment line naming the command that made it.
    assert [l for l in out.read_text().splitlines() if "suggest" not in l] == \
        [l for l in cli_rule.splitlines() if "suggest" not in l]


def test_rule_errors_carry_their_positions_and_the_cli_text(tmp_path, nominal_dataset):
    path = tmp_path / "typo.req"
    path.write_text("metric VDV\nrequire ea: EA_CG_zz <= 60\n")
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.screen(path, nominal_dataset)
    _, stderr = run_screen(path, nominal_dataset, expect=2)
    assert str(caught.value) == stderr
    [d] = caught.value.diagnostics
    assert (d["code"], d["file"], d["line"], d["column"]) == ("unknown-name", str(path), 2, 13)
    assert d["hint"] == "did you mean 'EA_CG_z'?"


def test_a_string_column_is_known_but_not_numeric(arrays):
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.screen("metric VDV\nrequire s: status <= 1\n", arrays)
    assert caught.value.diagnostics[0]["file"] == "<rules>"


def test_bad_arguments_are_python_errors(arrays):
    with pytest.raises(TypeError):
        mountscreen.screen(BENCHMARK, 42)
    with pytest.raises(ValueError, match="rows"):
        mountscreen.screen(BENCHMARK, {"VDV": np.zeros(3), "EA_CG_z": np.zeros(4)})
    with pytest.raises(mountscreen.InputError) as caught:
        mountscreen.tune(NEW, arrays, "q")
    assert caught.value.diagnostics[0]["code"] == "tune-bad-option"


def test_contiguous_float64_arrays_are_not_copied():
    # NumPy reports its buffers to tracemalloc: a copy of a 8 MB column would show.
    import tracemalloc

    n = 1_000_000
    rng = np.random.default_rng(2)
    floats = {"VDV": rng.random(n) * 500, "EA_CG_z": rng.random(n) * 100, "Coupling_TX_RY": rng.random(n) * 20}
    ints = dict(floats, EA_CG_z=(floats["EA_CG_z"]).astype(np.int64))

    def peak(data):
        tracemalloc.start()
        mountscreen.screen(BENCHMARK, data, limit=380)
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    assert peak(floats) < 1_000_000
    assert peak(ints) >= 8 * n  # the int64 column is converted: the method sees copies


def without_timestamp(html):
    """The report without the time it was generated (the one line that differs)."""
    return re.sub(r"Generated \d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC", "Generated -", html)


def test_report_is_the_cli_report(nominal_dataset, tmp_path):
    cli = tmp_path / "cli.html"
    run_screen(BENCHMARK, nominal_dataset, "--limit", 380, "--report", cli,
               "--scatter", "Gamma_5_1_5,EA_CG_z", "--report-max-points", 500)
    ours = tmp_path / "ours.html"
    result = mountscreen.screen(str(BENCHMARK), nominal_dataset, limit=380, report=ours,
                                scatter=["Gamma_5_1_5,EA_CG_z"], report_max_points=500)
    assert without_timestamp(ours.read_text()) == without_timestamp(cli.read_text())
    assert result == cli_json(BENCHMARK, nominal_dataset, "--limit", 380, "--format", "json")


def test_compare_report_is_the_cli_report(nominal_dataset, tmp_path):
    cli = tmp_path / "cli.html"
    run_screen("compare", BENCHMARK, NEW, nominal_dataset, "--report", cli)
    ours = tmp_path / "ours.html"
    mountscreen.compare([str(BENCHMARK), str(NEW)], nominal_dataset, report=ours)
    assert "Summary (Table 2)" in ours.read_text()
    assert without_timestamp(ours.read_text()) == without_timestamp(cli.read_text())


def test_report_options_are_checked(nominal_dataset, tmp_path):
    with pytest.raises(mountscreen.InputError) as e:
        mountscreen.screen(BENCHMARK, nominal_dataset, scatter=["Gamma_5_1_5,EA_CG_z"])
    assert e.value.diagnostics[0]["code"] == "report-bad-option"
    with pytest.raises(mountscreen.InputError) as e:
        mountscreen.screen(BENCHMARK, nominal_dataset, report=tmp_path / "r.html",
                           scatter=["Gama_5_1_5,EA_CG_z"])
    assert e.value.diagnostics[0]["code"] == "report-unknown-column"
    assert list(tmp_path.iterdir()) == []  # nothing written
