"""Live supervision (Fig. 55): redraws in the background, survives a silent drone, stops cleanly, saves."""

from __future__ import annotations

import threading
import time

import pytest

from uavplan.telemetry.export import read_flight
from uavplan.telemetry.recorder import FlightRecorder
from uavplan.telemetry.simulate import simulate_flight
from uavplan.tello.state_receiver import StateRecord
from uavplan.viz.live import LiveSupervisor

HOSTS = {"127.0.0.11": 1, "127.0.0.12": 2, "127.0.0.13": 3, "127.0.0.14": 4}


class FakeDisplay:
    """Stands in for IPython's display: keeps what was shown and counts in-place updates."""

    def __init__(self):
        self.shown, self.updates = [], 0

    def __call__(self, obj, display_id=False):
        self.shown.append(obj)
        return self if display_id else None

    def update(self, obj):
        self.updates += 1
        self.last = obj


def _feeder(rec, stop, silent_host=None, silent_after=0.3, rate=40.0):
    """Feed the recorder the lines of simulated flights, stamped with the real clock."""
    flights = {h: simulate_flight(["takeoff", "forward 200", "land"], host=h, seed=n).records
               for n, h in enumerate(HOSTS)}
    began = time.monotonic()
    k = 0
    while not stop.is_set():
        now = time.monotonic()
        for h, records in flights.items():
            if h == silent_host and now - began > silent_after:
                continue
            r = records[min(k, len(records) - 1)]
            rec.feed(StateRecord(h, now, time.time(), r.raw, r.state))
        k += 1
        stop.wait(1.0 / rate)


@pytest.fixture
def recording(tmp_path):
    rec = FlightRecorder(tmp_path / "flight", HOSTS)
    stop = threading.Event()
    yield rec, stop
    stop.set()
    rec.close()


def test_redraws_in_the_background_while_the_caller_works(recording):
    rec, stop = recording
    threading.Thread(target=_feeder, args=(rec, stop), daemon=True).start()
    shown = FakeDisplay()
    began = time.monotonic()
    sup = LiveSupervisor(rec, mode="image", display=shown).start()
    assert time.monotonic() - began < 5.0 and sup.running  # start() returned; the thread draws
    busy = sum(i * i for i in range(200_000))  # the caller goes on with its own work meanwhile
    deadline = time.monotonic() + 20.0
    while shown.updates < 4 and time.monotonic() < deadline:
        time.sleep(0.05)
    sup.stop()
    assert busy > 0 and shown.updates >= 4 and sup.frames >= shown.updates
    assert not sup.running and not sup.errors
    assert sup.last_png.startswith(b"\x89PNG")
    # the plots hold the recorder's rows: heights in cm, the trajectory from the odometry
    line = sup._height_lines["1"]
    drawn = list(line.get_xdata())
    rows = rec.snapshot(1)
    assert len(drawn) > 10 and drawn == rows["t"][: len(drawn)]
    assert list(line.get_ydata()) == rows["height_cm"][: len(drawn)] and max(rows["height_cm"]) > 0


def test_the_update_loop_asks_for_five_redraws_a_second(recording, monkeypatch):
    """The schedule itself, with a drawing that costs nothing (speed of the machine aside)."""
    rec, _stop = recording
    sup = LiveSupervisor(rec, mode="image", display=FakeDisplay())
    calls = []
    monkeypatch.setattr(sup, "_draw", lambda: calls.append(time.monotonic()))
    sup.start()
    time.sleep(1.5)
    sup.stop()
    gaps = [b - a for a, b in zip(calls, calls[1:])]
    assert len(calls) >= 5 and sorted(gaps)[len(gaps) // 2] == pytest.approx(0.2, abs=0.05)


def test_a_silent_drone_is_marked_and_the_others_keep_updating(recording):
    rec, stop = recording
    threading.Thread(target=_feeder, args=(rec, stop, "127.0.0.13"), daemon=True).start()
    sup = LiveSupervisor(rec, mode="image", display=FakeDisplay()).start()
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and not (rec.age(3) > 1.2 and sup.frames >= 3):
        time.sleep(0.05)
    before = {d: len(rec.snapshot(d)["t"]) for d in ("1", "3")}
    frames = sup.frames
    time.sleep(0.6)
    while sup.frames < frames + 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    sup.stop()
    titles = [sup._labels[d].get_text() for d in ("1", "2", "3", "4")]
    assert "silent" in titles[2] and "silent" not in titles[0]
    assert len(rec.snapshot(1)["t"]) > before["1"] and len(rec.snapshot(3)["t"]) == before["3"]
    assert len(sup._height_lines["1"].get_xdata()) > before["1"] and not sup.errors


def test_stops_by_itself_when_the_flight_ends_and_saves_csv_and_xlsx(recording):
    rec, stop = recording
    threading.Thread(target=_feeder, args=(rec, stop), daemon=True).start()
    done = threading.Event()
    sup = LiveSupervisor(rec, mode="image", display=FakeDisplay()).stop_when(done).start()
    time.sleep(0.5)
    stop.set()
    done.set()
    assert sup.wait(timeout=20.0) and not sup.running
    sup.save_button.click()  # the button of Fig. 55
    files = sup.saved
    assert set(files) == {"csv", "xlsx"} and "saved" in sup.status.value
    a, b = read_flight(files["csv"]).frame, read_flight(files["xlsx"]).frame
    assert a.equals(b) and len(a) > 0 and set(a["drone"]) == {"1", "2", "3", "4"}
    sup.stop()  # idempotent
    with pytest.raises(ValueError, match="mode"):
        LiveSupervisor(rec, mode="vr")


INTERACTIVE = """
import tempfile, time
from uavplan.telemetry.recorder import FlightRecorder
from uavplan.telemetry.simulate import simulate_flight
from uavplan.viz.live import LiveSupervisor
rec = FlightRecorder(tempfile.mkdtemp() + "/f", {"127.0.0.11": 1}, start_monotonic=0.0)
for r in simulate_flight(["takeoff", "land"]).records:
    rec.feed(r)
shown = []
sup = LiveSupervisor(rec, display=lambda obj, **kw: shown.append(type(obj).__name__)).start()
time.sleep(1.0)
sup.stop()
rec.close()
print(sup.mode, type(sup.figure.canvas).__module__, sup.frames, len(sup.errors), shown)
"""


def test_under_ipympl_the_canvas_itself_is_shown_and_redrawn():
    """With ``%matplotlib widget`` (the ipympl backend) the figure is the interactive canvas widget."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, MPLBACKEND="module://ipympl.backend_nbagg")
    r = subprocess.run([sys.executable, "-c", INTERACTIVE], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    mode, module, frames, errors, shown = r.stdout.split(maxsplit=4)
    assert (mode, module, errors) == ("interactive", "ipympl.backend_nbagg", "0")
    assert int(frames) >= 2 and "VBox" in shown  # the canvas and the save button, in one box
