"""steerbench.Problem: F bit for bit as `steerbench evaluate` gives it, the budget, batches, the
exact Jacobian, and the checks of a design."""

import concurrent.futures
import os
import re
from collections import defaultdict

import numpy as np
import pytest

import steerbench
from conftest import REPO, parse_csv_text, read_csv, steerbench_cli, write_manifest

MECHANISMS = ["six_bar", "four_bar", "rack_pinion"]

#: A manifest per mechanism with settings away from the defaults (both turns, a transmission
#: floor), so that the test also checks that both sides read them from the manifest.
MANIFEST = """name = "evaluate-{mechanism}"
mechanism = "{mechanism}"
configurations = "all"
budget = {budget}

[objective]
turns = "both"
min_transmission_deg = 20

[[solver]]
kind = "de"
"""


def mechanism_manifest(tmp_path, mechanism, budget=100000):
    text = MANIFEST.format(mechanism=mechanism, budget=budget)
    return write_manifest(tmp_path, text, f"{mechanism}.toml")


def evaluate(binary, manifest, problem, full_design):
    """`steerbench evaluate`'s row (a dict of text) at a design given in every variable of the
    problem's mechanism."""
    design = ",".join(repr(float(v)) for v in full_design)
    config = ",".join(str(s) for s in problem.configuration)
    out = steerbench_cli(
        binary,
        "evaluate",
        f"--design={design}",
        f"--config={config}",
        "--manifest",
        str(manifest),
    )
    (row,) = parse_csv_text(out)
    return row


def same_value(text, value):
    """A CSV field of the binary equals a Python value: floats by their shortest round-trip
    repr (so bit for bit), booleans and text as written."""
    if isinstance(value, bool):
        return text == str(value).lower()
    if isinstance(value, float):
        return repr(float(text)) == repr(value)
    return text == value


def assert_same_row(row, metrics, f):
    assert list(row) == list(metrics), "the columns of steerbench evaluate, in order"
    for column, text in row.items():
        assert same_value(text, metrics[column]), (column, text, metrics[column])
    assert repr(float(row["objective"])) == repr(f)


@pytest.mark.parametrize("mechanism", MECHANISMS)
def test_f_equals_steerbench_evaluate_bit_for_bit(tmp_path, binary, mechanism):
    manifest = mechanism_manifest(tmp_path, mechanism)
    problems = steerbench.load_manifest(manifest)
    assert {p.mechanism for p in problems} == {mechanism}
    assert len(problems) == 2 ** len(problems[0].configuration)
    rng = np.random.default_rng(2018)
    jobs = []
    for problem in problems:
        for x in rng.uniform(problem.lower, problem.upper, size=(200, problem.dimension)):
            jobs.append((problem, x, problem(x), problem.metrics(x)))
    with concurrent.futures.ThreadPoolExecutor(os.cpu_count() or 2) as pool:
        rows = list(pool.map(lambda job: evaluate(binary, manifest, job[0], job[1]), jobs))
    for (_, _, f, metrics), row in zip(jobs, rows):
        assert_same_row(row, metrics, f)
    assert all(p.evaluations == 200 for p in problems)


def test_f_equals_steerbench_evaluate_on_the_committed_best_designs(binary):
    folder = REPO / "results" / "paper"
    manifest = folder / "manifest.toml"
    problems = {p.configuration: p for p in steerbench.load_manifest(manifest)}
    best = {}
    for row in read_csv(folder / "runs.csv"):
        key = (row["solver"], int(row["t1"]), int(row["t2"]), int(row["t3"]))
        if key not in best or float(row["objective"]) < float(best[key]["objective"]):
            best[key] = row
    assert len(best) >= 8
    for (_, *signs), row in sorted(best.items()):
        problem = problems[tuple(signs)]
        full = [float(row[name]) for name in ("a", "b", "c", "d", "e", "beta")]
        x = np.array([float(row[name]) for name in problem.names])
        f = problem(x)
        assert_same_row(evaluate(binary, manifest, problem, full), problem.metrics(x), f)


def small_problem(tmp_path, budget):
    (problem, *_) = steerbench.load_manifest(mechanism_manifest(tmp_path, "six_bar", budget))
    return problem


def test_attributes(tmp_path):
    problem = small_problem(tmp_path, 50)
    assert problem.dimension == 6
    assert problem.names == ["a", "b", "c", "d", "e", "beta"]
    assert problem.lower.dtype == np.float64 and problem.lower.shape == (6,)
    assert np.all(problem.lower < problem.upper)
    assert problem.configuration == (-1, -1, -1)
    assert problem.mechanism == "six_bar"
    assert problem.point == {}
    assert problem.budget == 50
    assert problem.evaluations == 0
    assert problem.best_x is None and problem.best_f is None
    x = (problem.lower + problem.upper) / 2
    f = problem(x.tolist())  # a list does as well as an array
    assert isinstance(f, float)
    assert problem.best_f == f and np.array_equal(problem.best_x, x)


