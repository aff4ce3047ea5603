"""Ctrl-C handling of the command line (fixturing.interrupts), in this process."""

import os
import signal
import sys
import threading
import time

import pytest

from fixturing import interrupts

pytestmark = pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                                reason="signal handlers need the main thread")


@pytest.fixture
def handler():
    old = signal.getsignal(signal.SIGINT)
    try:
        yield interrupts.watch()
    finally:
        signal.signal(signal.SIGINT, old)
        interrupts._ACTIVE.clear()


def _ctrl_c():
    os.kill(os.getpid(), signal.SIGINT)


def _swallowing_callback(log):
    """What FreeCAD does with a Python callback's exception: print it and go on."""
    try:
        _ctrl_c()
        sum(range(1000))  # bytecode after the signal: a handler that raises would do it here
        log.append("callback finished")
    except BaseException as exc:  # noqa: BLE001
        log.append(f"swallowed {type(exc).__name__}")


def test_ctrl_c_raises_at_once_outside_deferred_calls(handler):
    with pytest.raises(KeyboardInterrupt):
        _ctrl_c()
        sum(range(1000))
    assert handler.seen == [signal.SIGINT]


def test_ctrl_c_inside_a_deferred_call_is_raised_when_it_returns(handler):
    log = []
    with pytest.raises(KeyboardInterrupt):
        with interrupts.deferred():
            _swallowing_callback(log)
            log.append("after the callback")
    assert log == ["callback finished", "after the callback"]
    with interrupts.deferred():  # raised once, not again
        log.append("next call")
    assert log[-1] == "next call"


def test_nested_deferred_calls_raise_only_at_the_outermost(handler):
    log = []
    with pytest.raises(KeyboardInterrupt):
        with interrupts.deferred():
            with interrupts.deferred():
                _ctrl_c()
                sum(range(1000))
            log.append("inner block left without raising")
    assert log == ["inner block left without raising"]


def test_ctrl_c_during_an_import_is_raised_after_the_import(handler, tmp_path, monkeypatch):
    (tmp_path / "swallowing_module.py").write_text(
        "import os, signal\n"
        "log = []\n"
        "try:\n"
        "    os.kill(os.getpid(), signal.SIGINT)\n"
        "    sum(range(1000))\n"
        "    log.append('import finished')\n"
        "except BaseException as exc:\n"
        "    log.append('swallowed')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "swallowing_module", raising=False)
    log = None
    with pytest.raises(KeyboardInterrupt):
        import swallowing_module

        log = swallowing_module.log
        time.sleep(5)  # the Ctrl-C comes again a moment after the import
    sys.modules.pop("swallowing_module", None)
    assert log == ["import finished"]
    assert handler.seen == [signal.SIGINT]


def test_a_swallowed_ctrl_c_is_raised_by_check(handler):
    log = []
    _swallowing_callback(log)  # not deferred: the exception is raised and lost
    assert log == ["swallowed KeyboardInterrupt"]
    with pytest.raises(KeyboardInterrupt):
        interrupts.check()


def test_without_the_command_line_nothing_is_held_or_raised():
    interrupts._ACTIVE.clear()
    with interrupts.deferred():
        pass
    interrupts.check()
