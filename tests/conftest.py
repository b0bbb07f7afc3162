import os
import signal

import numpy as np
import pytest

import islider_rs as isl


def random_designs(n: int, seed: int = 0) -> list[isl.Params]:
    """n random feasible designs around the paper's (rejection sampling)."""
    rng = np.random.default_rng(seed)
    out: list[isl.Params] = []
    while len(out) < n:
        kw = dict(
            l1=rng.uniform(0.04, 0.09),
            l2=rng.uniform(0.03, 0.07),
            l3=rng.uniform(0.03, 0.07),
            ls=rng.uniform(0.05, 0.10),
            m1=rng.uniform(0.5, 2.0),
            m2=rng.uniform(0.1, 0.5),
            m3=rng.uniform(0.1, 0.5),
            m4=rng.uniform(1.0, 4.0),
            ms=rng.uniform(0.2, 0.8),
            k=rng.uniform(0.0, 300.0),
            mu=rng.uniform(0.0, 0.2),
        )
        big_l = kw["l2"] + kw["l3"] + kw["ls"]
        kw["d"] = rng.uniform(max(big_l - 2 * kw["l1"], kw["l2"] + kw["l3"]), big_l)
        kw["e"] = rng.uniform(max(big_l - 2 * kw["l1"], 1e-3), min(kw["d"], big_l))
        try:
            out.append(isl.Params(**kw))
        except ValueError:
            continue
    return out


@pytest.fixture(scope="session")
def designs() -> list[isl.Params]:
    return random_designs(200)


