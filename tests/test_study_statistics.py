"""Tests of the study statistics: paired tests against scipy and by hand, Tukey's fences, Holm,
results CSV reading, questionnaire scoring, session-log import and the ``canalsa study`` commands."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from scipy import stats
from typer.testing import CliRunner

from canalsa.core.build import canal_from_directrix
from canalsa.control import Intent, SessionLog, SharedController
from canalsa.errors import ConfigError, FormatError
from canalsa.core.mapping import ViewFrame, mapping_from_name
from canalsa.study import (
    compare_conditions,
    holm_adjust,
    import_logs,
    paired_test,
    rank_biserial,
    read_results,
    score_tlx,
    score_use,
    tukey_fences,
    write_results,
)
from canalsa.study.cli import study_app
from canalsa.study.statistics import T_TEST, WILCOXON
from canalsa.study.tables import comparison_markdown
from canalsa.study.session_measures import summarize_session


def write_csv(path, header, rows):
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)
    return path


def invoke(*args):
    return CliRunner().invoke(study_app, [str(a) for a in args], env={"COLUMNS": "220"})


# ------------------------------------------------------------------------ paired tests
def test_normal_differences_choose_the_paired_t_test_checked_by_hand_and_against_scipy():
    a = [10.0, 12.0, 9.0, 11.0, 13.0]
    b = [12.0, 13.0, 12.0, 12.0, 16.0]  # d = 2, 1, 3, 1, 3: mean 2, SD 1
    result = paired_test(a, b)
    assert result.test == T_TEST
    assert result.normality_p == pytest.approx(stats.shapiro(np.subtract(b, a)).pvalue) and result.normality_p > 0.05
    assert result.statistic == pytest.approx(2.0 / (1.0 / math.sqrt(5.0)))  # t = mean / (SD / sqrt n)
    assert result.df == 4
    assert result.p_value == pytest.approx(2.0 * stats.t.sf(2.0 * math.sqrt(5.0), 4))
    assert result.p_value == pytest.approx(stats.ttest_rel(b, a).pvalue)
    assert result.effect_size == pytest.approx(2.0) and result.effect_size_name == "d_z"


def test_non_normal_differences_choose_wilcoxon_checked_by_hand_and_against_scipy():
    a = np.zeros(10)
    b = np.array([-1.0, 2, 3, 4, 5, 6, 7, 8, 9, 100])  # ranks 1..10; only rank 1 is negative
    result = paired_test(a, b)
    assert result.normality_p < 0.05
    assert result.test == WILCOXON and result.df is None
    reference = stats.wilcoxon(b - a)
    assert result.statistic == pytest.approx(reference.statistic) == 1.0  # min(R+ = 54, R- = 1)
    # Exact null distribution: 2 of the 2^10 sign patterns have R- <= 1, two-sided.
    assert result.p_value == pytest.approx(reference.pvalue) == pytest.approx(2 * 2 / 1024)
    assert result.effect_size == pytest.approx((54 - 1) / 55)
    assert result.effect_size_name == "rank-biserial r"


def test_the_test_can_be_forced_either_way():
    normal_a, normal_b = [10.0, 12.0, 9.0, 11.0, 13.0], [12.0, 13.0, 12.0, 12.0, 16.0]
    forced = paired_test(normal_a, normal_b, test="wilcoxon")
    assert forced.test == WILCOXON and forced.normality_p > 0.05  # Shapiro-Wilk says t, still reported
    assert forced.p_value == pytest.approx(stats.wilcoxon(np.subtract(normal_b, normal_a)).pvalue)
    skewed = np.array([-1.0, 2, 3, 4, 5, 6, 7, 8, 9, 100])
    as_t = paired_test(np.zeros(10), skewed, test="t")
    assert as_t.test == T_TEST and as_t.normality_p < 0.05 and as_t.df == 9
    assert as_t.p_value == pytest.approx(stats.ttest_rel(skewed, np.zeros(10)).pvalue)
    assert paired_test(np.zeros(10), skewed, test="auto").test == WILCOXON
    with pytest.raises(ConfigError, match="unknown test 'z'"):
        paired_test(normal_a, normal_b, test="z")


def test_compare_forces_the_test_per_measure_as_the_paper_did(tmp_path):
    table = read_results(write_csv(tmp_path / "r.csv", HEADER, study_rows(np.random.default_rng(3))))
    auto = compare_conditions(table)
    forced = compare_conditions(table, tests={"completion_time": "wilcoxon", "objects": "t"})
    assert forced.forced_tests == (("completion_time", "wilcoxon"), ("objects", "t")) and auto.forced_tests == ()
    for c in forced.comparisons:
        assert c.test.test == (WILCOXON if c.measure == "completion_time" else T_TEST)
    everything = compare_conditions(table, tests="wilcoxon")
    assert {c.test.test for c in everything.comparisons} == {WILCOXON}
    with pytest.raises(ConfigError, match="not compared"):
        compare_conditions(table, measures=["objects"], tests={"completion_time": "t"})
    with pytest.raises(ConfigError, match="unknown test"):
        compare_conditions(table, tests={"objects": "anova"})
    out = tmp_path / "out"
    result = invoke("compare", tmp_path / "r.csv", "--test", "objects=t", "--test", "completion_time=wilcoxon", "--output", out)
    assert result.exit_code == 0, result.output
    assert "Test forced (not chosen by Shapiro–Wilk) for completion_time: Wilcoxon signed-rank; objects: paired t-test" in (
        out / "comparison.md"
    ).read_text()


def test_rank_biserial_drops_zero_differences_and_averages_tied_ranks():
    # Non-zero |d| = 1, 1, 2 -> ranks 1.5, 1.5, 3; signs -, +, +.
    assert rank_biserial([0.0, -1.0, 1.0, 2.0]) == pytest.approx((4.5 - 1.5) / 6.0)
    with pytest.raises(ConfigError, match="zero"):
        rank_biserial([0.0, 0.0])


@pytest.mark.parametrize(
    ("a", "b", "message"),
    [
        ([1.0, 2.0], [2.0, 3.5], "only 2 pairs"),
        ([1.0, 2.0, 3.0], [2.0, 3.0, 4.0], "every difference equals 1"),
        ([1.0, 2.0, 3.0], [1.0, 2.0], "equal length"),
        ([1.0, math.nan, 3.0], [1.0, 2.0, 3.0], "finite"),
    ],
)
def test_paired_test_refuses_what_no_test_can_answer(a, b, message):
    with pytest.raises(ConfigError, match=message):
        paired_test(a, b)


def test_tukey_fences_by_hand():
    fences = tukey_fences([1.0, 2.0, 3.0, 4.0, 100.0])
    assert (fences.q1, fences.q3, fences.lower, fences.upper) == (2.0, 4.0, -1.0, 7.0)
    assert fences.outside([1.0, 2.0, 3.0, 4.0, 100.0]).tolist() == [False, False, False, False, True]
    assert fences.outside([-1.0, -1.5, 7.0]).tolist() == [False, True, False]  # the fences themselves are inside


def test_holm_adjustment_by_hand():
    # Sorted 0.01, 0.03, 0.04 times 3, 2, 1 = 0.03, 0.06, 0.04 -> monotone 0.03, 0.06, 0.06.
    assert holm_adjust([0.01, 0.04, 0.03]) == pytest.approx((0.03, 0.06, 0.06))
    assert holm_adjust([0.5, 0.6]) == pytest.approx((1.0, 1.0))
    assert holm_adjust([0.02]) == pytest.approx((0.02,))
    with pytest.raises(ConfigError):
        holm_adjust([0.2, 1.5])


# ---------------------------------------------------------------- results CSV, compare
def study_rows(rng, participants=12, conditions=("fixed", "dynamic"), tasks=("relocation", "laundry")):
    rows = []
    for p in range(participants):
        for task in tasks:
            skill = rng.normal(0.0, 20.0)
            for k, condition in enumerate(conditions):
                rows.append([f"P{p:02d}", condition, task, 260.0 - 30.0 * k + skill + rng.normal(0.0, 10.0),
                             2.5 + 0.25 * k + rng.normal(0.0, 0.3), "ok"])  # fmt: skip
    return rows


HEADER = ["participant", "condition", "task", "completion_time", "objects", "notes"]


def test_compare_pairs_participants_drops_missing_pairs_and_matches_scipy(tmp_path):
    rows = study_rows(np.random.default_rng(3))
    rows = [r for r in rows if not (r[0] == "P04" and r[1] == "dynamic" and r[2] == "relocation")]
    rows[0][3] = ""  # P00 fixed relocation completion_time missing
    rows[0][4] = "NA"
    rows.append(["P20", "fixed", "relocation", "300", "3", "only one condition"])
    table = read_results(write_csv(tmp_path / "results.csv", HEADER, rows))
    assert table.measures == ("completion_time", "objects") and table.ignored_columns == ("notes",)
    assert table.conditions == ("fixed", "dynamic") and table.tasks == ("relocation", "laundry")
    study = compare_conditions(table)
    assert not study.pairwise and len(study.comparisons) == 4
    (time,) = [c for c in study.comparisons if c.task == "relocation" and c.measure == "completion_time"]
    assert set(time.dropped) == {"P00", "P04", "P20"} and time.n == 10
    fixed = {r.participant: r.values["completion_time"] for r in table.rows if r.task == "relocation" and r.condition == "fixed"}
    dynamic = {r.participant: r.values["completion_time"] for r in table.rows if r.task == "relocation" and r.condition == "dynamic"}
    xa = np.array([fixed[p] for p in time.participants])
    xb = np.array([dynamic[p] for p in time.participants])
    assert time.a.mean == pytest.approx(xa.mean()) and time.a.sd == pytest.approx(xa.std(ddof=1))
    assert time.b.median == pytest.approx(np.median(xb))
    assert time.mean_difference == pytest.approx((xb - xa).mean()) and time.mean_difference < 0
    normal = stats.shapiro(xb - xa).pvalue > 0.05
    reference = stats.ttest_rel(xb, xa) if normal else stats.wilcoxon(xb - xa)
    assert time.test.test == (T_TEST if normal else WILCOXON)
    assert time.test.p_value == pytest.approx(reference.pvalue) and time.test.p_value < 0.05
    assert time.test.effect_size < 0  # the later condition (dynamic) is faster
    (laundry,) = [c for c in study.comparisons if c.task == "laundry" and c.measure == "objects"]
    assert laundry.dropped == () and laundry.n == 12


def test_outliers_are_flagged_per_condition_not_removed(tmp_path):
    rows = [[f"P{i}", c, "t", v] for i, (x, y) in enumerate(zip([10, 11, 12, 13, 14, 60], [9, 10, 11, 12, 13, 14]))
            for c, v in (("A", x), ("B", y))]  # fmt: skip
    study = compare_conditions(read_results(write_csv(tmp_path / "r.csv", ["participant", "condition", "task", "m"], rows)))
    (c,) = study.comparisons
    assert c.a.outliers == ("P5",) and c.b.outliers == ()
    assert c.n == 6 and c.a.mean == pytest.approx(120 / 6)


def test_three_conditions_are_compared_pairwise_with_holm_within_each_task_and_measure(tmp_path):
    rows = study_rows(np.random.default_rng(5), conditions=("fixed", "dynamic", "view-aligned"), tasks=("relocation",))
    table = read_results(write_csv(tmp_path / "results.csv", HEADER, rows), measures=["completion_time"])
    study = compare_conditions(table, correction="holm")
    assert study.pairwise and study.conditions == ("fixed", "dynamic", "view-aligned")
    pairs = [(c.condition_a, c.condition_b) for c in study.comparisons]
    assert pairs == [("fixed", "dynamic"), ("fixed", "view-aligned"), ("dynamic", "view-aligned")]
    assert [c.p_adjusted for c in study.comparisons] == pytest.approx(holm_adjust([c.test.p_value for c in study.comparisons]))
    markdown = comparison_markdown(study)
    assert "3 conditions: each pair is compared (3 comparisons per task and measure)" in markdown
    assert "Holm-corrected" in markdown and "| p (Holm) |" in markdown
    chosen = compare_conditions(table, conditions=["view-aligned", "fixed"])
    (only,) = chosen.comparisons
    assert (only.condition_a, only.condition_b) == ("view-aligned", "fixed") and only.p_adjusted is None


def test_comparisons_without_a_defined_test_say_why(tmp_path):
    rows = [["P1", "A", 1, 5], ["P1", "B", 2, 5], ["P2", "A", 3, 5], ["P2", "B", 5, 5], ["P3", "A", 4, 5], ["P3", "B", 5, 5]]
    table = read_results(write_csv(tmp_path / "r.csv", ["participant", "condition", "m", "same"], rows))
    assert table.tasks == ("all",)
    study = compare_conditions(table)
    by_measure = {c.measure: c for c in study.comparisons}
    assert by_measure["m"].test is not None
    assert by_measure["same"].test is None and "every difference equals 0" in by_measure["same"].note
    few = compare_conditions(read_results(write_csv(tmp_path / "few.csv", ["participant", "condition", "m", "same"], rows[:4])))
    assert few.comparisons[0].test is None and "only 2 pairs" in few.comparisons[0].note
    assert "none: only 2 pairs" in comparison_markdown(few)


@pytest.mark.parametrize(
    ("header", "rows", "kwargs", "message"),
    [
        (HEADER, [["P1", "A", "t", "1.5", "2", ""], ["P1", "B", "t", "fast", "2", ""]], {"measures": ["completion_time"]},
         "line 3: completion_time = 'fast' is not a number"),
        (HEADER, [["P1", "A", "t", "1", "2", ""], ["P1", "A", "t", "2", "2", ""]], {},
         "line 3 repeats participant 'P1', condition 'A', task 't' of line 2"),
        (HEADER, [["P1", "A", "t", "1", "2", ""], ["P1", "B", "t", "2"]], {}, "line 3 has 4 cells, the header has 6"),
        (HEADER, [["P1", "A", "t", "nan", "2", ""]], {"measures": ["completion_time"]}, "line 2: completion_time = 'nan' is not finite"),
        (HEADER, [["", "A", "t", "1", "2", ""]], {}, "line 2: participant is empty"),
        (HEADER, [["P1", "A", "t", "1", "2", ""]], {"condition_col": "mapping"}, "line 1: no column 'mapping'"),
        (HEADER, [["P1", "A", "t", "1", "2", ""]], {"measures": ["speed"]}, "no measure column ['speed']"),
        (HEADER, [], {}, "no rows"),
        (["participant", "participant"], [["P1", "P2"]], {}, "repeated"),
    ],
)
def test_bad_results_csv_raises_format_error_with_the_line(tmp_path, header, rows, kwargs, message):
    path = write_csv(tmp_path / "bad.csv", header, rows)
    with pytest.raises(FormatError, match=message.replace("[", r"\[").replace("]", r"\]")) as error:
        read_results(path, **kwargs)
    assert str(path) in str(error.value)


def test_empty_file_and_unknown_condition_are_reported(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(FormatError, match="empty"):
        read_results(empty)
    table = read_results(write_csv(tmp_path / "r.csv", HEADER, study_rows(np.random.default_rng(0), participants=3)))
    with pytest.raises(ConfigError, match="unknown measure or condition"):
        compare_conditions(table, conditions=["fixed", "joystick"])
    with pytest.raises(ConfigError, match="two or more"):
        compare_conditions(table, conditions=["fixed"])


def test_results_round_trip_through_csv(tmp_path):
    table = read_results(write_csv(tmp_path / "r.csv", HEADER, study_rows(np.random.default_rng(1), participants=4)))
    again = read_results(write_results(table.rows, tmp_path / "copy.csv", table.measures))
    assert [(r.participant, r.condition, r.task) for r in again.rows] == [(r.participant, r.condition, r.task) for r in table.rows]
    assert [r.values for r in again.rows] == [r.values for r in table.rows]  # repr keeps every digit


def test_compare_command_prints_and_writes_markdown_csv_and_box_plots(tmp_path):
    rows = study_rows(np.random.default_rng(7))
    rows = [r for r in rows if not (r[0] == "P01" and r[1] == "fixed")]
    results = write_csv(tmp_path / "results.csv", HEADER, rows)
    out = tmp_path / "out"
    result = invoke("compare", results, "--measure", "completion_time", "--output", out)
    assert result.exit_code == 0, result.output
    assert "completion_time" in result.output and "objects" not in result.output
    assert "warning" in result.output and "P01" in result.output  # CliRunner mixes stderr in
    assert (out / "comparison_relocation.png").stat().st_size > 5000
    assert (out / "comparison_laundry.png").is_file()
    markdown = (out / "comparison.md").read_text()
    assert "## relocation" in markdown and "| fixed (mean ± SD) | dynamic (mean ± SD) |" in markdown
    with open(out / "comparison.csv", newline="") as handle:
        written = list(csv.DictReader(handle))
    assert [(r["task"], r["measure"]) for r in written] == [("relocation", "completion_time"), ("laundry", "completion_time")]
    study = compare_conditions(read_results(results, measures=["completion_time"]))
    for row, comparison in zip(written, study.comparisons):
        assert float(row["p_value"]) == pytest.approx(comparison.test.p_value)
        assert row["test"] == comparison.test.test and int(row["n"]) == 11 and row["dropped"] == "P01"
    bad = invoke("compare", write_csv(tmp_path / "bad.csv", HEADER, [["P1", "A", "t", "x", "1", ""]]), "-m", "completion_time")
    assert isinstance(bad.exception, FormatError)


# ---------------------------------------------------------------------- questionnaires
TLX_HEADER = ["participant", "condition", "mental", "physical", "temporal", "performance", "effort", "frustration"]


def test_raw_tlx_is_the_mean_of_the_six_subscales(tmp_path):
    path = write_csv(tmp_path / "tlx.csv", TLX_HEADER, [
        ["P1", "fixed", 70, 20, 45, 30, 65, 50],
        ["P1", "dynamic", 40, 15, 30, 10, 35, 20],
    ])  # fmt: skip
    table = score_tlx(path).table
    assert table.measures == ("tlx_mental", "tlx_physical", "tlx_temporal", "tlx_performance", "tlx_effort",
                              "tlx_frustration", "tlx_raw")  # fmt: skip
    fixed, dynamic = table.rows
    assert fixed.values["tlx_raw"] == pytest.approx(280 / 6) and dynamic.values["tlx_raw"] == pytest.approx(150 / 6)
    reversed_ = score_tlx(path, performance_reversed=True).table.rows[0]
    assert reversed_.values["tlx_performance"] == 70.0
    assert reversed_.values["tlx_raw"] == pytest.approx((70 + 20 + 45 + 70 + 65 + 50) / 6)


def test_tlx_on_the_20_mark_scale_is_scored_times_5(tmp_path):
    path = write_csv(tmp_path / "tlx.csv", ["participant", "condition", "task"] + [f"tlx_{n}" for n in TLX_HEADER[2:]],
                     [["P1", "fixed", "laundry", 14, 4, 9, 6, 13, 10]])  # fmt: skip
    (row,) = score_tlx(path, scale=20, prefix="tlx_").table.rows
    assert row.task == "laundry" and row.values["tlx_mental"] == 70.0
    assert row.values["tlx_raw"] == pytest.approx(280 / 6)


@pytest.mark.parametrize(
    ("answers", "scale", "message"),
    [
        ([70, 20, 37, 30, 65, 50], 100, "line 3: temporal = 37 is not a valid answer. On the 100 scale answers are 0, 5"),
        ([70, 20, 45, 30, 105, 50], 100, "line 3: effort = 105 is not a valid answer"),
        ([14, 4, 9, 6, 21, 10], 20, "line 3: effort = 21 is not a valid answer. On the 20 scale"),
        ([14, 4, 9.5, 6, 13, 10], 20, "line 3: temporal = 9.5 is not a valid answer"),
        ([70, "", 45, 30, 65, 50], 100, "line 3: physical is not answered"),
    ],
)
def test_off_scale_tlx_answers_name_the_line_and_the_allowed_values(tmp_path, answers, scale, message):
    good = [0, 0, 0, 0, 0, 0]
    path = write_csv(tmp_path / "tlx.csv", TLX_HEADER, [["P1", "A", *good], ["P2", "A", *answers]])
    with pytest.raises(FormatError, match=message):
        score_tlx(path, scale=scale)


def test_tlx_needs_every_subscale_and_a_known_scale(tmp_path):
    path = write_csv(tmp_path / "tlx.csv", TLX_HEADER[:-1], [["P1", "A", 0, 0, 0, 0, 0]])
    with pytest.raises(FormatError, match="no column \\['frustration'\\]"):
        score_tlx(path)
    with pytest.raises(ConfigError, match="scale"):
        score_tlx(path, scale=10)


def test_use_scores_each_subscale_present_as_the_mean_of_its_items(tmp_path):
    ease_of_use = [f"use_{i}" for i in range(9, 20)]
    learning = [f"use_{i}" for i in range(20, 24)]
    satisfaction = [f"use_{i}" for i in range(24, 31)]
    header = ["participant", "condition", *ease_of_use, *learning, *satisfaction]
    answers = [7, 6, 6, 5, 4, 5, 7, 6, 5, 6, 4] + [7, 7, 6, 6] + [5, 6, 6, 4, 3, 2, 6]
    path = write_csv(tmp_path / "use.csv", header, [["P1", "dynamic", *answers], ["P1", "fixed", *([4] * 22)]])
    scores = score_use(path)
    assert scores.table.measures == ("use_ease_of_use", "use_ease_of_learning", "use_satisfaction")
    assert scores.columns["use_ease_of_learning"] == tuple(learning)
    dynamic, fixed = scores.table.rows
    assert dynamic.values["use_ease_of_use"] == pytest.approx(61 / 11)
    assert dynamic.values["use_ease_of_learning"] == pytest.approx(26 / 4)
    assert dynamic.values["use_satisfaction"] == pytest.approx(32 / 7)
    assert set(fixed.values.values()) == {4.0}


@pytest.mark.parametrize(("bad", "points"), [("8", 7), ("0", 7), ("3.5", 7), ("6", 5), ("yes", 7)])
def test_out_of_range_use_answers_name_the_line(tmp_path, bad, points):
    path = write_csv(tmp_path / "use.csv", ["participant", "condition", "use_1", "use_9"],
                     [["P1", "A", 1, 2], ["P2", "A", 3, bad]])  # fmt: skip
    with pytest.raises(FormatError, match="line 3: use_9 = "):
        score_use(path, points=points)


def test_use_without_item_columns_is_refused(tmp_path):
    path = write_csv(tmp_path / "use.csv", ["participant", "condition", "easy"], [["P1", "A", 3]])
    with pytest.raises(FormatError, match="no USE item column"):
        score_use(path)


def test_questionnaire_commands_score_and_compare(tmp_path):
    rng = np.random.default_rng(11)
    rows = []
    for p in range(8):
        for condition, offset in (("fixed", 4), ("dynamic", 0)):
            rows.append([f"P{p}", condition, *(5 * int(np.clip(rng.integers(4, 12) + offset, 0, 20)) for _ in range(6))])
    tlx_path = write_csv(tmp_path / "tlx.csv", TLX_HEADER, rows)
    result = invoke("tlx", tlx_path, "--output", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert "tlx_raw" in result.output and "mean of mental, physical" in result.output
    scores = read_results(tmp_path / "out" / "tlx_scores.csv")
    assert scores.measures[-1] == "tlx_raw" and len(scores.rows) == 16
    assert (tmp_path / "out" / "tlx.md").is_file() and (tmp_path / "out" / "tlx_all.png").is_file()
    use_rows = [[f"P{p}", c, *(int(rng.integers(1, 8)) for _ in range(4))] for p in range(6) for c in ("fixed", "dynamic")]
    use_path = write_csv(tmp_path / "use.csv", ["participant", "condition", "use_20", "use_21", "use_22", "use_23"], use_rows)
    result = invoke("use", use_path, "--output", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert "use_ease_of_learning" in (tmp_path / "out" / "use.md").read_text()
    bad = invoke("tlx", tlx_path, "--scale", "20", "--output", tmp_path / "out")
    assert isinstance(bad.exception, FormatError) and "line 2" in str(bad.exception)


# ------------------------------------------------------------------------- import-log
def straight_canal():
    return canal_from_directrix(np.c_[np.full(41, 0.5), np.linspace(-0.1, 0.1, 41), np.full(41, 0.3)], 0.03)


def controller_log(mapping: str, push: float) -> SessionLog:
    """A real run: start, hold the stick right for ``push`` s, then run to the far end."""
    controller = SharedController(straight_canal(), mapping_from_name(mapping), ViewFrame.front())
    controller.tick(0.01, Intent(start=True))
    for _ in range(round(push / 0.01)):
        controller.tick(0.01, Intent(stick=(1.0, 0.0)))
    for _ in range(2000):
        if controller.tick(0.01).state == "at_end":
            break
    for _ in range(10):
        controller.tick(0.01)
    controller.tick(0.01, Intent(stop=True))
    controller.tick(0.01)
    return controller.log


def test_import_log_reads_participant_condition_task_from_the_folders(tmp_path):
    logs = tmp_path / "logs"
    expected = {}
    for participant, push in (("P01", 0.5), ("P02", 1.0)):
        for mapping in ("fixed", "dynamic"):
            log = controller_log(mapping, push)
            log.write_jsonl(logs / participant / mapping / "relocation.jsonl")
            expected[participant, mapping] = summarize_session(log)
    imported = import_logs(logs)
    table = imported.table
    assert [(r.participant, r.condition, r.task) for r in table.rows] == [
        ("P01", "dynamic", "relocation"), ("P01", "fixed", "relocation"),
        ("P02", "dynamic", "relocation"), ("P02", "fixed", "relocation"),
    ]  # fmt: skip
    assert imported.mappings == ("dynamic", "fixed", "dynamic", "fixed")
    for row in table.rows:
        summary = expected[row.participant, row.condition]
        assert summary.completed and row.values["completed"] == 1.0
        assert row.values["completion_time"] == pytest.approx(summary.completion_time)
        assert row.values["first_arrival_s"] == pytest.approx(summary.first_arrival_s)
        assert summary.completion_time == pytest.approx(summary.total_time - 0.01)  # start -> stop
        assert row.values["correction_time"] == pytest.approx(summary.correction_time)
        assert row.values["corrections"] == 1.0
    assert table.rows[2].values["correction_time"] == pytest.approx(1.0, abs=0.011)
    assert "score" not in table.measures
    out = tmp_path / "results.csv"
    result = invoke("import-log", logs, "--output", out)
    assert result.exit_code == 0, result.output
    assert "4 logs: 2 participants" in result.output
    again = read_results(out)
    assert again.ignored_columns == ("mapping", "source")
    assert [r.values for r in again.rows] == [r.values for r in table.rows]


def test_import_log_metadata_run_folders_scores_and_time_limit(tmp_path):
    logs = tmp_path / "logs"
    # canalsa run's layout: <participant>/<task>/session.jsonl + summary.json; condition = mapping.
    run_log = controller_log("view-aligned", 0.2)
    run_log.write_jsonl(logs / "P07" / "laundry" / "session.jsonl")
    (logs / "P07" / "laundry" / "summary.json").write_text(json.dumps({"score": {"value": 8.0, "maximum": 10.0}}))
    # Metadata wins over the path; a run that never reached the end.
    unfinished = SessionLog({"mapping": "fixed", "participant": "P08", "condition": "fixed", "task": "laundry"})
    unfinished.record("start", 0.0, s=0.0)
    unfinished.end_time = 500.0
    unfinished.write_jsonl(logs / "misc" / "whatever.jsonl")
    table = import_logs(logs).table
    by_participant = {r.participant: r for r in table.rows}
    assert by_participant["P07"].condition == "view-aligned" and by_participant["P07"].task == "laundry"
    assert by_participant["P07"].values["score"] == 8.0 and by_participant["P07"].values["score_maximum"] == 10.0
    assert by_participant["P08"].values["score"] is None
    assert by_participant["P08"].values["completed"] == 0.0 and by_participant["P08"].values["completion_time"] == 500.0
    assert by_participant["P08"].values["first_arrival_s"] is None
    limited = {r.participant: r for r in import_logs(logs, time_limit=480.0).table.rows}
    assert limited["P08"].values["completion_time"] == 480.0 and limited["P08"].values["completed"] == 0.0
    assert limited["P07"].values["completion_time"] == by_participant["P07"].values["completion_time"]


def test_import_log_refuses_unidentifiable_duplicated_or_missing_logs(tmp_path):
    log = controller_log("fixed", 0.0)
    log.write_jsonl(tmp_path / "a" / "P01.jsonl")
    with pytest.raises(FormatError, match="cannot tell the participant") as error:
        import_logs(tmp_path / "a")
    assert "DIR/<participant>/<condition>/<task>.jsonl" in str(error.value)
    log.write_jsonl(tmp_path / "b" / "P01" / "relocation.jsonl")  # condition from the mapping: fixed
    log.write_jsonl(tmp_path / "b" / "P01" / "fixed" / "relocation.jsonl")
    with pytest.raises(FormatError, match="also comes from"):
        import_logs(tmp_path / "b")
    (tmp_path / "c").mkdir()
    with pytest.raises(FormatError, match="no session log"):
        import_logs(tmp_path / "c")
    (tmp_path / "d" / "P1" / "A").mkdir(parents=True)
    (tmp_path / "d" / "P1" / "A" / "t.jsonl").write_text('{"event": "start", "t": 0}\n')
    with pytest.raises(FormatError, match="not a canalsa session log"):
        import_logs(tmp_path / "d")
    with pytest.raises(ConfigError, match="time_limit"):
        import_logs(tmp_path / "b", time_limit=-1.0)


def test_tlx_and_use_commands_take_the_papers_tests(tmp_path):
    rng = np.random.default_rng(5)
    tlx_rows, use_rows = [], []
    for p in range(8):
        for k, condition in enumerate(("geosacs", "ours")):
            tlx_rows.append([f"P{p}", condition, *(int(5 * rng.integers(4, 16)) - 10 * k for _ in range(6))])
            use_rows.append([f"P{p}", condition, *(int(rng.integers(3, 7)) + k for _ in range(3))])
    tlx = write_csv(tmp_path / "tlx.csv", TLX_HEADER, tlx_rows)
    use = write_csv(tmp_path / "use.csv", ["participant", "condition", "use_1", "use_2", "use_3"], use_rows)
    assert invoke("tlx", tlx, "--test", "wilcoxon", "--output", tmp_path / "t").exit_code == 0
    assert invoke("use", use, "--test", "t", "--output", tmp_path / "u").exit_code == 0
    tlx_md, use_md = (tmp_path / "t" / "tlx.md").read_text(), (tmp_path / "u" / "use.md").read_text()
    assert "tlx_raw: Wilcoxon signed-rank" in tlx_md and "paired t-test |" not in tlx_md
    assert "paired t-test" in use_md and "Wilcoxon signed-rank |" not in use_md
    bad = invoke("use", use, "--test", "anova", "--output", tmp_path / "u")
    assert bad.exit_code != 0 and "unknown test 'anova'" in str(bad.exception) + bad.output


def test_polled_correction_time_counts_as_the_authors_correction_loop():
    from canalsa.study.correction_polling import polled_correction_time

    assert polled_correction_time([]) == 0.0
    # held 1.0 s: five polls while held, then the sleep after which no stick message had come
    assert polled_correction_time([(2.0, 3.0)]) == pytest.approx(1.2)
    assert polled_correction_time([(2.0, 3.05)]) == pytest.approx(1.4)  # a sixth poll saw the stick
    assert polled_correction_time([(2.0, 2.01)]) == pytest.approx(0.4)  # a tap still costs two sleeps
    # let go for less than a poll: one correction; for longer: two
    assert polled_correction_time([(0.0, 1.0), (1.1, 2.0)]) == pytest.approx(2.2)
    assert polled_correction_time([(0.0, 1.0), (1.5, 2.5)]) == pytest.approx(2.4)
    held = [(k * 1.3, k * 1.3 + 0.05 * (k % 7)) for k in range(40)]
    polled = polled_correction_time(held)
    assert sum(b - a for a, b in held) < polled <= sum(b - a for a, b in held) + 40 * 0.4 + 1e-9
    with pytest.raises(ValueError, match="period"):
        polled_correction_time(held, period=0.0)
    with pytest.raises(ValueError, match="interval"):
        polled_correction_time([(1.0, 2.0), (1.5, 3.0)])


def test_session_summary_reports_the_polled_correction_time_beside_the_held_one():
    log = SessionLog()
    log.record("start", 0.0, s=0.0)
    for start, end in ((1.0, 2.0), (2.1, 2.5), (4.0, 4.3)):
        log.record("correction", end, start=start, end=end, duration=end - start, distance=0.01, s=0.0,
                   rho_start=0.0, phi_start=0.0, rho_end=0.1, phi_end=0.0, mapping_case="fixed")  # fmt: skip
    log.record("stop", 5.0, s=0.0)
    summary = summarize_session(log)
    assert summary.correction_time == pytest.approx(1.7)
    assert summary.polled_correction_time == pytest.approx(1.8 + 0.6)
