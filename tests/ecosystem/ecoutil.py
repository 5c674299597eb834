"""Shared helpers of the ecosystem tests (tests/ecosystem/*_test.py).

The tests run under /usr/bin/python3 from CTest (tests/CMakeLists.txt,
"ecosystem" section), which passes the paths below in the environment:
  IK_SOURCE_DIR  the repository root
  IK_IKD, IK_IK  the built ikd and ik binaries
  IK_VERIFY      the built ik-verify binary, or empty when it is not built
Exit codes follow CTest's SKIP_RETURN_CODE: 0 pass, 1 fail, 77 skipped (only
when a tool cannot be installed; the reason is printed).
"""

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import urllib.request

SOURCE_DIR = os.environ.get(
    "IK_SOURCE_DIR",
    os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..")))
IKD = os.environ.get("IK_IKD", os.path.join(SOURCE_DIR, "build/server/ikd"))
IK = os.environ.get("IK_IK", os.path.join(SOURCE_DIR, "build/client/ik"))
IK_VERIFY = os.environ.get("IK_VERIFY", "")
SKIP = 77


def source(*parts):
    return os.path.join(SOURCE_DIR, *parts)


def run(argv, timeout=60, input_text=None, check=False):
    """Runs argv with a bounded wait; returns the CompletedProcess."""
    done = subprocess.run(argv, input=input_text, capture_output=True,
                          text=True, timeout=timeout)
    if check and done.returncode != 0:
        raise AssertionError(f"{argv} exited {done.returncode}\n"
                             f"stdout:\n{done.stdout}\nstderr:\n{done.stderr}")
    return done


def in_ci():
    """Whether CI=true (or 1, yes): a missing tool is then a failure."""
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


def project_version():
    """project(ikd VERSION ...) of CMakeLists.txt, as
    cmake/print_version.cmake (the one reader of it for scripts) prints it."""
    done = run([os.environ.get("IK_CMAKE", "cmake"), "-P",
                source("cmake", "print_version.cmake")], timeout=30,
               check=True)
    return done.stdout.strip()


def free_port():
    """A port that was free on 127.0.0.1 a moment ago (bind :0, close)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def http_get(address, path, timeout=5):
    """(status, body) of GET http://address/path; (0, '') on failure."""
    try:
        with urllib.request.urlopen(f"http://{address}{path}",
                                    timeout=timeout) as response:
            return response.status, response.read().decode()
    except OSError:
        return 0, ""


_SAMPLE = re.compile(r'^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{(.*)\})?\s+(\S+)')
_LABEL = re.compile(r'([a-zA-Z_][a-zA-Z0-9_]*)="((?:[^"\\]|\\.)*)"')


def parse_metrics(text):
    """Prometheus text format -> [(name, {label: value}, float value)]."""
    samples = []
    for line in text.splitlines():
        if not line or line.startswith("#"):
            continue
        match = _SAMPLE.match(line)
        if not match:
            raise AssertionError(f"unparsable metrics line: {line!r}")
        labels = dict(_LABEL.findall(match.group(3) or ""))
        samples.append((match.group(1), labels, float(match.group(4))))
    return samples


def metric_sum(samples, name, **labels):
    """Sum of the samples of `name` whose labels include `labels`."""
    return sum(v for n, l, v in samples
               if n == name and all(l.get(k) == x for k, x in labels.items()))


class Ikd:
    """A live ikd on ephemeral loopback ports (like tests/process_util.h)."""

    _LINE = re.compile(r"ikd listening grpc=(\S+) metrics=(\S+)")
    _HTTP = re.compile(r" http=(\S+)")

    def __init__(self, extra_args=(), startup_timeout=20, command=None,
                 env=None):
        """`command` runs ikd another way (default [IKD], the built one);
        `env` is its environment (default this process's)."""
        self.stderr_lines = []
        self._lock = threading.Lock()
        self._ready = threading.Event()
        self.grpc_address = ""
        self.metrics_address = ""
        self.http_address = ""  # "" when ikd serves no HTTP
        argv = [*(command or [IKD]), *extra_args]
        if "--listen" not in extra_args:
            argv += ["--listen", "127.0.0.1:0"]
        if "--metrics-listen" not in extra_args:
            argv += ["--metrics-listen", "127.0.0.1:0"]
        if "--http-listen" not in extra_args:
            argv += ["--http-listen", "127.0.0.1:0"]
        self.process = subprocess.Popen(argv, env=env,
                                        stdin=subprocess.DEVNULL,
                                        stdout=subprocess.DEVNULL,
                                        stderr=subprocess.PIPE, text=True)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        if not self._ready.wait(startup_timeout) or not self.grpc_address:
            self.stop(signal.SIGKILL)
            raise AssertionError("ikd did not start:\n" + self.stderr())

    def _read(self):
        for line in self.process.stderr:
            with self._lock:
                self.stderr_lines.append(line)
            match = self._LINE.search(line)
            if match and not self._ready.is_set():
                self.grpc_address = match.group(1)
                self.metrics_address = match.group(2)
                http = self._HTTP.search(line)
                if http and http.group(1) != "off":
                    self.http_address = http.group(1)
                self._ready.set()
        self._ready.set()

    def stderr(self):
        with self._lock:
            return "".join(self.stderr_lines)

    def scrape(self):
        status, body = http_get(self.metrics_address, "/metrics")
        if status != 200:
            raise AssertionError(
                f"GET {self.metrics_address}/metrics: status {status}")
        return parse_metrics(body)

    def stop(self, sig=signal.SIGTERM, timeout=10):
        """Signals ikd and waits (SIGKILL after `timeout`); the exit code."""
        if self.process.poll() is None:
            self.process.send_signal(sig)
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(5)
        self._reader.join(5)
        if self.process.stderr:
            self.process.stderr.close()
        return self.process.returncode

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.stop()


def stop_all(servers):
    """Stops several ikd at once (each takes ~2 s to close /metrics)."""
    for server in servers:
        if server.process.poll() is None:
            server.process.send_signal(signal.SIGTERM)
    for server in servers:
        server.stop()


def ikd_help():
    return run([IKD, "--help"], timeout=20).stdout


def generate_python_stubs(out_dir, protos, proto_root):
    """protoc + grpc_python_plugin (or grpc_tools) into out_dir."""
    sys.path.insert(0, source("client", "python"))
    import ik_client  # noqa: E402  (the example client owns the recipe)
    ik_client.generate_stubs(out_dir, protos=protos, proto_root=proto_root)
    if out_dir not in sys.path:
        sys.path.insert(0, out_dir)


def generate_reflection_stubs(out_dir):
    """Python stubs of gRPC's reflection service (v1alpha, what gRPC 1.51
    serves) into out_dir, importable as ik_test_reflection.reflection_pb2
    and reflection_pb2_grpc. Python's `grpc` package is grpcio's own, so
    stubs generated as grpc/reflection/... could not be imported: the
    committed proto is compiled under that name instead (the package, and so
    the service name on the wire, is unchanged)."""
    src = os.path.join(out_dir, "src", "ik_test_reflection")
    os.makedirs(src)
    shutil.copy(source("tests", "protos", "grpc", "reflection", "v1alpha",
                       "reflection.proto"), src)
    generate_python_stubs(out_dir, ["ik_test_reflection/reflection.proto"],
                          os.path.dirname(src))


def require_module(module, package):
    """Imports `module`, or exits 77 naming the Debian package."""
    try:
        return __import__(module)
    except ImportError:
        print(f"SKIP: python module {module} missing; install the Debian "
              f"package {package} (scripts/setup.sh)")
        sys.exit(SKIP)


def main():
    """unittest.main, but exit 77 when every test was skipped."""
    program = unittest.main(exit=False, verbosity=2)
    result = program.result
    if not result.wasSuccessful():
        sys.exit(1)
    if result.testsRun and len(result.skipped) == result.testsRun:
        for _, reason in result.skipped:
            print("SKIP:", reason)
        sys.exit(SKIP)
    sys.exit(0)


def wait_until(predicate, timeout, interval=0.25):
    """Polls predicate() until truthy or timeout; returns its last value."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value or time.monotonic() >= deadline:
            return value
        time.sleep(interval)


def temp_dir(prefix):
    return tempfile.TemporaryDirectory(prefix=prefix)


def ikd_flags():
    """The --flags `ikd --help` lists."""
    return set(re.findall(r"(--[a-z][a-z0-9-]*)", ikd_help()))


def ik_flags(command):
    """The --flags `ik COMMAND --help` lists."""
    return set(re.findall(r"(--[a-z][a-z0-9-]*)",
                          run([IK, command, "--help"], timeout=20).stdout))


def check_flags(flags, known, what):
    """The flags in `flags` that `known` lacks, each as "WHAT: --flag"."""
    return [f"{what}: {flag}" for flag in sorted(set(flags) - known)]
