"""The one rule for which run of a trial counts (the GUI tree, resume and `teleop analyze` share it)."""

from app.recording.session_info import counting_run


def test_the_chosen_run_else_the_last_completed_else_the_last():
    assert counting_run([]) == -1
    assert counting_run(["aborted"]) == 0
    assert counting_run(["completed", "aborted"]) == 0, "an aborted repeat does not undo a completed run"
    assert counting_run(["completed", "aborted", "completed"]) == 2
    assert counting_run(["aborted", "interrupted"]) == 1
    assert counting_run(["completed", "aborted"], [False, True]) == 1, "the experimenter's choice wins"
    assert counting_run(["completed", "aborted", "completed"], [True, False, False]) == 0
