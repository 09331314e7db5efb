"""A squad in one command: assess and optimize many directories; export for other tools."""

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from vaultlib import cli, film, squad

DATA = film.data_dir()
FAST = ["--starts", "2", "--maxiter", "3", "--seed", "7"]


@pytest.fixture(scope="module")
def squad_dirs(tmp_path_factory):
    """Two gymnasts as directories (same trial names in both), one bad trial in the second."""
    root = tmp_path_factory.mktemp("squad")
    for name, trials in (("anna", ("trial1", "trial2")), ("ben", ("trial1", "trial3"))):
        (root / name).mkdir()
        for t in trials:
            for ext in (".csv", ".json"):
                shutil.copy(DATA / f"{t}{ext}", root / name / f"{t}{ext}")
    bad = root / "ben" / "broken.json"
    meta = json.loads((root / "ben" / "trial3.json").read_text())
    meta["data_file"] = "missing.csv"
    bad.write_text(json.dumps(meta))
    return root


def test_assess_keeps_going_and_keys_rows_by_file(squad_dirs, tmp_path, capsys):
    out = tmp_path / "squad.csv"
    code = cli.main(["assess", str(squad_dirs / "anna"), str(squad_dirs / "ben"), "-o", str(out)])
    assert code == 1  # one trial failed
    assert "1 row(s) failed" in capsys.readouterr().err
    table = pd.read_csv(out, index_col="file")
    assert len(table) == 5 and table.index.is_unique
    assert (table["trial"] == "trial1").sum() == 2  # equal names do not collapse
    bad = table.loc[str(squad_dirs / "ben" / "broken.json")]
    assert bad["status"].startswith("error: ") and "missing.csv" in bad["status"]
    assert np.isnan(bad["THC"])
    ok = table[table["status"] == "ok"]
    assert set(ok["subject"]) == {"anna", "ben"}
    direct = squad.assess_many([DATA])
    row = str(DATA / "trial2.json")
    np.testing.assert_allclose(
        table.loc[str(squad_dirs / "anna" / "trial2.json"), direct.columns[3:]].astype(float),
        direct.loc[row, direct.columns[3:]].astype(float),
    )


def test_assess_json_and_table(squad_dirs, tmp_path, capsys):
    out = tmp_path / "a.json"
    assert cli.main(["assess", str(squad_dirs / "anna"), "--format", "json", "-o", str(out)]) == 0
    records = json.loads(out.read_text())
    assert [r["trial"] for r in records] == ["trial1", "trial2"]
    assert all(r["status"] == "ok" for r in records)
    capsys.readouterr()
    assert cli.main(["assess", str(squad_dirs / "anna")]) == 0
    text = capsys.readouterr().out
    assert "Butterworth cut-off 6 Hz" in text and "trial2.json" in text


def test_subject_keys_group_gymnasts_in_one_directory(tmp_path):
    for t, who in (("trial1", "Anna"), ("trial2", "Ben"), ("trial3", "Anna")):
        shutil.copy(DATA / f"{t}.csv", tmp_path / f"{t}.csv")
        meta = json.loads((DATA / f"{t}.json").read_text())
        meta["subject"] = who
        (tmp_path / f"{t}.json").write_text(json.dumps(meta))
    groups, bad = squad.gymnasts([tmp_path])
    assert bad == {} and sorted(groups) == ["Anna", "Ben"]
    assert [p.name for p in groups["Anna"]] == ["trial1.json", "trial3.json"]
    meta["subject"] = ""
    (tmp_path / "trial3.json").write_text(json.dumps(meta))
    groups, bad = squad.gymnasts([tmp_path])
    assert "'subject' must be a non-empty string" in bad[str(tmp_path / "trial3.json")]


def test_task_seed_depends_on_the_name_and_seed_only():
    assert squad.task_seed(0, "anna") == squad.task_seed(0, "anna")
    assert len({squad.task_seed(0, "anna"), squad.task_seed(0, "ben"),
                squad.task_seed(1, "anna")}) == 3  # fmt: skip


