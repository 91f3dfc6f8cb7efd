"""The output schedule of the run loop: which steps write a snapshot, fresh or restarted."""

import pytest

from solver.run import OUTPUT_TIME_RTOL, OutputSchedule, TimeStepCollapse, check_time_step


def _snapshot_steps(schedule, times, first_step=1):
    steps = []
    for k, t in enumerate(times, start=first_step):
        if schedule.due(t):
            schedule.wrote(k)
            steps.append(k)
    return steps


def test_snapshot_at_the_first_step_at_or_past_each_output_time():
    # 0.3 us steps, 1 us interval: the first steps past 1, 2 and 3 us
    times = [0.3e-6 * k for k in range(1, 13)]
    assert _snapshot_steps(OutputSchedule(1e-6), times) == [4, 7, 10]


def test_a_step_a_round_off_short_of_an_output_time_reaches_it():
    # 0.2 us steps summed as the loop sums them: steps 15 and 20 end a few 1e-21 s short of 3
    # and 4 us, within the tolerance, so they (not steps 16 and 21) write the snapshots
    times, t = [], 0.0
    for _ in range(22):
        t += 0.2e-6
        times.append(t)
    assert times[14] < 3e-6 and times[19] < 4e-6
    assert _snapshot_steps(OutputSchedule(1e-6), times) == [5, 10, 15, 20]


def test_one_snapshot_for_several_output_times_passed_in_one_step():
    schedule = OutputSchedule(1e-6)
    assert schedule.due(3.5e-6)  # 1, 2 and 3 us passed at once: one snapshot
    assert not schedule.due(3.9e-6)
    assert schedule.due(4.0e-6)


def test_tolerance_is_relative_and_stated():
    schedule = OutputSchedule(2e-6)
    assert not schedule.due(2e-6 * (1 - 10 * OUTPUT_TIME_RTOL))
    assert schedule.due(2e-6 * (1 - 0.1 * OUTPUT_TIME_RTOL))


def test_restart_continues_after_the_snapshots_it_has():
    # a run with 1 us output restarted from its 2 us snapshot (step 40, time a hair past 2 us)
    schedule = OutputSchedule(1e-6, time=2.0000001e-6, step=40)
    assert not schedule.final_due(40)  # nothing new to write if nothing is run
    assert not schedule.due(2.5e-6)  # no second snapshot at 2 us
    assert _snapshot_steps(schedule, [2.6e-6, 3.05e-6, 3.6e-6], first_step=41) == [42]
    assert not schedule.final_due(42)
    assert schedule.final_due(43)  # a run that ends later writes its last step


def test_restart_exactly_at_an_output_time():
    schedule = OutputSchedule(1e-6, time=2e-6 * (1 - 0.1 * OUTPUT_TIME_RTOL), step=40)
    assert not schedule.due(2.5e-6) and schedule.due(3e-6)


def test_time_step_collapse_is_refused_with_a_message():
    check_time_step(2e-9, 1e-6, 5e-6)  # above 1e-3 of the first: fine
    for dt in (0.5e-9, float("nan"), float("inf"), 0.0):
        with pytest.raises(TimeStepCollapse, match="time step collapsed .* unstable"):
            check_time_step(dt, 1e-6, 5e-6)
