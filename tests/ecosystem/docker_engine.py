"""A Docker engine, base images and the ikd image for the container tests.

The container tests (tests/ecosystem/container_*_test.py, CTest label
"container") use the engine the machine runs. When `docker info` fails they
start `dockerd --storage-driver vfs` themselves (as root; vfs needs no kernel
overlay support) and stop it again at the end. With CI=true a missing or
unstartable engine is a failure; elsewhere the tests are skipped with the
reason.

No image registry may be reachable: when debian:bookworm or
debian:bookworm-slim is missing, it is made locally from Debian packages
(mmdebstrap --variant=minbase, then docker import) and the test says so.
Users elsewhere pull the real images; the Dockerfile is the same.
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

import ecoutil

IMAGE = "ikd:latest"
# The edge proxy's image (docker/edge/Dockerfile), run by the compose test.
EDGE_IMAGE = "ikd-edge:latest"
BASE_IMAGES = ("debian:bookworm", "debian:bookworm-slim")
DOCKERD_START_TIMEOUT_SECONDS = 60
DOCKERD_STOP_TIMEOUT_SECONDS = 30
BUILD_TIMEOUT_SECONDS = 1800
BASE_IMAGE_TIMEOUT_SECONDS = 600


def log(message):
    print(f"[container] {message}", flush=True)


def unavailable(reason):
    """Fails in CI, skips elsewhere; either way says why."""
    if ecoutil.in_ci():
        raise AssertionError(f"container tests cannot run (CI=true): "
                             f"{reason}")
    raise unittest.SkipTest(reason)


def docker(*args, timeout=120, check=True, input_text=None):
    """Runs the docker CLI; the CompletedProcess (raises on failure)."""
    return ecoutil.run(["docker", *args], timeout=timeout, check=check,
                       input_text=input_text)


class Engine:
    """The Docker engine for one test program; start() and stop()."""

    def __init__(self):
        self._dockerd = None
        self._log = None

    def _answers(self):
        done = ecoutil.run(["docker", "info", "--format",
                            "{{.ServerVersion}}"], timeout=30)
        return done.returncode == 0 and done.stdout.strip() != ""

    def start(self):
        if shutil.which("docker") is None:
            unavailable("no docker CLI (the docker.io package, "
                        "scripts/packages.txt group test)")
        if self._answers():
            log("using the Docker engine that is running")
            return self
        dockerd = shutil.which("dockerd") or "/usr/sbin/dockerd"
        if not os.access(dockerd, os.X_OK):
            unavailable("docker info fails and there is no dockerd to start "
                        "(install docker.io)")
        if os.geteuid() != 0:
            unavailable("docker info fails and starting dockerd needs root")
        self._log = tempfile.NamedTemporaryFile(
            prefix="ik-dockerd-", suffix=".log", delete=False)
        log(f"no engine answers: starting dockerd --storage-driver vfs "
            f"(log {self._log.name})")
        self._dockerd = subprocess.Popen(
            [dockerd, "--storage-driver", "vfs"], stdin=subprocess.DEVNULL,
            stdout=self._log, stderr=subprocess.STDOUT)
        if not ecoutil.wait_until(
                lambda: self._dockerd.poll() is not None or self._answers(),
                DOCKERD_START_TIMEOUT_SECONDS, interval=0.5) or \
                self._dockerd.poll() is not None:
            tail = self._log_tail()
            self.stop()
            unavailable(f"dockerd did not start within "
                        f"{DOCKERD_START_TIMEOUT_SECONDS} s:\n{tail}")
        log("dockerd is up")
        return self

    def _log_tail(self):
        if not self._log:
            return ""
        with open(self._log.name, encoding="utf-8", errors="replace") as f:
            return "".join(f.readlines()[-20:])

    def stop(self):
        """Stops the dockerd this object started (none otherwise)."""
        if self._dockerd is None:
            return
        if self._dockerd.poll() is None:
            self._dockerd.terminate()
            try:
                self._dockerd.wait(DOCKERD_STOP_TIMEOUT_SECONDS)
            except subprocess.TimeoutExpired:
                self._dockerd.kill()
                self._dockerd.wait(10)
        log("stopped the dockerd this test started")
        self._dockerd = None
        if self._log:
            os.unlink(self._log.name)
            self._log = None


def image_exists(name):
    return docker("image", "inspect", name, check=False,
                  timeout=30).returncode == 0


def ensure_base_images():
    """Makes debian:bookworm(-slim) from Debian packages when missing."""
    missing = [name for name in BASE_IMAGES if not image_exists(name)]
    if not missing:
        return
    if shutil.which("mmdebstrap") is None:
        unavailable(f"{', '.join(missing)} missing and no mmdebstrap to make "
                    f"them (scripts/packages.txt group test)")
    log(f"{', '.join(missing)} not present and no registry to pull from: "
        f"making a minbase bookworm with mmdebstrap and docker import")
    start = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="ik-base-") as tmp:
        tarball = os.path.join(tmp, "bookworm.tar")
        ecoutil.run(["mmdebstrap", "--variant=minbase", "--quiet",
                     "bookworm", tarball], timeout=BASE_IMAGE_TIMEOUT_SECONDS,
                    check=True)
        docker("import", tarball, BASE_IMAGES[0], timeout=300)
    for name in BASE_IMAGES[1:]:
        docker("tag", BASE_IMAGES[0], name)
    log(f"made {', '.join(BASE_IMAGES)} locally in "
        f"{time.monotonic() - start:.0f} s")


def build_image():
    """docker build of docker/Dockerfile as IMAGE; seconds it took."""
    return _build(ecoutil.source("docker", "Dockerfile"), IMAGE,
                  ecoutil.source(),
                  ["--build-arg", f"IKD_VERSION={ecoutil.project_version()}"])


def build_edge_image():
    """docker build of docker/edge/Dockerfile (context docker/edge) as
    EDGE_IMAGE; seconds it took. Unchanged layers come from the cache, so a
    rebuild after an edit to haproxy.cfg takes seconds."""
    return _build(ecoutil.source("docker", "edge", "Dockerfile"), EDGE_IMAGE,
                  ecoutil.source("docker", "edge"))


def _build(dockerfile, tag, context, extra_args=()):
    ensure_base_images()
    start = time.monotonic()
    log(f"docker build -f {os.path.relpath(dockerfile, ecoutil.SOURCE_DIR)} "
        f"-t {tag} (--network host: apt in the build reaches the Debian "
        f"mirror that way)")
    done = ecoutil.run(
        ["docker", "build", "--network", "host", "-f", dockerfile, "-t", tag,
         *extra_args, context], timeout=BUILD_TIMEOUT_SECONDS)
    if done.returncode != 0:
        raise AssertionError(f"docker build failed:\n{done.stdout[-6000:]}\n"
                             f"{done.stderr[-6000:]}")
    seconds = time.monotonic() - start
    size = docker("image", "inspect", "--format", "{{.Size}}",
                  tag).stdout.strip()
    log(f"built {tag} in {seconds:.0f} s, {int(size) / 1e6:.0f} MB")
    return seconds


def host_port(container, port):
    """The 127.0.0.1 host port published for the container's `port`."""
    out = docker("port", container, f"{port}/tcp").stdout.split()
    for address in out:
        host, _, number = address.rpartition(":")
        if host == "127.0.0.1":
            return f"127.0.0.1:{number}"
    raise AssertionError(f"{container} publishes {port} on {out}, not on "
                         f"127.0.0.1")


