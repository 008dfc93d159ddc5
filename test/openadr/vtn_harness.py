"""A real OpenADR 3 VTN for the tests (docs/openadr.md "Testing against a real VTN"): a PostgreSQL 15
cluster of the test's own on loopback, openleadr-vtn 0.2.8 with OAUTH_TYPE=INTERNAL on it, and an
operator who sets it up through the VTN's own API. stdlib only."""
import base64
import json
import os
import pathlib
import shutil
import subprocess
import tempfile
import time
import urllib.error
import urllib.parse
import urllib.request

SETUP = "tools/setup.sh --vtn (it builds openleadr-vtn 0.2.8 into /var/cache/pevsched/vtn, or $PEV_VTN_CACHE)"
PG_BIN = pathlib.Path("/usr/lib/postgresql/15/bin")
# The first business-logic user, as the VTN's own fixtures insert it (its docs' set-up step):
# client bl-client, secret bl-client (argon2 hash from openleadr-vtn's fixtures/users.sql).
BOOTSTRAP_SQL = """
INSERT INTO "user" (id, reference, description, scopes, created, modified) VALUES ('bl-client', 'bl-client-ref',
 null, '{"read_all", "write_programs", "write_events", "write_users"}',
 now(), now());
INSERT INTO user_credentials (user_id, client_id, client_secret) VALUES ('bl-client', 'bl-client',
 '$argon2id$v=19$m=16,t=2,p=1$MWt1QVNFdHdlZVJhNEZzUA$Rmkguwgaz+A2GWIaDRtv8w');
"""


class Fail(Exception):
    pass


def vtn_binary():
    cache = pathlib.Path(os.environ.get("PEV_VTN_CACHE", "/var/cache/pevsched/vtn"))
    exe = cache / "bin" / "openleadr-vtn"
    if not exe.is_file():
        raise Fail(f"no VTN at {exe}: run {SETUP}")
    if not (PG_BIN / "initdb").is_file():
        raise Fail(f"no PostgreSQL 15 at {PG_BIN}: run {SETUP}")
    return exe


def as_postgres(cmd, **kw):
    """PostgreSQL refuses to run as root: its commands run as the postgres user then."""
    if os.geteuid() == 0:
        cmd = ["runuser", "-u", "postgres", "--"] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise Fail(f"{' '.join(cmd[:6])}... exited {r.returncode}: {r.stderr[-2000:]}")
    return r


