"""Grade submissions of a built course with otter (``otter.api.grade_submission``, no Docker).

Every submission is checked before any is graded: a readable notebook of one of the
course's exercises (by the assignment name otter wrote in its metadata, else by its file
name). Then each is run by otter against its exercise's autograder (public and hidden
tests), several at once in separate processes, and the results go to a score sheet (CSV:
one row per submission, one column per question) and one feedback file per submission
that says, for every failed test case, what was expected. Grading runs with
``UAVPLAN_LOOPBACK_ONLY=1``: whatever a notebook does, it flies only emulated drones.
"""

from __future__ import annotations

import csv
import json
import os
import sys
import threading
import warnings
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from pathlib import Path

from uavplan.course.build import autograder_zip, import_otter, load_manifest
from uavplan.errors import InvalidInputError

#: Set for every grading run: the Tello client then refuses any address outside 127.0.0.0/8.
LOOPBACK_ONLY = "UAVPLAN_LOOPBACK_ONLY"

__all__ = ["CaseResult", "SubmissionResult", "exercise_of", "grade_submissions", "write_feedback", "write_scores"]


@dataclass(frozen=True)
class CaseResult:
    """One test case of one question: ``hidden``, ``points``, ``passed`` and otter's ``message``."""

    question: str
    name: str
    hidden: bool
    points: float
    passed: bool
    message: str


@dataclass
class SubmissionResult:
    """A graded submission: scores per question ``{q: (score, possible)}``, the cases, and any error."""

    submission: str
    exercise: str
    scores: dict[str, tuple[float, float]] = field(default_factory=dict)
    cases: list[CaseResult] = field(default_factory=list)
    error: str = ""

    @property
    def total(self) -> float:
        return float(sum(s for s, _ in self.scores.values()))

    @property
    def possible(self) -> float:
        return float(sum(p for _, p in self.scores.values()))

    def score(self, question: str) -> float:
        return self.scores.get(question, (0.0, 0.0))[0]

    def failed(self) -> list[CaseResult]:
        return [c for c in self.cases if not c.passed]


def _submissions(paths: Iterable[str | os.PathLike]) -> list[Path]:
    out = []
    for p in map(Path, paths):
        if p.is_dir():
            found = sorted(p.glob("*.ipynb"))
            if not found:
                raise InvalidInputError(f"submission folder {p}: no .ipynb notebook in it")
            out.extend(found)
        elif not p.exists():
            raise InvalidInputError(f"submission {p}: no such file")
        elif p.suffix != ".ipynb":
            raise InvalidInputError(f"submission {p}: not a Jupyter notebook (expected a .ipynb file)")
        else:
            out.append(p)
    return out


def exercise_of(path: Path, manifest: dict) -> str:
    """The exercise a submission belongs to; raise naming the file when it is none of the course's."""
    import nbformat

    try:
        nb = nbformat.read(path, as_version=4)
    except Exception as exc:  # nbformat raises JSON, schema and decoding errors alike
        raise InvalidInputError(f"submission {path}: not a readable notebook ({type(exc).__name__}: {exc})") from None
    name = nb.metadata.get("otter", {}).get("assignment_name")
    if name in manifest:
        return name
    for exercise in manifest:
        if path.stem.startswith(exercise):
            return exercise
    raise InvalidInputError(f"submission {path}: belongs to no exercise of this course "
                            f"(assignment name {name!r}; exercises {', '.join(manifest)})")


#: How often a submission's kernel is started before its grade is 0 with the start's error.
KERNEL_STARTS = 3
#: What jupyter_client raises when a kernel dies or stays silent before it has run any cell.
_KERNEL_START_FAILURES = ("Kernel died before replying to kernel_info", "Kernel didn't respond in")


def kernel_failed_to_start(exc: BaseException) -> bool:
    """Whether ``exc`` is a kernel that never came up (so no cell of the submission ran)."""
    return isinstance(exc, RuntimeError) and str(exc).startswith(_KERNEL_START_FAILURES)


def _grade_one(submission: str, exercise: str, zip_path: str) -> SubmissionResult:
    """Grade one submission with otter; runs in a worker process (otter changes the working folder).

    A kernel that dies or stays silent before its first reply (a port taken by another process
    between jupyter_client's choice and the kernel's bind; a machine too busy to start it in
    time) is started again, up to :data:`KERNEL_STARTS` times: the submission's code had not run,
    so it cannot be its fault, and a student never gets 0 for it. Any other failure is the grade.
    """
    grade_submission = import_otter().api.grade_submission
    saved = os.environ.get(LOOPBACK_ONLY)
    os.environ[LOOPBACK_ONLY] = "1"  # the kernel inherits it: a submission never reaches a real drone
    try:
        for attempt in range(1, KERNEL_STARTS + 1):
            result = SubmissionResult(submission, exercise)
            try:
                with warnings.catch_warnings():  # otter's own deprecation warnings are no part of a grade
                    warnings.simplefilter("ignore")
                    graded = grade_submission(submission, zip_path, quiet=True)
                break
            except Exception as exc:  # a notebook otter cannot run at all scores 0, with the reason
                result.error = f"{type(exc).__name__}: {exc}"
                if not kernel_failed_to_start(exc):
                    return result
                result.error += f" ({attempt} kernel start{'s' if attempt > 1 else ''})"
        else:
            return result
    finally:
        if saved is None:
            os.environ.pop(LOOPBACK_ONLY, None)
        else:
            os.environ[LOOPBACK_ONLY] = saved
    if graded.catastrophic_error is not None:
        result.error = str(graded.catastrophic_error)
    for question, test_file in graded.results.items():
        result.scores[question] = (float(test_file.score), float(test_file.possible))
        for case in test_file.test_case_results:
            result.cases.append(CaseResult(question, case.test_case.name, bool(case.test_case.hidden),
                                           float(case.test_case.points or 0), bool(case.passed), case.message))
    return result