def health(container):
    return docker("inspect", "--format", "{{.State.Health.Status}}",
                  container, check=False).stdout.strip()


def wait_healthy(container, timeout):
    status = ecoutil.wait_until(lambda: health(container) == "healthy",
                                timeout, interval=0.5)
    if not status:
        logs = docker("logs", container, check=False)
        raise AssertionError(f"{container} not healthy after {timeout} s "
                             f"(status {health(container)!r}):\n"
                             f"{logs.stdout[-3000:]}{logs.stderr[-3000:]}")


def scrape_inside(container, port=9464):
    """/metrics of ikd (or, on 8404, the edge) inside `container`, read from
    inside it (bash's /dev/tcp on the container's own loopback; the images
    have no curl)."""
    script = (f"exec 3<>/dev/tcp/127.0.0.1/{port} && "
              f"printf 'GET /metrics HTTP/1.0\\r\\nHost: x\\r\\n\\r\\n' >&3 "
              f"&& cat <&3")
    raw = docker("exec", container, "bash", "-c", script).stdout
    # Text mode has turned the header's CRLFs into newlines.
    head, _, body = raw.partition("\n\n")
    if not re.match(r"HTTP/1\.[01] 200 ", head):
        raise AssertionError(f"/metrics in {container}: {head!r}")
    if re.search(r"^transfer-encoding:\s*chunked", head, re.I | re.M):
        body = _unchunk(body)
    return ecoutil.parse_metrics(body)


def _unchunk(body):
    """A chunked body (as text, CRLFs read as newlines) without its chunk
    framing; HAProxy's exporter answers chunked even to HTTP/1.0."""
    out = []
    rest = body
    while rest:
        size_line, _, rest = rest.partition("\n")
        size = int(size_line.split(";")[0].strip() or "0", 16)
        if size == 0:
            break
        out.append(rest[:size])
        rest = rest[size:].lstrip("\n")
    return "".join(out)


def main():
    sys.exit(ecoutil.main())