@pytest.fixture
def sigint_raises():
    """SIGINT raises KeyboardInterrupt in this test, whatever the process
    inherited: a process started from a background shell has SIGINT
    ignored, and a Ctrl-C test would then fail for a reason that is not
    the package's. The previous handler is restored afterwards."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


# The slow tier: `pytest -m "not slow"` (make fast-py) leaves these out;
# the README's test command and .ci/run run everything. One place, each with
# its reason: a file name marks the whole file, "file::test" one test (all
# its parameters). Measured with `pytest --durations=0` on the 2-core
# machine: what is here takes over ~2 s a test or starts processes,
# browsers, clusters or the full-length reference runs.
SLOW = {
    # categories named by the foundations issue
    "test_faults.py": "subprocesses killed mid-write, damaged stores",
    "test_kernels.py": "one subprocess per SIMD kernel",
    "test_golden.py": "every drive x cylinder x impact x mechanism against stored bits",
    "test_reference_selfcheck.py": "the SciPy reference model's own checks (solve_ivp at 1e-12)",
    "test_animate.py": "GIF/MP4 frames",
    "test_docs_motor_selection.py": "the worked example's 60 candidates",
    "test_ledger_check.py::test_no_design_the_step_resolves_is_refused": "2,000 designs x 2 x 2",
    "test_reproduce.py": "the paper's whole reproduction",
    "test_explorer.py::test_in_a_browser_the_d_slider_the_rule_and_bad_input": "Chromium",
    "test_explorer.py::test_in_a_browser_a_served_explorer_object_stays_live": "Chromium",
    "test_explorer.py::test_in_a_browser_a_saved_explorer_says_it_is_static": "Chromium",
    "test_explorer.py::test_in_a_browser_map_clicks_and_refused_values": "Chromium",
    "test_explorer.py::test_in_a_browser_the_loads_panel_shows_simulates_loads_and_the_verdict": (
        "Chromium"
    ),
    "test_explorer_security.py::test_in_a_browser_a_rebound_page_is_refused": "Chromium",
    "test_explorer_security.py::test_islider_explore_refuses_another_host_and_stops_on_ctrl_c": (
        "starts islider explore"
    ),
    # long runs (each well over 2 s)
    "test_sweep.py::test_dask_cluster_equals_local": "starts a Dask cluster",
    "test_loads.py::test_loads_chart_shows_the_revolution_and_the_verdict": (
        "three runs and a PNG + SVG of a 4-panel figure with a polar plot"
    ),
    "test_sweep.py::test_store_sweep_does_not_hold_its_results_in_memory": "a large store sweep",
    "test_sweep.py::test_store_written_and_resumed": "store sweep, resumed",
    "test_sweep.py::test_a_failing_write_stops_the_sweep": "store sweep",
    "test_sweep.py::test_keyboard_interrupt_keeps_finished_chunks": "store sweep, interrupted",
    "test_sweep.py::test_interrupt_waits_for_the_chunk_being_stored": "store sweep, interrupted",
    "test_sweep.py::test_progress_bar_counts_designs_and_can_be_turned_off": "two sweeps",
    "test_sweep.py::test_config_to_netcdf_equals_sweep": "CLI sweep to NetCDF",
    "test_sweep.py::test_example_config_runs": "the example config's sweep",
    "test_sweep.py::test_store_of_another_sweep_is_refused": "store sweeps",
    "test_cli_studies.py::test_sensitivity_and_optimize_examples_run": "two example studies",
    "test_cli_studies.py::test_tolerance_example_runs_and_equals_the_api": "example study",
    "test_cli_simulate.py::test_reproduce": "the paper's whole reproduction",
    "test_cli_simulate.py::test_simulate_writes_csv_and_png": "settled run and charts",
    "test_cli_simulate.py::test_simulate_writes_nothing_unless_asked": "settled run",
    "test_mechanism.py::test_conventions_and_poses_figures": "the documentation figures",
    "test_charts.py::test_sweep_map_and_line_chart": "sweep and charts",
    "test_charts.py::test_chart_store_zarr_netcdf_and_partial": "store sweeps and charts",
    "test_charts.py::test_coarse_sweep_is_cells_dense_one_contours": "sweep and charts",
    "test_charts.py::test_many_hues_get_a_colour_bar": "sweep and charts",
    "test_charts.py::test_sweep_map_hatches_exactly_the_designs_whose_staged_model_fails": (
        "two maps (cells, contours), PNG + SVG each"
    ),
    "test_charts.py::test_old_names_warn_and_still_work": "sweep and charts",
    "test_charts.py::test_kinematic_map_files": "five chart files",
    "test_charts.py::test_kinematic_map_labels_inside": "chart rendering",
    "test_charts.py::test_kinematic_map_marks_design_and_rules": "chart rendering",
    "test_charts.py::test_cam_comparison_reports_the_peak_ratios": "settled run and chart",
    "test_target_map.py::test_target_map_image": "chart rendering",
    "test_sweep.py::test_config_locate_events_reaches_the_core": "CLI sweep",
    "test_sweep.py::test_config_infeasible_grid_point": "CLI sweep",
    "test_dynamics.py::test_dc_startup_against_scipy": "SciPy reference runs",
    "test_dynamics.py::test_regen_converges_at_second_order": "a convergence series",
    "test_accuracy.py::test_tol_reaches_the_accuracy_it_promises": "fine reference runs",
    "test_settled.py::test_sampled_metrics_converge_to_the_orbit_with_the_step": "convergence",
    "test_kinematics.py::test_against_reference_model": "SciPy reference model",
    "test_motor.py::test_motor_sizing_chart": "settled start-up and chart",
    "test_tolerance.py::test_store_resumes_and_refuses_another_study": "store studies",
    "test_cli_select_motor.py::test_a_config_runs_and_writes_the_apis_table": "CLI study, charts",
    "test_cli_select_motor.py::test_the_example_runs_as_it_is": "the example selection, charts",
    "test_select_motor.py::test_store_resumes_after_an_interrupt_to_the_bits_of_a_clean_run": (
        "store study, interrupted and resumed"
    ),
    "test_explorer.py::test_the_sweep_in_parts_is_the_batch_of_its_points_and_reports_progress": (
        "explorer sweep"
    ),
    "test_explorer.py::test_the_app_reads_its_controls_and_a_tap_moves_the_design": "Panel app",
    "test_explorer.py::test_explore_is_in_the_package": "imports Panel in a subprocess",
    "test_cli_simulate.py::test_a_tower_of_powers_is_refused_at_once": "the CLI in a subprocess",
}


# examples per fuzz property in the fast tier (tests/test_fuzz.py: the
# full command runs each property's full count)
FAST_FUZZ_EXAMPLES = "25"


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "slow: the slow tier (left out by -m 'not slow'; run by the full command)"
    )
    if "not slow" in (config.option.markexpr or ""):
        os.environ.setdefault("ISLIDER_FUZZ_EXAMPLES", FAST_FUZZ_EXAMPLES)


def pytest_collection_modifyitems(config, items):
    """Mark the tests of SLOW; where the whole tests folder was collected,
    every entry of SLOW must name a collected test (a renamed test would
    otherwise drop into the fast tier unnoticed)."""
    used = set()
    for item in items:
        file = item.path.name
        name = item.originalname if hasattr(item, "originalname") else item.name
        for key in (file, f"{file}::{name}"):
            if key in SLOW:
                item.add_marker(pytest.mark.slow)
                used.add(key)
    files = {item.path.name for item in items}
    stale = [k for k in SLOW if k not in used and k.split("::")[0] in files]
    whole_files = not any("::" in arg for arg in config.args)
    narrowed = (
        config.option.keyword
        or config.option.markexpr
        or config.getoption("deselect", None)
        or config.getoption("lf", False)
        or config.getoption("failedfirst", False)
    )
    if stale and whole_files and not narrowed:
        raise pytest.UsageError(f"tests/conftest.py SLOW names no collected test: {stale}")