def test_fixed_variables_are_left_out_and_a_sweep_point_is_named(tmp_path):
    manifest = write_manifest(
        tmp_path,
        """name = "fixed"
configurations = [[-1, -1, -1]]
[objective]
fixed = { e = 0.0 }
[sweep]
"vehicle.track" = [70, 80]
[[solver]]
kind = "de"
""",
    )
    problems = steerbench.load_manifest(manifest)
    assert [p.names for p in problems] == [["a", "b", "c", "d", "beta"]] * 2
    assert [p.point for p in problems] == [{"vehicle.track": "70"}, {"vehicle.track": "80"}]


def test_exactly_the_budget_is_allowed_and_the_next_evaluation_raises(tmp_path):
    problem = small_problem(tmp_path, 50)
    rng = np.random.default_rng(1)
    xs = rng.uniform(problem.lower, problem.upper, size=(50, 6))
    problem(xs[:45])
    with pytest.raises(steerbench.BudgetExhausted):
        problem(xs[:6])  # a batch that does not fit: nothing evaluated
    assert problem.evaluations == 45
    with pytest.raises(steerbench.BudgetExhausted):
        problem.residuals_and_jacobian(xs[0])  # costs 6
    assert problem.evaluations == 45
    for x in xs[45:]:
        problem(x)
    assert problem.evaluations == 50
    best = problem.best_f
    with pytest.raises(steerbench.BudgetExhausted, match="budget of 50"):
        problem(xs[0])
    assert isinstance(steerbench.BudgetExhausted("x"), RuntimeError)
    assert problem.evaluations == 50 and problem.best_f == best


def test_a_batch_equals_its_rows_one_by_one(tmp_path):
    batch, single = small_problem(tmp_path, 1000), small_problem(tmp_path, 1000)
    xs = np.random.default_rng(2).uniform(batch.lower, batch.upper, size=(300, 6))
    values = batch(xs)
    assert values.shape == (300,) and values.dtype == np.float64
    one_by_one = np.array([single(x) for x in xs])
    assert values.tobytes() == one_by_one.tobytes()
    assert batch.evaluations == single.evaluations == 300
    assert batch.best_f == single.best_f
    assert np.array_equal(batch.best_x, single.best_x)
    # A transposed (non-contiguous) view and an empty batch.
    assert batch(np.ascontiguousarray(xs[:5].T).T).tobytes() == values[:5].tobytes()
    assert batch(np.empty((0, 6))).shape == (0,)


def test_residuals_and_jacobian_cost_n_free_and_match_finite_differences(tmp_path):
    problem = small_problem(tmp_path, 10000)
    # Near the paper's design (Table 2), moved inside the box, where the linkage assembles.
    x = np.array([8.5, 46.2289, 11.99238, 12.65971, 12.5, 296.04301])
    r, jac = problem.residuals_and_jacobian(x)
    assert problem.evaluations == problem.dimension
    assert jac.shape == (r.size, problem.dimension)
    assert np.isclose(r @ r, problem(x), rtol=1e-12)  # |r|^2 = F, up to rounding
    for j in range(problem.dimension):
        h = 1e-6 * (problem.upper[j] - problem.lower[j])
        step = np.zeros(problem.dimension)
        step[j] = h
        plus, _ = problem.residuals_and_jacobian(x + step)
        minus, _ = problem.residuals_and_jacobian(x - step)
        fd = (plus - minus) / (2 * h)
        np.testing.assert_allclose(jac[:, j], fd, rtol=1e-5, atol=1e-7 * np.abs(jac).max())


def test_a_bad_design_raises_value_error_naming_the_variable(tmp_path):
    problem = small_problem(tmp_path, 100)
    x = (problem.lower + problem.upper) / 2
    with pytest.raises(ValueError, match=r"6 entries \[a, b, c, d, e, beta\], got 5"):
        problem(x[:5])
    bad = x.copy()
    bad[2] = np.nan
    with pytest.raises(ValueError, match="c = NaN is not finite"):
        problem(bad)
    bad = x.copy()
    bad[5] = 400.0
    with pytest.raises(ValueError, match=r"beta = 400 lies outside its bounds \[225, 315\]"):
        problem(bad)
    with pytest.raises(ValueError, match="row 1: beta = 400"):
        problem(np.stack([x, bad]))  # the good row is not evaluated either
    with pytest.raises(ValueError, match="b = 1 lies outside"):
        problem.metrics(np.r_[x[:1], 1.0, x[2:]])
    with pytest.raises(ValueError, match="3-D"):
        problem(np.zeros((1, 1, 6)))
    assert problem.evaluations == 0


