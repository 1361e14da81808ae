"""A real Flocke world for the dashboard's browser tests and screenshots.

World.start() runs build/bin/flocke-server on a fresh temporary data folder (ports chosen
by the system, read from its --ready-file) and fills it only through the real programs:
the CLI (`flocke`) makes a brain, a viewer and two robots, runs an A/B experiment and a
training job on the server; the robot (`flocke-robot`, MuJoCo) runs one session. A live
session (flocke-robot at 50 Hz in the background) is started and stopped on request.
Nothing is written to the store by hand.

Also here: the HTTP API from Python (urllib, `Authorization: Bearer` or a cookie) and a
headless Chromium for Selenium, which fails with a message naming deploy/install-deps.sh
when Chromium, chromedriver or Selenium is missing.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

INSTALL_HINT = ('install them with deploy/install-deps.sh (Debian packages chromium, chromium-driver, '
                'python3-selenium) and run the tests with /usr/bin/python3')
CHROMIUM = os.environ.get('FLOCKE_CHROMIUM', '/usr/bin/chromium')
CHROMEDRIVER = os.environ.get('FLOCKE_CHROMEDRIVER', '/usr/bin/chromedriver')
WINDOW = (1400, 900)


class FixtureError(RuntimeError):
    pass


def binaries_from_args(argv):
    """Takes --build DIR, --server-bin, --cli-bin, --robot-bin out of argv (the rest is
    left for unittest); the environment (FLOCKE_BUILD, FLOCKE_SERVER_BIN, ...) is the
    fallback, then ./build. Returns ({server, cli, robot}, remaining argv)."""
    keys = {'--build': 'build', '--server-bin': 'server', '--cli-bin': 'cli', '--robot-bin': 'robot'}
    found = {}
    rest = [argv[0]]
    i = 1
    while i < len(argv):
        a = argv[i]
        name, eq, value = a.partition('=')
        if name in keys:
            if not eq:
                if i + 1 >= len(argv):
                    raise SystemExit(f'{name} needs a value')
                value = argv[i + 1]
                i += 1
            found[keys[name]] = value
        else:
            rest.append(a)
        i += 1
    build = found.get('build') or os.environ.get('FLOCKE_BUILD') or 'build'
    bins = {
        'server': found.get('server') or os.environ.get('FLOCKE_SERVER_BIN') or os.path.join(build, 'bin', 'flocke-server'),
        'cli': found.get('cli') or os.environ.get('FLOCKE_CLI_BIN') or os.path.join(build, 'bin', 'flocke'),
        'robot': found.get('robot') or os.environ.get('FLOCKE_ROBOT_BIN') or os.path.join(build, 'bin', 'flocke-robot'),
    }
    bins = {k: os.path.abspath(v) for k, v in bins.items()}
    return bins, rest


def write_secret(path, text):
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, 'w') as f:
        f.write(text)


class World:
    BRAIN = 'demo'
    VIEWER = 'watcher'
    ROBOT = 'dog-1'
    IDLE_ROBOT = 'dog-2'  # granted the brain, never connects: an offline row in the fleet
    SESSION_STEPS = 300   # fewer than any chart's buckets (at least 100, one per pixel column)
    AB_STEPS = 500
    AB_SEEDS = 2

    def __init__(self, bins, log=None):
        self.bins = bins
        for k, p in bins.items():
            if not (os.path.isfile(p) and os.access(p, os.X_OK)):
                raise FixtureError(f'the {k} binary {p} is not built (cmake --build build -j2)')
        self.log = log or (lambda msg: print(msg, file=sys.stderr, flush=True))
        self.root = None
        self.server = None
        self.server_log = None
        self.live = None
        self.timings = []
        self.ab_sessions = []

    # ------------------------------------------------------------ the world

    def _timed(self, what, fn):
        t0 = time.monotonic()
        out = fn()
        self.timings.append((what, time.monotonic() - t0))
        return out

    def start(self):
        t0 = time.monotonic()
        self.root = tempfile.mkdtemp(prefix='flocke-web-')
        self.data = os.path.join(self.root, 'data')
        try:
            self._timed('server up', self._start_server)
            self._timed('brain, viewer, robots (CLI)', self._accounts)
            self._timed(f'A/B experiment ({self.AB_STEPS} steps x {self.AB_SEEDS} seeds, prepared)', self._ab)
            self._timed('training job on the server (1000 steps)', self._job)
            self._timed(f'robot session (MuJoCo, {self.SESSION_STEPS} steps, rate 0)', self._robot_session)
        except BaseException:
            self.stop()
            raise
        self.timings.append(('whole fixture', time.monotonic() - t0))
        self.log('flocke_fixture: ' + '; '.join(f'{w} {s:.2f} s' for w, s in self.timings))
        return self

    def _start_server(self):
        ready = os.path.join(self.root, 'ready')
        self.server_log = os.path.join(self.root, 'server.log')
        out = open(self.server_log, 'wb')
        self.server = subprocess.Popen(
            [self.bins['server'], '--data', self.data, '--listen', '127.0.0.1:0', '--http', '127.0.0.1:0',
             '--ready-file', ready], stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        out.close()
        deadline = time.monotonic() + 30
        while True:
            if self.server.poll() is not None:
                raise FixtureError(f'flocke-server exited with {self.server.returncode}:\n{self.server_log_tail()}')
            try:
                with open(ready) as f:
                    parts = f.read().split()
                if len(parts) == 2:
                    self.wire_port, self.http_port = int(parts[0]), int(parts[1])
                    break
            except (FileNotFoundError, ValueError):
                pass
            if time.monotonic() > deadline:
                raise FixtureError('flocke-server wrote no ready file within 30 s:\n' + self.server_log_tail())
            time.sleep(0.02)
        self.wire = f'127.0.0.1:{self.wire_port}'
        self.base = f'http://127.0.0.1:{self.http_port}/'
        self.admin_token_file = os.path.join(self.data, 'admin.token')
        with open(self.admin_token_file) as f:
            self.admin_token = f.read().strip()

    def _accounts(self):
        self.brain = self.cli('brain', 'create', self.BRAIN)
        self.viewer_token = self.cli('user', 'add', self.VIEWER, '--role', 'viewer')['token']
        self.viewer_token_file = os.path.join(self.root, 'viewer.token')
        write_secret(self.viewer_token_file, self.viewer_token)
        robot = self.cli('robot', 'add', self.ROBOT, '--brain', self.BRAIN)
        self.robot_token_file = os.path.join(self.root, 'robot.token')
        write_secret(self.robot_token_file, robot['token'])
        self.cli('robot', 'add', self.IDLE_ROBOT, '--brain', self.BRAIN)

    def _ab(self):
        before = {s['id'] for s in self.api('/api/v1/sessions?limit=1000')['sessions']}
        # the CLI's table goes to stdout; --json is not needed: the runs are the refs ab/...
        self.cli('ab', '--brain', self.BRAIN, '--steps', str(self.AB_STEPS), '--seeds', str(self.AB_SEEDS),
                 '--prepare', '--prepare-sessions', '2', '--prepare-steps', '2000', json_out=False)
        refs = self.api(f'/api/v1/brains/{self.BRAIN}')['refs']
        self.ab_refs = {r: v for r, v in refs.items() if r.startswith('ab/')}
        if len(self.ab_refs) != 3 * self.AB_SEEDS:
            raise FixtureError(f'the A/B run left refs {sorted(self.ab_refs)}')
        self.ab_run = sorted(self.ab_refs)[0].split('/')[1]
        after = self.api('/api/v1/sessions?limit=1000')['sessions']
        self.ab_sessions = [s for s in after if s['id'] not in before]

    def _job(self):
        self.job = self.cli('job', 'submit', self.BRAIN, '--steps', '1000', '--watch', last_line=True)
        if self.job.get('status') != 'succeeded':
            raise FixtureError(f'the training job did not succeed: {self.job}')

    def _robot_session(self):
        out = self.run([self.bins['robot'], '--server', self.wire, '--token-file', self.robot_token_file,
                        '--brain', self.BRAIN, '--steps', str(self.SESSION_STEPS), '--rate', '0', '--quiet',
                        '--spool', os.path.join(self.root, 'spool'), '--json'])
        result = json.loads(out)
        self.session_id = str(result['session'])
        if int(result['frames_stored']) != self.SESSION_STEPS:
            raise FixtureError(f'the robot session stored {result["frames_stored"]} frames')

    # ------------------------------------------------------------ a live session

    def start_live(self, steps=3000, rate=50):
        """flocke-robot at `rate` Hz in the background; returns the live session's id once
        the server has stored its first frames."""
        if self.live:
            raise FixtureError('a live robot is already running')
        before = {s['id'] for s in self.api('/api/v1/sessions?limit=1000')['sessions']}
        self.live_out = os.path.join(self.root, f'live-{len(before)}.out')
        out = open(self.live_out, 'wb')
        self.live = subprocess.Popen(
            [self.bins['robot'], '--server', self.wire, '--token-file', self.robot_token_file, '--brain', self.BRAIN,
             '--steps', str(steps), '--rate', str(rate), '--quiet', '--json',
             '--spool', os.path.join(self.root, f'spool-live-{len(before)}')],
            stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        out.close()
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            if self.live.poll() is not None:
                raise FixtureError(f'the live robot exited with {self.live.returncode}: {self._read(self.live_out)}')
            for s in self.api('/api/v1/sessions?live_only=true&limit=100')['sessions']:
                if s['id'] not in before and s['status'] == 'live' and int(s['frame_count']) > 0:
                    self.live_id = s['id']
                    return self.live_id
            time.sleep(0.1)
        raise FixtureError('the live session stored no frame within 20 s')

    def stop_live(self):
        """SIGINT to the live robot (it ends the session and pushes); returns its exit code."""
        p, self.live = self.live, None
        if p is None:
            return None
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
        return p.returncode

    # ------------------------------------------------------------ teardown

    def stop(self):
        self.stop_live()
        if self.server and self.server.poll() is None:
            self.server.send_signal(signal.SIGTERM)
            try:
                self.server.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.server.kill()
                self.server.wait()
        if self.root and not os.environ.get('FLOCKE_WEB_KEEP'):
            shutil.rmtree(self.root, ignore_errors=True)
        elif self.root:
            self.log(f'flocke_fixture: kept {self.root} (FLOCKE_WEB_KEEP)')

    def server_log_tail(self, n=40):
        if not self.server_log:
            return ''
        return '\n'.join(self._read(self.server_log).splitlines()[-n:])

    # ------------------------------------------------------------ programs, API

    @staticmethod
    def _read(path):
        try:
            with open(path, 'rb') as f:
                return f.read().decode('utf-8', 'replace')
        except FileNotFoundError:
            return ''

    def run(self, argv, timeout=120):
        p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, timeout=timeout)
        if p.returncode != 0:
            raise FixtureError(f'{" ".join(argv[:6])} ... exited with {p.returncode}:\n'
                               f'{p.stderr.decode(errors="replace")[-2000:]}')
        return p.stdout.decode()

    def cli(self, *args, json_out=True, last_line=False):
        """The CLI as admin: --data reads DATA/admin.token (the CLI has no --token-file;
        this keeps the token off the command line)."""
        argv = [self.bins['cli'], '--server', self.wire, '--data', self.data]
        if json_out:
            argv.append('--json')
        out = self.run(argv + list(args))
        if not json_out:
            return out
        if last_line:
            out = out.strip().splitlines()[-1]
        return json.loads(out)

    def url(self, path):
        return self.base.rstrip('/') + path

    def request(self, path, token=None, method='GET', body=None, headers=None):
        """(status, parsed JSON or None) of an HTTP API call; token None = admin, '' = none."""
        h = {'Accept': 'application/json'}
        tok = self.admin_token if token is None else token
        if tok:
            h['Authorization'] = f'Bearer {tok}'
        if headers:
            h.update(headers)
        data = None
        if body is not None:
            data = json.dumps(body).encode()
            h['Content-Type'] = 'application/json'
        req = urllib.request.Request(self.url(path), data=data, method=method, headers=h)
        try:
            with urllib.request.urlopen(req, timeout=30) as r:
                status, raw = r.status, r.read()
        except urllib.error.HTTPError as e:
            status, raw = e.code, e.read()
        try:
            return status, json.loads(raw) if raw else None
        except ValueError:
            return status, None

    def api(self, path, token=None):
        status, body = self.request(path, token)
        if status != 200:
            raise FixtureError(f'GET {path} answered {status}: {body}')
        return body

    def frames(self, session_id, start=0):
        """Every stored frame of a session from `start` on (the HTTP API, in pages)."""
        out = []
        seq = start
        while True:
            b = self.api(f'/api/v1/sessions/{session_id}/frames?from={seq}&limit=1000')
            batch = b.get('frames', [])
            if not batch:
                return out
            out.extend(batch)
            seq = int(batch[-1]['sequence']) + 1

    def export_csv(self, session_id):
        """A session's frames through the CLI and the wire (not the HTTP API): a list of dicts
        keyed by the CSV header (vectors as name_0 ... name_11), numbers as floats, anything
        else (the spikes' bytes, empty while nobody watched) as the text."""
        def value(v):
            try:
                return float(v)
            except ValueError:
                return v
        text = self.cli('session', 'export', str(session_id), json_out=False)
        lines = text.strip().splitlines()
        header = lines[0].split(',')
        rows = [dict(zip(header, (value(v) for v in line.split(',')))) for line in lines[1:]]
        if any(len(r) != len(header) for r in rows):
            raise FixtureError('the CSV has lines of another length than its header')
        return rows


# ---------------------------------------------------------------- the browser

def require_browser():
    """Selenium's webdriver module, or FixtureError naming deploy/install-deps.sh."""
    try:
        from selenium import webdriver  # noqa: F401
    except ImportError as e:
        raise FixtureError(f'Selenium is missing ({e}) for {sys.executable}: {INSTALL_HINT}') from e
    for what, path in (('Chromium', CHROMIUM), ('chromedriver', CHROMEDRIVER)):
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            raise FixtureError(f'{what} is missing ({path}): {INSTALL_HINT}')
    return webdriver


def make_driver():
    webdriver = require_browser()
    from selenium.webdriver.chrome.service import Service  # webdriver.ChromeService is 4.10+
    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ('--headless=new', '--no-sandbox', '--disable-gpu', f'--window-size={WINDOW[0]},{WINDOW[1]}',
              '--force-device-scale-factor=1', '--hide-scrollbars', '--lang=en-US'):
        opts.add_argument(a)
    opts.set_capability('goog:loggingPrefs', {'browser': 'ALL'})
    try:
        driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    except Exception as e:  # a broken install: say what to do
        raise FixtureError(f'Chromium did not start through {CHROMEDRIVER} ({e}): {INSTALL_HINT}; '
                           'Selenium reaches chromedriver as "localhost", so that name must '
                           'resolve (/etc/hosts)') from e
    driver.set_script_timeout(30)
    driver.set_page_load_timeout(30)
    return driver


class Dashboard:
    """The dashboard in one browser: log in, open a page and wait for data-loaded."""

    def __init__(self, world, driver):
        self.world = world
        self.d = driver

    def logs(self):
        """The browser's console since the last call."""
        return self.d.get_log('browser')

    def main_attr(self, name):
        return self.d.execute_script('const m = document.getElementById("main"); return m ? m.getAttribute(arguments[0]) : null;', name)

    def wait_for(self, fn, timeout=15, what='the condition'):
        deadline = time.monotonic() + timeout
        last = None
        while time.monotonic() < deadline:
            try:
                last = fn()
                if last:
                    return last
            except Exception as e:  # a page in the middle of being rebuilt
                last = e
            time.sleep(0.05)
        raise AssertionError(f'timed out after {timeout} s waiting for {what} (last: {last!r})')

    def wait_loaded(self, page, timeout=20):
        self.wait_for(lambda: self.main_attr('data-page') == page and self.main_attr('data-loaded') == 'true',
                      timeout, f'#main[data-page={page}][data-loaded=true]')

    def open(self, hash_path, page, fresh=True):
        """Opens BASE#/hash_path as a whole new document (fresh) and waits for data-loaded."""
        if fresh:
            self.d.get('about:blank')
        self.d.get(self.world.base + '#/' + hash_path)
        self.wait_loaded(page)

    def login(self, token):
        self.d.get('about:blank')
        self.d.get(self.world.base)
        self.wait_loaded('login')
        from selenium.webdriver.common.by import By
        self.d.find_element(By.ID, 'login-token').send_keys(token)
        self.d.find_element(By.ID, 'login-submit').click()
        self.wait_for(lambda: self.main_attr('data-page') not in (None, 'login'), 15, 'a page after the login')
        self.wait_loaded('fleet')

    def logout(self):
        from selenium.webdriver.common.by import By
        self.d.find_element(By.ID, 'logout').click()
        self.wait_loaded('login')

    def fetch(self, method, path, body=None, headers=None):
        """fetch() from the page (its cookie, same origin): {status, body}."""
        return self.d.execute_async_script('''
            const [method, path, body, headers, done] = arguments;
            const init = {method, credentials: 'same-origin', cache: 'no-store', headers: Object.assign({Accept: 'application/json'}, headers || {})};
            if (body !== null) { init.body = JSON.stringify(body); init.headers['Content-Type'] = 'application/json'; }
            fetch(path, init).then(async (r) => done({status: r.status, body: await r.text()}))
              .catch((e) => done({status: -1, body: String(e)}));''', method, path, body, headers or {})
