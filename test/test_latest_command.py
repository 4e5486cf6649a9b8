"""The free-running zero-order hold (components.simulator.LatestCommand): which command a tick
holds, and the count of ticks that held a late one."""
import pytest

from compass_walker.components.simulator import LatestCommand

DT = 0.004
TICK = 4_000_000  # ns


def test_on_time_commands_are_never_late():
    hold = LatestCommand(DT)
    for k in range(5):
        assert hold.offer(k * TICK, (k, -k), k * TICK)
        assert hold.take(k * TICK, 0) == ((k, -k), 0)
    assert (hold.ticks, hold.late_ticks, hold.uncommanded_ticks) == (5, 0, 0)
    assert hold.summary() == "0 of 5 ticks held a late command"


def test_a_missing_answer_holds_the_previous_command_and_counts_its_age():
    hold = LatestCommand(DT)
    assert hold.take(0, 0) == ((0.0, 0.0), None)          # before the first command: zero torque
    hold.offer(0, (1.0, 2.0), TICK)                     # tick 0's answer, after tick 0 ran
    assert hold.take(TICK, 0) == ((1.0, 2.0), 1)
    assert hold.take(2 * TICK, 0) == ((1.0, 2.0), 2)       # tick 1's answer never came
    assert not hold.offer(-TICK, (9.0, 9.0), 3 * TICK)  # an older answer does not win
    hold.offer(3 * TICK, (3.0, 4.0), 3 * TICK)
    assert hold.take(3 * TICK, 0) == ((3.0, 4.0), 0)
    assert (hold.ticks, hold.late_ticks, hold.uncommanded_ticks, hold.max_age) == (4, 2, 1, 2)
    assert hold.summary() == ("2 of 4 ticks held a late command (at most 2 ticks old), "
                              "1 held zero torque before the first command")


def test_a_command_stamped_ahead_of_the_simulation_is_refused():
    hold = LatestCommand(DT)
    with pytest.raises(ValueError, match=r"stamped t = 0.008000000 s, ahead of the simulation "
                                         r"\(t = 0.004000000 s\)"):
        hold.offer(2 * TICK, (1.0, 1.0), TICK)
    assert hold.take(TICK, 0) == ((0.0, 0.0), None)


def test_unstamped_commands_serve_only_until_a_stamped_one_arrives():
    hold = LatestCommand(DT)
    assert hold.offer_unstamped((5.0, 6.0))  # efforts on (leg0_joint, leg1_joint)
    # held as joint efforts: u1 = stance + swing effort, u2 = -swing effort, for each tick's stance leg
    assert hold.take(0, 0) == ((11.0, -6.0), None)
    assert hold.take(0, 1) == ((11.0, -5.0), None)  # after a heel strike: the legs' roles swap
    assert hold.late_ticks == hold.uncommanded_ticks == 0  # its age is unknown: not counted
    hold.offer(TICK, (7.0, 8.0), TICK)
    assert not hold.offer_unstamped((0.0, 0.0))
    assert hold.take(TICK, 1) == ((7.0, 8.0), 0)  # a stamped command is model torques already


def test_one_late_tick_reads_in_the_singular():
    hold = LatestCommand(DT)
    hold.offer(0, (1.0, 2.0), 0)
    hold.take(TICK, 0)
    assert hold.summary() == "1 of 1 ticks held a late command (at most 1 tick old)"