def test_a_bad_manifest_raises_the_harness_message(tmp_path):
    manifest = write_manifest(tmp_path, 'name = "bad"\nbudget = -3\n[[solver]]\nkind = "de"\n')
    with pytest.raises(ValueError) as raised:
        steerbench.load_manifest(manifest)
    message = str(raised.value)
    assert message.startswith(f"{manifest}:2:")
    assert re.search(r"field `budget`", message), message
    assert "\n" not in message


def test_problems_are_in_plan_order_with_every_configuration(tmp_path):
    problems = steerbench.load_manifest(mechanism_manifest(tmp_path, "rack_pinion"))
    by_configuration = defaultdict(int)
    for p in problems:
        by_configuration[p.configuration] += 1
        assert p.names == ["a", "b", "r", "h", "beta"]
    assert sorted(by_configuration) == [(-1, -1), (-1, 1), (1, -1), (1, 1)]
    assert "rack_pinion" in repr(problems[0])


def test_tolerance_is_the_analysis_a_run_records_and_evaluate_prints(tmp_path, binary):
    # A committed run of results/tolerance: its columns, from its design and its seed.
    folder = REPO / "results" / "tolerance"
    row = next(r for r in read_csv(folder / "runs.csv") if r["solver"] == "ga+sqp")
    signs = (int(row["t1"]), int(row["t2"]), int(row["t3"]))
    problem = next(
        p for p in steerbench.load_manifest(folder / "manifest.toml") if p.configuration == signs
    )
    x = np.array([float(row[name]) for name in problem.names])
    columns = problem.tolerance(x, seed=int(row["seed"]))
    assert problem.evaluations == 0, "not counted"
    for name in ("tol_worst_err_deg", "tol_p95_err_deg", "tol_worst_B_y"):
        assert columns[name] == float(row[name]), name
    # The sensitivities are exact now (the tangent chain through the toe re-set); the committed
    # folder's came from central differences of step 1e-4, which agree to about 1e-8 relative.
    assert columns["sensitivity_a_L"] == pytest.approx(float(row["sensitivity_a_L"]), rel=1e-6)
    assert columns["tol_search_beaten"] is (row["tol_search_beaten"] == "true")
    # A given box on a manifest without a table, against the binary.
    small = write_manifest(tmp_path, "name = \"t\"\n[objective]\nsweep_points = 41\n[[solver]]\nkind = \"de\"\n")
    (plain, *_) = steerbench.load_manifest(small)
    design = np.array([8.0, 46.2289, 11.99238, 12.65971, 13.0, 296.04301])
    with pytest.raises(ValueError, match=r"\[tolerance\]"):
        plain.tolerance(design)
    with pytest.raises(ValueError, match="both"):
        plain.tolerance(design, length=0.05)
    ours = plain.tolerance(design, length=0.05, angle=0.1, seed=3)
    text = steerbench_cli(
        binary, "evaluate", "--manifest", str(small), "--design",
        ",".join(str(v) for v in design), "--tolerance", "0.05,0.1", "--seed", "3",
    )  # fmt: skip
    (printed,) = parse_csv_text(text)
    names = [n for n in printed if n.startswith(("tol_", "sensitivity_")) and n != "tol_ms"]
    assert len(names) == 2 * 11 + 7 + 1
    for name in names:
        expected = printed[name]
        got = ours[name]
        assert (str(got).lower() == expected) if isinstance(got, bool) else got == float(expected)


def test_an_aligned_problem_says_so_and_equals_steerbench_evaluate(tmp_path, binary):
    """Under alignment = "toe" the four-bar's b is solved (its problem is [a, beta]) and F and
    the metrics are those of the aligned linkage, bit for bit the binary's."""
    text = MANIFEST.format(mechanism="four_bar", budget=1000).replace(
        'turns = "both"', 'turns = "both"\nalignment = "toe"'
    )
    manifest = write_manifest(tmp_path, text, "aligned.toml")
    problems = steerbench.load_manifest(manifest)
    assert {p.alignment for p in problems} == {"toe"}
    rng = np.random.default_rng(7)
    for problem in problems:
        assert list(problem.names) == ["a", "beta"]
        for x in rng.uniform(problem.lower, problem.upper, size=(20, problem.dimension)):
            # b in the full design is not used: alignment solves it.
            full = [x[0], 70.0, x[1]]
            row = evaluate(binary, manifest, problem, full)
            # evaluate adds the solved rod, which the metrics dict does not have.
            assert float(row.pop("aligned_tie_rod")) > 0
            assert_same_row(row, problem.metrics(x), problem(x))
    plain = steerbench.load_manifest(mechanism_manifest(tmp_path, "four_bar"))
    assert {p.alignment for p in plain} == {"none"}
