"""The graded course: built with otter assign, graded with otter, through ``uavplan course``.

The course is built once and every submission is graded in one ``uavplan course grade`` run
(the solutions, the student notebooks as built, and the deliberately wrong submissions of
``wrong/``); the tests read the score sheet and the feedback it wrote.
"""

from __future__ import annotations

import csv
import fcntl
import json
import os
import re
import shutil
import zipfile
from pathlib import Path

import nbformat
import pytest

from tests.cli_harness import assert_clean_rejection, run_cli

# one worker builds and grades, and runs every test that reads the result (make test: --dist loadgroup)
pytestmark = [pytest.mark.notebook, pytest.mark.udp, pytest.mark.xdist_group("course")]

ROOT = Path(__file__).resolve().parents[2]
MASTERS = ROOT / "course"
WRONG = Path(__file__).resolve().parent / "wrong"
EXERCISES = ["01_grassfire", "02_dijkstra", "03_astar", "04_decomposition", "05_voxel_astar",
             "06_several_drones", "07_route_to_commands", "08_cbs"]
#: wrong submission -> (exercise, the function it replaces, the question that must lose points)
WRONG_SUBMISSIONS = {
    "02_dijkstra__no_stale_skip": ("02_dijkstra", "dijkstra", "q1"),
    "03_astar__inadmissible_heuristic": ("03_astar", "astar", "q2"),
    "04_decomposition__missing_cell": ("04_decomposition", "decompose", "q3"),
    "06_several_drones__no_separation": ("06_several_drones", "plan_in_order", "q1"),
    "07_route_to_commands__10cm_move": ("07_route_to_commands", "to_commands", "q1"),
}


def solution_blocks(master: Path) -> list[str]:
    """The code lines between ``# BEGIN SOLUTION`` and ``# END SOLUTION`` of a master (stripped)."""
    lines, inside = [], False
    for line in master.read_text(encoding="utf-8").splitlines():
        if line.strip() == "# BEGIN SOLUTION":
            inside = True
        elif line.strip() == "# END SOLUTION":
            inside = False
        elif inside and line.strip() and not line.lstrip().startswith("#"):
            lines.append(line.strip())
    return lines


def code_of(notebook: Path) -> str:
    nb = nbformat.read(notebook, as_version=4)
    return "\n".join(c.source for c in nb.cells if c.cell_type == "code")


def wrong_notebook(solution: Path, replacement: Path, function: str, target: Path) -> Path:
    """The solution notebook with the cell defining ``function`` replaced by ``replacement``."""
    nb = nbformat.read(solution, as_version=4)
    cells = [c for c in nb.cells if c.cell_type == "code" and re.search(rf"^def {function}\(", c.source, re.M)]
    assert len(cells) == 1, f"{solution}: {len(cells)} cells define {function}"
    cells[0].source = replacement.read_text(encoding="utf-8")
    nbformat.write(nb, target)
    return target