class Vtn:
    def __init__(self, port):
        self.exe = vtn_binary()
        self.pg_port, self.port = port + 1, port + 2
        self.url = f"http://127.0.0.1:{self.port}"
        self.dir = pathlib.Path(tempfile.mkdtemp(prefix="pev_vtn_"))
        self.pgdata = self.dir / "pg"
        self.proc = None
        self.token = None

    def __enter__(self):
        try:
            return self.set_up()
        except BaseException:
            self.__exit__()  # __exit__ does not run when __enter__ raises: stop what started
            raise

    def set_up(self):
        self.pgdata.mkdir()
        if os.geteuid() == 0:
            shutil.chown(self.dir, "postgres")
            shutil.chown(self.pgdata, "postgres")
        as_postgres([str(PG_BIN / "initdb"), "-D", str(self.pgdata), "-A", "trust", "-U", "postgres"])
        as_postgres([str(PG_BIN / "pg_ctl"), "-D", str(self.pgdata), "-w", "-l", str(self.pgdata / "log"), "-o",
                     f"-p {self.pg_port} -k {self.pgdata} -c listen_addresses=127.0.0.1", "start"])
        self.psql("CREATE DATABASE vtn;", db="postgres")
        self.start()
        self.finish_migrations()
        self.psql(BOOTSTRAP_SQL)
        self.token = self.get_token("bl-client", "bl-client")
        return self

    def __exit__(self, *exc):
        self.stop()
        subprocess.run((["runuser", "-u", "postgres", "--"] if os.geteuid() == 0 else []) +
                       [str(PG_BIN / "pg_ctl"), "-D", str(self.pgdata), "-m", "immediate", "stop"],
                       capture_output=True)
        shutil.rmtree(self.dir, ignore_errors=True)

    def finish_migrations(self):
        """openleadr-vtn 0.2.8's migration 20260506070840 (and a later one) select from a subquery
        without an alias, which PostgreSQL 16 allows and Debian 12's 15 refuses: the VTN logs the
        failure, keeps the schema before it and serves on. The rest are applied here with the alias
        added (the VTN tries again at each start and fails the same way, harmlessly)."""
        done = as_postgres(["psql", "-h", "127.0.0.1", "-p", str(self.pg_port), "-U", "postgres", "-d", "vtn",
                            "-At", "-c", "SELECT max(version) FROM _sqlx_migrations WHERE success"]).stdout.strip()
        migrations = self.exe.parent.parent / "migrations"
        if not migrations.is_dir():
            raise Fail(f"no {migrations} (the VTN's migrations): run {SETUP}")
        for f in sorted(migrations.glob("*.sql")):
            if f.name.split("_")[0].isdigit() and int(f.name.split("_")[0]) > int(done or 0):
                sql = f.read_text().replace("FROM (SELECT unnest(_scopes) AS scope)",
                                            "FROM (SELECT unnest(_scopes) AS scope) AS s")
                self.psql(sql)

    def psql(self, sql, db="vtn"):
        as_postgres(["psql", "-h", "127.0.0.1", "-p", str(self.pg_port), "-U", "postgres", "-d", db,
                     "-v", "ON_ERROR_STOP=1", "-q", "-c", sql])

    def start(self):
        env = dict(os.environ, PORT=str(self.port), OAUTH_TYPE="INTERNAL",
                   OAUTH_BASE64_SECRET=base64.b64encode(b"pevsched test secret, 32 bytes +").decode(),
                   OAUTH_TOKEN_URL=f"{self.url}/auth/token",
                   DATABASE_URL=f"postgres://postgres@127.0.0.1:{self.pg_port}/vtn", RUST_LOG="warn")
        self.log = open(self.dir / "vtn.log", "a")
        self.proc = subprocess.Popen([str(self.exe)], env=env, stdout=self.log, stderr=subprocess.STDOUT)
        for _ in range(600):  # migrations on a loaded machine: up to a minute
            if self.proc.poll() is not None:
                raise Fail(f"the VTN exited with {self.proc.returncode}: {(self.dir / 'vtn.log').read_text()[-2000:]}")
            try:
                status, _ = self.request("GET", "/programs", auth=False)
                if status == 401:  # up, and refusing a request without a bearer token
                    return
            except OSError:
                pass
            time.sleep(0.1)
        raise Fail("the VTN did not start within 60 s")

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(timeout=30)
        self.proc = None

    def request(self, method, path, body=None, auth=True, form=None):
        headers = {}
        data = None
        if form is not None:
            data = urllib.parse.urlencode(form).encode()
            headers["Content-Type"] = "application/x-www-form-urlencoded"
        elif body is not None:
            data = json.dumps(body).encode()
            headers["Content-Type"] = "application/json"
        if auth:
            headers["Authorization"] = f"Bearer {self.token}"
        req = urllib.request.Request(self.url + path, data=data, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                return r.status, json.loads(r.read() or b"null")
        except urllib.error.HTTPError as e:
            return e.code, e.read().decode(errors="replace")

    def get_token(self, client_id, secret):
        status, answer = self.request("POST", "/auth/token", auth=False, form={
            "grant_type": "client_credentials", "client_id": client_id, "client_secret": secret})
        if status != 200:
            raise Fail(f"operator token: HTTP {status} {answer}")
        return answer["access_token"]

    def ok(self, method, path, body=None):
        status, answer = self.request(method, path, body)
        if status not in (200, 201):
            raise Fail(f"{method} {path}: HTTP {status} {answer}")
        return answer

    # The operator's set-up, through the VTN's API.
    def add_ven_user(self, client_id, secret):
        user = self.ok("POST", "/users", {"reference": client_id, "description": "pevsched fleet",
                                           "scope": ["read_all", "write_reports_ven"]})
        self.ok("POST", f"/users/{user['id']}", {"client_id": client_id, "client_secret": secret})

    def add_program(self, name):
        return self.ok("POST", "/programs", {"objectType": "PROGRAM", "programName": name})["id"]

    def add_event(self, event):
        return self.ok("POST", "/events", event)["id"]


def cap_event(program_id, name, start, duration, caps, units="KW", payload_type="IMPORT_CAPACITY_LIMIT"):
    return {"objectType": "EVENT", "programID": program_id, "eventName": name, "priority": None,
            "intervalPeriod": {"start": start, "duration": duration},
            "payloadDescriptors": [{"objectType": "EVENT_PAYLOAD_DESCRIPTOR", "payloadType": payload_type,
                                    "units": units}],
            "intervals": [{"id": i, "payloads": [{"type": payload_type, "values": [c]}]} for i, c in enumerate(caps)]}


def signals_config(vtn_url, program, signal_file, secret="pevsched-secret", extra=()):
    sets = ["grid.signals=openadr3", f"openadr.url={vtn_url}", f"openadr.program={program}",
            "openadr.client_id=pevsched", f"openadr.client_secret={secret}", f"openadr.signal_file={signal_file}",
            "openadr.default_cap_kw=60", "openadr.safe_cap_kw=15", "openadr.poll_interval_s=0.2",
            "openadr.timeout_s=2", "openadr.stale_after_s=600"]
    return [a for s in list(sets) + list(extra) for a in ("--set", s)]


def run_signals(bin_dir, root, sets, polls=1, state=None):
    cmd = [str(pathlib.Path(bin_dir) / "pev-signals"), "--config", str(pathlib.Path(root) / "config/fleet.yaml"),
           "--polls", str(polls)] + sets + (["--state", str(state)] if state else [])
    # The backstop only turns a hang into a failure; nothing here asserts a time.
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)