def grade_submissions(submissions: Sequence[str | os.PathLike], course: str | os.PathLike, *,
          jobs: int = 3) -> list[SubmissionResult]:
    """Grade every notebook of ``submissions`` (files or folders of ``.ipynb``) against the built ``course``.

    Parameters
    ----------
    submissions : sequence of paths
    course : path
        A folder made by :func:`uavplan.course.build.build_course`.
    jobs : int
        Submissions graded at once (each in its own process and kernel; three keep two cores busy, since
        a kernel also waits on its start and its messages). The workers are forked, or spawned when
        the calling process runs threads (a Jupyter kernel does): a script that runs threads and
        grades must then call this under ``if __name__ == "__main__":``, as spawned workers import it.

    Raises
    ------
    InvalidInputError
        A submission is missing, not a notebook, or of no exercise of the course; the course
        folder is not a built course (each message names the file).
    """
    course = Path(course)
    manifest = load_manifest(course)
    if jobs < 1:
        raise InvalidInputError(f"--jobs {jobs}: must be at least 1")
    files = _submissions(submissions)
    if not files:
        raise InvalidInputError("no submission given")
    work = [(str(f.resolve()), ex, str(autograder_zip(course, ex).resolve()))
            for f, ex in ((f, exercise_of(f, manifest)) for f in files)]
    # always in worker processes, also one submission: otter changes the working folder and leaves
    # its log server's socket open, and neither may happen to the caller's process. Forked workers
    # share otter imported once here, but a process with threads (a Jupyter kernel, a test runner)
    # is not forked: a lock another thread held at the fork would stay held in the child for ever.
    fork = sys.platform == "linux" and threading.active_count() == 1
    if fork:
        import_otter()
    context = get_context("fork" if fork else "spawn")
    with ProcessPoolExecutor(max_workers=min(jobs, len(work)), mp_context=context) as pool:
        results = list(pool.map(_grade_one, *zip(*work)))
    for r, f in zip(results, files):
        r.submission = str(f)
    return results


def write_scores(results: Sequence[SubmissionResult], path: str | os.PathLike, manifest: dict | None = None) -> Path:
    """The score sheet: one row per submission, a column per question (``exercise``, ``q1`` ...), total, possible."""
    questions: list[str] = []
    for r in results:
        for q in (manifest or {}).get(r.exercise, {}).get("questions", {}) or r.scores:
            if q not in questions:
                questions.append(q)
    questions.sort(key=lambda q: (len(q), q))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["submission", "exercise", *questions, "total", "possible", "error"])
        for r in results:
            w.writerow([r.submission, r.exercise, *(_fmt(r.scores[q][0]) if q in r.scores else "" for q in questions),
                        _fmt(r.total), _fmt(r.possible), r.error])
    return path


def _fmt(x: float) -> str:
    return f"{x:g}"


def write_feedback(results: Sequence[SubmissionResult], folder: str | os.PathLike) -> list[Path]:
    """One text file per submission: each question's score and, for each failed case, what was expected."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for n, r in enumerate(results):
        lines = [f"{r.submission}: exercise {r.exercise}, {_fmt(r.total)} of {_fmt(r.possible)} points"]
        if r.error:
            lines.append(f"the notebook did not run to the end: {r.error}")
        for q, (score, possible) in r.scores.items():
            lines.append(f"\n{q}: {_fmt(score)} of {_fmt(possible)}")
            for c in r.cases:
                if c.question == q and not c.passed:
                    kind = "hidden test" if c.hidden else "public check"
                    lines.append(f"  {kind} {c.name} ({_fmt(c.points)} points):")
                    lines.extend("    " + line for line in c.message.splitlines())
        target = folder / f"{n:03d}_{Path(r.submission).stem}.txt"
        target.write_text("\n".join(lines) + "\n", encoding="utf-8")
        written.append(target)
    (folder / "results.json").write_text(json.dumps([
        {"submission": r.submission, "exercise": r.exercise, "scores": r.scores, "error": r.error,
         "failed": [c.__dict__ for c in r.failed()]} for r in results], indent=2) + "\n", encoding="utf-8")
    return written
