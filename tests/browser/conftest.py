"""JupyterLab in headless Chromium, for the browser tests (``-m browser``).

One JupyterLab server per test session, bound to 127.0.0.1 on a free port with a random
token, serving a temporary folder; one headless Chromium (Debian's ``/usr/bin/chromium``,
driven by Playwright with ``executable_path``; Playwright never downloads a browser here)
with a fresh profile. Every test gets a new page that opens its notebook in a fresh
workspace (otherwise Lab reopens the previous notebook and "Run All" runs that one).

No outside connections: Lab's news, update check and extension manager are off, Chromium
runs with its background services off and a host resolver that only knows 127.0.0.1, and
every request the page makes to another host is aborted (and recorded, so a test can
assert that there were none).

Screenshots go to ``out/test-artifacts/browser/``; with ``UAVPLAN_UPDATE_SCREENSHOTS=1``
the ones meant for README are also copied to ``docs/screenshots/``.

When Chromium, JupyterLab or Playwright is missing the tests skip with the reason, except
under CI (``CI`` set), where that is a failure.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CHROMIUM = os.environ.get("UAVPLAN_CHROMIUM", "/usr/bin/chromium")
ARTIFACTS = REPO / "out" / "test-artifacts" / "browser"
README_SCREENSHOTS = REPO / "docs" / "screenshots"
CHROMIUM_FLAGS = [
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-quic",
    "--no-first-run", "--no-default-browser-check", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--disable-default-apps", "--disable-extensions",
    "--disable-domain-reliability", "--disable-client-side-phishing-detection", "--metrics-recording-only",
    "--no-pings", "--disable-features=Translate,OptimizationHints,MediaRouter,DialMediaRouteProvider",
    "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
]
# Lab plugins that would fetch from the internet or cover the page.
DISABLED_PLUGINS = [
    "@jupyterlab/apputils-extension:announcements",
    "@jupyterlab/extensionmanager-extension",
]


def _missing(what: str) -> None:
    if os.environ.get("CI"):
        pytest.fail(f"browser tests: {what}")
    pytest.skip(f"browser tests: {what}")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class LabServer:
    """A running JupyterLab: its base URL, token and served folder."""

    url: str
    token: str
    root: Path
    process: subprocess.Popen
    log: Path

    def add_notebook(self, source: Path | str, name: str | None = None) -> str:
        """Copy a notebook into the served folder (a jupytext ``.py`` becomes ``.ipynb``); its name there."""
        import jupytext
        import nbformat

        source = Path(source)
        name = name or source.with_suffix(".ipynb").name
        nb = jupytext.read(source) if source.suffix == ".py" else nbformat.read(source, as_version=4)
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        nbformat.write(nb, self.root / name)
        return name

    def add_cells(self, name: str, cells: list[str]) -> str:
        """Write a notebook of code cells into the served folder."""
        import nbformat

        nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
        nbformat.write(nb, self.root / name)
        return name

    def api(self, path: str, method: str = "GET"):
        """Call the server's REST API; the parsed JSON answer (None when empty)."""
        request = urllib.request.Request(f"{self.url}{path}", method=method,
                                         headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(request, timeout=20) as r:
            body = r.read()
        return json.loads(body) if body else None

    def shutdown_kernels(self) -> None:
        """Shut down every session's kernel (so that tests do not pile kernels up)."""
        for session in self.api("/api/sessions"):
            self.api(f"/api/sessions/{session['id']}", method="DELETE")


def _kernel_env(home: Path) -> dict:
    """The server's environment: the project's venv first on PATH, private Jupyter folders,
    no Agg backend forced on the kernels (the test harness sets one for itself)."""
    env = {k: v for k, v in os.environ.items() if k not in ("MPLBACKEND", "JUPYTER_PLATFORM_DIRS")}
    venv_bin = str(Path(sys.executable).parent)
    env["PATH"] = venv_bin + os.pathsep + env.get("PATH", "")
    for var, sub in (("JUPYTER_CONFIG_DIR", "config"), ("JUPYTER_RUNTIME_DIR", "runtime"),
                     ("JUPYTERLAB_SETTINGS_DIR", "settings"), ("JUPYTERLAB_WORKSPACES_DIR", "workspaces"),
                     ("IPYTHONDIR", "ipython"), ("MPLCONFIGDIR", "mpl")):
        (home / sub).mkdir(parents=True, exist_ok=True)
        env[var] = str(home / sub)
    env["JUPYTER_DATA_DIR"] = str(home / "data")
    env["UAVPLAN_FAST"] = "1"
    env.setdefault("UAVPLAN_VIZ3D", "matplotlib")
    return env


@pytest.fixture(scope="session")
def lab_server(tmp_path_factory) -> LabServer:
    """JupyterLab on 127.0.0.1, a free port and a random token, serving a temporary folder."""
    try:
        import jupyterlab  # noqa: F401
    except ImportError:
        _missing("jupyterlab is not installed (the lab extra)")
    home = tmp_path_factory.mktemp("jupyter-home")
    root = tmp_path_factory.mktemp("lab-root")
    env = _kernel_env(home)
    labconfig = home / "config" / "labconfig"
    labconfig.mkdir(parents=True, exist_ok=True)
    (labconfig / "page_config.json").write_text(
        json.dumps({"disabledExtensions": {p: True for p in DISABLED_PLUGINS}}))
    tracker = home / "settings" / "@jupyterlab" / "notebook-extension"
    tracker.mkdir(parents=True, exist_ok=True)
    # start the notebook's kernel without asking which; keep every cell laid out (with the
    # default "contentVisibility" windowing, cells out of view have no text to read)
    (tracker / "tracker.jupyterlab-settings").write_text(
        json.dumps({"autoStartDefaultKernel": True, "windowingMode": "none"}))
    port, token = _free_port(), secrets.token_hex(16)
    log = home / "jupyterlab.log"
    cmd = [sys.executable, "-m", "jupyterlab", "--no-browser", "--allow-root", "--ip", "127.0.0.1",
           "--port", str(port), "--port-retries=0", f"--ServerApp.token={token}",
           f"--ServerApp.root_dir={root}", "--ServerApp.open_browser=False",
           "--LabApp.news_url=None", "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
           "--ServerApp.terminals_enabled=False", "--LanguageServerManager.autodetect=False"]
    with open(log, "wb") as out:
        proc = subprocess.Popen(cmd, cwd=root, env=env, stdout=out, stderr=subprocess.STDOUT)
    server = LabServer(f"http://127.0.0.1:{port}", token, root, proc, log)
    deadline = time.monotonic() + 90
    while True:
        try:
            server.api("/api/status")
            break
        except (urllib.error.URLError, ConnectionError, OSError):
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                pytest.fail(f"JupyterLab did not start (exit {proc.poll()}):\n{log.read_text()[-3000:]}")
            time.sleep(0.3)
    yield server
    proc.terminate()
    try:
        proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(timeout=10)


@pytest.fixture(scope="session")
def chromium(tmp_path_factory):
    """A headless Chromium context with a fresh profile (Playwright, Debian's browser)."""
    if not Path(CHROMIUM).exists():
        _missing(f"{CHROMIUM} not found (apt-get install chromium)")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("playwright is not installed (the dev extra)")
    profile = tmp_path_factory.mktemp("chromium-profile")
    with sync_playwright() as p:
        context = p.chromium.launch_persistent_context(
            str(profile), executable_path=CHROMIUM, headless=True, args=CHROMIUM_FLAGS,
            viewport={"width": 1400, "height": 1500}, device_scale_factor=1, accept_downloads=True)
        context.set_default_timeout(30_000)
        yield context
        context.close()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    """Where the browser tests write their screenshots (under out/, not committed)."""
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    return ARTIFACTS


@dataclass
class LabPage:
    """One Chromium page on the Lab server, with the few moves the tests need."""

    page: object
    server: LabServer
    artifacts: Path
    blocked_requests: list = field(default_factory=list)

    def open_notebook(self, name: str) -> None:
        """Open ``name`` in a fresh workspace and wait until its kernel is idle."""
        workspace = "t" + uuid.uuid4().hex[:10]
        url = f"{self.server.url}/lab/workspaces/{workspace}/tree/{name}?reset&token={self.server.token}"
        self.page.goto(url)
        self.page.wait_for_selector(".jp-NotebookPanel .jp-Notebook .jp-Cell", timeout=60_000)
        self.wait_idle(timeout=60)

    def wait_idle(self, timeout: float = 120) -> None:
        """Wait until the notebook has a kernel and it reports idle (before a kernel is
        connected the execution indicator already says idle, so the status bar is read too)."""
        self.page.wait_for_function(
            """() => {
                const ind = document.querySelector('.jp-Notebook-ExecutionIndicator');
                const texts = [...document.querySelectorAll('.jp-StatusBar-TextItem')].map(e => e.textContent);
                return ind && ind.dataset.status === 'idle'
                    && texts.some(t => / \\| Idle$/.test(t) && !t.startsWith('No Kernel'));
            }""", timeout=timeout * 1000, polling=200)

    def run_all(self, timeout: float = 150) -> None:
        """Run ▸ Run All Cells, then wait until every code cell has run and the kernel is idle."""
        self.page.click("div.lm-MenuBar-itemLabel:text-is('Run')")
        self.page.click("li[data-command='runmenu:run-all']")
        self.page.wait_for_function(
            """() => {
                const prompts = [...document.querySelectorAll('.jp-CodeCell .jp-InputArea-prompt')];
                return prompts.length > 0 && prompts.every(p => /\\[\\d+\\]/.test(p.textContent));
            }""", timeout=timeout * 1000, polling=250)
        self.wait_idle(timeout)

    def errors(self) -> list[str]:
        """Texts of the error outputs (tracebacks) in the open notebook."""
        sel = ", ".join(f".jp-RenderedText[data-mime-type='application/vnd.jupyter.{k}']" for k in ("stderr", "error"))
        return [e.inner_text() for e in self.page.query_selector_all(sel) if "Error" in e.inner_text()]

    def screenshot(self, name: str, locator=None, readme: bool = False) -> Path:
        """Save a PNG in the artifacts folder (and, for README ones, in docs/screenshots when asked)."""
        out = self.artifacts / f"{name}.png"
        (locator or self.page).screenshot(path=str(out))
        if readme and os.environ.get("UAVPLAN_UPDATE_SCREENSHOTS") == "1":
            README_SCREENSHOTS.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(out, README_SCREENSHOTS / f"{name}.png")
        return out


def new_lab_page(chromium, lab_server: LabServer, artifacts: Path) -> LabPage:
    """A new page on the Lab server; outside requests are aborted and listed in ``blocked_requests``."""
    page = chromium.new_page()
    lp = LabPage(page, lab_server, artifacts)

    def guard(route):
        url = route.request.url
        if url.startswith(("http://127.0.0.1:", "ws://127.0.0.1:", "data:", "blob:")):
            route.continue_()
        else:
            lp.blocked_requests.append(url)
            route.abort()

    page.route("**/*", guard)
    return lp


@pytest.fixture(scope="session")
def lab_page_factory(chromium, lab_server, artifacts):
    """Make pages for fixtures of a wider scope than a test (close them, then shut the kernels down)."""
    return lambda: new_lab_page(chromium, lab_server, artifacts)


@pytest.fixture
def lab(chromium, lab_server, artifacts):
    """A new page on the Lab server for one test; its kernels are shut down after it."""
    lp = new_lab_page(chromium, lab_server, artifacts)
    yield lp
    lp.page.close()
    lab_server.shutdown_kernels()