def test_optimize_parallel_equals_serial_bit_for_bit(squad_dirs, tmp_path, capsys):
    pytest.importorskip("joblib")
    pytest.importorskip("tqdm")
    dirs = [str(squad_dirs / "anna"), str(squad_dirs / "ben")]
    one, two = tmp_path / "one.csv", tmp_path / "two.csv"
    assert cli.main(["optimize", *dirs, "--jobs", "1", "-o", str(one), *FAST]) == 1  # ben's bad
    assert cli.main(["optimize", *dirs, "--jobs", "2", "-o", str(two), *FAST]) == 1
    assert "gymnasts" in capsys.readouterr().err  # the progress bar
    assert one.read_bytes() == two.read_bytes()
    table = pd.read_csv(one, index_col="subject")
    assert table.loc["anna", "status"] == "ok" and np.isfinite(table.loc["anna", "J"])
    assert table.loc["ben", "status"].startswith("error: trial(s) do not load")
    assert len(json.loads(table.loc["anna", "x"])) == 43
    # the take-off a coach reads, and the flight it predicts, beside J
    for k in ("HCMTO", "VVTO", "HVTO", "AHD", "AMPSF", "THC", "HCM", "DPSF", "TPSF"):
        assert np.isfinite(table.loc["anna", k]), k
    assert 0.5 < table.loc["anna", "TPSF"] < 2 and table.loc["anna", "AMPSF"] < 0


def test_optimize_on_a_dask_local_cluster_equals_serial(squad_dirs, tmp_path):
    pytest.importorskip("joblib")
    distributed = pytest.importorskip("distributed")
    anna = [squad_dirs / "anna"]
    serial = squad.optimize_squad(anna, jobs=1, seed=7, starts=2, maxiter=3, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:  # fmt: skip
        remote = squad.optimize_squad(anna, seed=7, starts=2, maxiter=3, progress=False,
                                      scheduler=cluster.scheduler_address)  # fmt: skip
    pd.testing.assert_frame_equal(serial, remote)


def test_optimize_refuses_other_outputs(squad_dirs, tmp_path, capsys):
    assert cli.main(["optimize", str(squad_dirs / "anna"), "-o", str(tmp_path / "x.txt")]) == 1
    assert "-o must end in .csv or .json" in capsys.readouterr().err


@pytest.mark.parametrize("to", ["trc", "csv", "mot"])
def test_export_writes_one_file_a_trial(to, tmp_path, capsys):
    assert cli.main(["export", str(DATA), "--to", to, "-o", str(tmp_path)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"trial{k}.{to}" for k in (1, 2, 3)]
    assert cli.main(["export", str(DATA), "--to", to, "-o", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "exists" in err and "nothing was written" in err and "--force" in err


def test_import_accepts_unit_aliases_and_refuses_unknown_ones(tmp_path, capsys):
    code = cli.main(["import", "x.csv", "--units", "furlong", "--mass", "60",
                     "--horse-end-x", "3.6"])  # fmt: skip
    assert code == 2 and "--units: unit 'furlong' is not known" in capsys.readouterr().err
    args = cli.parser().parse_args(["import", "x.csv", "--units", "px", "--plane=-ZY",
                                    "--mass", "60", "--horse-end-x", "3.6"])  # fmt: skip
    assert args.units == "pixel" and args.plane == "-ZY"


def test_optimize_reports_the_limits_of_each_optimum(squad_dirs, tmp_path, capsys):
    pytest.importorskip("joblib")
    pytest.importorskip("tqdm")
    out = tmp_path / "limits.csv"
    code = cli.main(["optimize", str(squad_dirs / "anna"), "-o", str(out), "--limits", "2",
                     "--starts", "2", "--maxiter", "30", "--seed", "7"])  # fmt: skip
    assert code == 0
    text = capsys.readouterr().out
    table = pd.read_csv(out, index_col="subject")
    row = table.loc["anna"]
    assert "limit_3" not in table.columns and {"limit_1", "limit_2_gain_cm"} <= set(table)
    assert isinstance(row["limit_1"], str) and row["limit_1_gain_cm"] > 0  # it binds and pays
    assert row["limit_1_table"].startswith(("Table IV.", "eq"))
    assert f"anna: {row['limit_1']} ({row['limit_1_table']})" in text
    assert cli.main(["optimize", str(squad_dirs / "anna"), "-o", str(out), "--limits", "0",
                     *FAST, "--force"]) == 0  # fmt: skip
    assert not any(c.startswith("limit_") for c in pd.read_csv(out).columns)