def _shared_folder(tmp_path_factory) -> Path:
    """A folder every pytest-xdist worker of this session sees (the session's own one without xdist)."""
    base = tmp_path_factory.getbasetemp()
    return (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "course-graded"


def _build_and_grade(folder: Path) -> None:
    """``uavplan course build``, then one ``uavplan course grade`` of every submission; results to ``graded.json``."""
    course = folder / "built"
    code, stdout, err = run_cli(["course", "build", course])
    assert code == 0, err
    assert all(name in stdout for name in EXERCISES)
    work = folder / "submissions"
    work.mkdir()
    submissions = {}
    for name in EXERCISES:
        submissions[f"solution/{name}"] = course / "solutions" / f"{name}.ipynb"
        submissions[f"student/{name}"] = course / "student" / name / f"{name}.ipynb"
    for name, (exercise, function, _q) in WRONG_SUBMISSIONS.items():
        submissions[f"wrong/{name}"] = wrong_notebook(course / "solutions" / f"{exercise}.ipynb", WRONG / f"{name}.py",
                                                      function, work / f"{name}.ipynb")
    scores = work / "scores.csv"
    code, _out, err = run_cli(["course", "grade", *submissions.values(), "--course", course, "--out", scores])
    assert code == 0, err
    with scores.open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    feedback = json.loads((work / "scores_feedback" / "results.json").read_text(encoding="utf-8"))
    assert len(rows) == len(feedback) == len(submissions)
    by_path = {str(p): key for key, p in submissions.items()}
    out = {}
    for row, fb in zip(rows, feedback):
        assert row["submission"] == fb["submission"]
        out[by_path[row["submission"]]] = {"row": row, "feedback": fb}
    (folder / "graded.json").write_text(json.dumps(out), encoding="utf-8")


@pytest.fixture(scope="module")
def shared(tmp_path_factory) -> Path:
    """Build and grade once per test session, even when pytest-xdist runs this module's tests in two workers."""
    folder = _shared_folder(tmp_path_factory)
    folder.parent.mkdir(parents=True, exist_ok=True)
    with open(folder.parent / "course-graded.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (folder / "graded.json").exists():
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir()
            _build_and_grade(folder)
    return folder


@pytest.fixture(scope="module")
def course(shared) -> Path:
    return shared / "built"


@pytest.fixture(scope="module")
def graded(shared) -> dict:
    """``{(kind, name): {"row": score sheet row, "feedback": results.json entry}}`` and the feedback folder."""
    data = json.loads((shared / "graded.json").read_text(encoding="utf-8"))
    out = {tuple(key.split("/", 1)): value for key, value in data.items()}
    out["_folder"] = shared / "submissions" / "scores_feedback"
    return out


def manifest_points(course: Path, exercise: str) -> dict[str, float]:
    manifest = json.loads((course / "course.json").read_text(encoding="utf-8"))
    return {q: p["public"] + p["hidden"] for q, p in manifest[exercise]["questions"].items()}


def test_the_build_lays_out_every_exercise(course):
    manifest = json.loads((course / "course.json").read_text(encoding="utf-8"))
    assert sorted(manifest) == EXERCISES
    for name, entry in manifest.items():
        assert (course / entry["student"]).is_file() and (course / entry["solutions"]).is_file()
        assert len(entry["questions"]) >= 2
        for q, points in entry["questions"].items():
            assert points["public"] > 0 and points["hidden"] > 0, f"{name} {q}: public and hidden points"
        with zipfile.ZipFile(course / entry["autograder"]) as z:
            tests = {Path(n).stem: z.read(n).decode() for n in z.namelist() if n.startswith("tests/")}
        assert sorted(tests) == sorted(entry["questions"])
        assert all("hidden=True" in t for t in tests.values()), f"{name}: every question has hidden tests"


def test_student_notebooks_hold_no_solution_and_no_hidden_test(course):
    for name in EXERCISES:
        folder = course / "student" / name
        code = code_of(folder / f"{name}.ipynb")
        public = "\n".join(p.read_text(encoding="utf-8") for p in sorted((folder / "tests").glob("*.py")))
        assert "SOLUTION" not in code
        leaked = [line for line in solution_blocks(MASTERS / f"{name}.py") if len(line) > 12 and line in code]
        assert leaked == [], f"{name}: solution lines in the student notebook: {leaked[:3]}"
        assert "hidden=True" not in public and "hidden: true" not in code
        with zipfile.ZipFile(course / "autograder" / f"{name}.zip") as z:
            hidden = [m.group(1) for n in z.namelist() if n.startswith("tests/")
                      for m in re.finditer(r"hidden=True[^\n]*\n(?:    [^\n]*\n)*def (\w+)", z.read(n).decode())]
        assert hidden, name
        for test in hidden:
            assert f"def {test}(" not in public + code, f"{name}: hidden test {test} is in the student's files"
        assert "grader.check(" in code


def test_the_solutions_hold_every_answer(course):
    for name in EXERCISES:
        code = code_of(course / "solutions" / f"{name}.ipynb")
        missing = [line for line in solution_blocks(MASTERS / f"{name}.py") if line not in code]
        assert missing == [], f"{name}: answers missing from the solutions: {missing[:3]}"


def test_the_solutions_get_full_marks(graded, course):
    for name in EXERCISES:
        row = graded["solution", name]["row"]
        points = manifest_points(course, name)
        assert row["error"] == "", f"{name}: {row['error']}"
        assert {q: float(row[q]) for q in points} == points, f"{name}: {row}"
        assert float(row["total"]) == float(row["possible"]) == sum(points.values())
        assert graded["solution", name]["feedback"]["failed"] == []


def test_student_notebooks_as_built_score_nothing_and_say_what_was_expected(graded, course):
    for name in EXERCISES:
        entry = graded["student", name]
        row, failed = entry["row"], entry["feedback"]["failed"]
        assert row["error"] == "", f"{name}: the grading run crashed: {row['error']}"
        assert float(row["total"]) == 0 and float(row["possible"]) == sum(manifest_points(course, name).values())
        with zipfile.ZipFile(course / "autograder" / f"{name}.zip") as z:
            cases = sum(z.read(n).decode().count("@test_case(") for n in z.namelist() if n.startswith("tests/"))
        assert len(failed) == cases, f"{name}: every test case fails on the student notebook"
        for case in failed:
            assert "expected" in case["message"], f"{name} {case['name']}: {case['message']}"
            assert "Traceback" not in case["message"]
    text = next(graded["_folder"].glob("*_01_grassfire.txt")).read_text(encoding="utf-8")
    assert "hidden test" in text and "public check" in text and "expected" in text


@pytest.mark.parametrize("wrong", sorted(WRONG_SUBMISSIONS))
def test_a_wrong_submission_loses_its_own_question_only(graded, course, wrong):
    exercise, _function, question = WRONG_SUBMISSIONS[wrong]
    entry = graded["wrong", wrong]
    row, failed = entry["row"], entry["feedback"]["failed"]
    points = manifest_points(course, exercise)
    assert row["error"] == ""
    assert float(row[question]) < points[question], f"{wrong}: {row}"
    for q, p in points.items():
        if q != question:
            assert float(row[q]) == p, f"{wrong} keeps {q}: {row}"
    assert failed and all(case["question"] == question and "expected" in case["message"] for case in failed)
    assert any(case["hidden"] for case in failed), f"{wrong}: a hidden test catches it"


def test_bad_input_is_one_line_naming_the_file(course, tmp_path):
    not_notebook = tmp_path / "answers.txt"
    not_notebook.write_text("42\n")
    broken = tmp_path / "broken.ipynb"
    broken.write_text("{not json")
    stranger = tmp_path / "stranger.ipynb"
    nbformat.write(nbformat.v4.new_notebook(), stranger)
    scores = tmp_path / "scores.csv"
    for argv, names in [
        (["course", "grade", tmp_path / "missing.ipynb", "--course", course, "--out", scores], ["missing.ipynb"]),
        (["course", "grade", not_notebook, "--course", course, "--out", scores], ["answers.txt"]),
        (["course", "grade", broken, "--course", course, "--out", scores], ["broken.ipynb"]),
        (["course", "grade", stranger, "--course", course, "--out", scores], ["stranger.ipynb"]),
        (["course", "grade", course / "solutions", "--course", tmp_path, "--out", scores], [str(tmp_path)]),
        (["course", "grade", course / "solutions", "--course", course, "--out", tmp_path], ["--out"]),
        (["course", "grade", tmp_path / "empty", "--course", course, "--out", scores], ["missing", "empty"]),
        (["course", "build", not_notebook], ["answers.txt"]),
        (["course", "build", tmp_path / "out", "--masters", tmp_path], [str(tmp_path)]),
        (["course", "build", tmp_path / "out", "--only", "99"], ["99"]),
    ]:
        assert_clean_rejection(argv, names, leaves_no=[scores])


def _kernels_that_die_at_start(monkeypatch, folder: Path, deaths: int) -> Path:
    """Make the next ``deaths`` kernels started from this process die before their first reply.

    A real kernel, really dying: an IPython start-up file (run by ipykernel before the kernel
    answers ``kernel_info``) counts the starts in a file and exits the process while the count
    is at most ``deaths``. Returns the count file.
    """
    startup = folder / "ipython" / "profile_default" / "startup"
    startup.mkdir(parents=True)
    starts = folder / "starts.txt"
    (startup / "00-die.py").write_text(
        "import os, pathlib\n"
        f"starts = pathlib.Path({str(starts)!r})\n"
        "with starts.open('a') as f:\n"
        "    f.write('start\\n')\n"
        f"if len(starts.read_text().splitlines()) <= {deaths}:\n"
        "    os._exit(1)\n", encoding="utf-8")
    monkeypatch.setenv("IPYTHONDIR", str(folder / "ipython"))
    return starts


def test_a_kernel_that_dies_at_start_is_started_again_and_the_grade_is_whole(course, tmp_path, monkeypatch):
    from uavplan.course import grade_submissions

    starts = _kernels_that_die_at_start(monkeypatch, tmp_path, deaths=2)
    [result] = grade_submissions([course / "solutions" / "01_grassfire.ipynb"], course, jobs=1)
    assert starts.read_text().splitlines() == ["start"] * 3  # two deaths, then the kernel that graded
    assert result.error == ""
    assert result.total == result.possible == sum(manifest_points(course, "01_grassfire").values())


def test_a_kernel_that_never_starts_is_a_zero_that_says_why(course, tmp_path, monkeypatch):
    from uavplan.course import grade_submissions
    from uavplan.course.grade import KERNEL_STARTS

    starts = _kernels_that_die_at_start(monkeypatch, tmp_path, deaths=99)
    [result] = grade_submissions([course / "solutions" / "01_grassfire.ipynb"], course, jobs=1)
    assert len(starts.read_text().splitlines()) == KERNEL_STARTS
    assert result.error.startswith("RuntimeError: Kernel died before replying to kernel_info")
    assert result.error.endswith(f"({KERNEL_STARTS} kernel starts)")
    assert result.total == 0


def test_a_process_with_threads_grades_in_spawned_workers(course, monkeypatch):
    """Forking a process whose other threads may hold locks can hang the child (a Jupyter kernel
    has several threads): then the workers are spawned, and the grade is the same."""
    import threading

    import uavplan.course.grade as grade_module

    asked = []
    real = grade_module.get_context
    monkeypatch.setattr(grade_module, "get_context", lambda method: asked.append(method) or real(method))
    stop = threading.Event()
    other = threading.Thread(target=stop.wait, daemon=True)
    other.start()
    try:
        [result] = grade_module.grade_submissions([course / "solutions" / "01_grassfire.ipynb"], course, jobs=1)
    finally:
        stop.set()
        other.join()
    assert asked == ["spawn"]
    assert result.error == "" and result.total == result.possible > 0
