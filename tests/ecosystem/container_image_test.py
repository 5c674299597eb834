"""The ikd container image, built and run as a user would (label container).

Builds docker/Dockerfile, runs the image with its gRPC, metrics and HTTP
ports published on 127.0.0.1 only (ephemeral host ports, read back with
`docker port`), and checks: healthy by its own HEALTHCHECK, UID 10001 and a
read-only root filesystem, the same `ik solve` answer as a local ikd, /metrics
and /healthz, only needed runtime libraries, the version label, and a
`docker stop` under bounded load that drains with exit code 0 within the
grace period, every call a correct answer or UNAVAILABLE. See
docker_engine.py for how the engine and base images are found or made.
"""

import re
import threading
import time
import unittest

import docker_engine
import ecoutil
from docker_engine import IMAGE, docker

HEALTHY_TIMEOUT_SECONDS = 60
# docker stop's grace before SIGKILL; ikd's own --grace-period-seconds is 5 s.
STOP_TIMEOUT_SECONDS = 10
# ikd's default --grace-period-seconds, which the image keeps.
GRACE_SECONDS = 5
# ik load's workers during `docker stop`.
LOAD_CONCURRENCY = 4
RUNTIME_UID = "10001"
# Targets of the solve and load checks: reachable, too far, too close.
TARGETS = ("150,160", "400,10", "10,5", "-120,90", "0,288")
LIMB = ("--upper", "104", "--lower", "185")
# Prints "PACKAGE LIBRARY" for every library the binaries load ("NOT_FOUND"
# or "UNOWNED" in place of the package when there is none).
LIBRARY_OWNERS_SCRIPT = r"""
all=$(for b in /usr/local/bin/ikd /usr/local/bin/ik /usr/local/bin/ik-verify
      do ldd "$b"; done)
for lib in $(grep -o '^\s*\S* => not found' <<<"$all" | awk '{print $1}'); do
  echo "NOT_FOUND $lib"
done
for lib in $(grep -o '=> /[^ ]*' <<<"$all" | cut -c4- | sort -u); do
  real=$(readlink -f "$lib")
  for path in "$real" "/usr$real" "${real#/usr}" "$lib" "/usr$lib"; do
    if owner=$(dpkg -S "$path" 2>/dev/null); then
      echo "${owner%%:*} $lib"
      continue 2
    fi
  done
  echo "UNOWNED $lib"
done
"""


def run_container(*extra):
    """Starts IMAGE detached, ports published on 127.0.0.1; its id."""
    return docker("run", "-d", "--read-only",
                  "-p", "127.0.0.1::50051", "-p", "127.0.0.1::9464",
                  "-p", "127.0.0.1::8080", *extra, IMAGE).stdout.strip()


def remove(container):
    docker("rm", "-f", container, check=False, timeout=60)


def ik_solve(server, target):
    return ecoutil.run([ecoutil.IK, "solve", *LIMB, "--target", target,
                        "--json", "--server", server, "--timeout-seconds", "5"],
                       timeout=30)


class ContainerImageTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.engine = docker_engine.Engine().start()
        cls.containers = []
        try:
            cls.build_seconds = docker_engine.build_image()
            cls.container = run_container()
            cls.containers.append(cls.container)
            start = time.monotonic()
            docker_engine.wait_healthy(cls.container,
                                       HEALTHY_TIMEOUT_SECONDS)
            docker_engine.log(f"healthy {time.monotonic() - start:.1f} s "
                              f"after docker run")
            cls.grpc = docker_engine.host_port(cls.container, 50051)
            cls.metrics = docker_engine.host_port(cls.container, 9464)
            cls.http = docker_engine.host_port(cls.container, 8080)
        except BaseException:
            cls.tearDownClass()
            raise

    @classmethod
    def tearDownClass(cls):
        for container in cls.containers:
            remove(container)
        cls.engine.stop()

    def inspect(self, template, container=None):
        return docker("inspect", "--format", template,
                      container or self.container).stdout.strip()

    def test_runs_as_uid_10001_on_a_read_only_root(self):
        self.assertEqual(self.inspect("{{.Config.User}}").split(":")[0],
                         RUNTIME_UID)
        self.assertEqual(self.inspect("{{.HostConfig.ReadonlyRootfs}}"),
                         "true")
        uid = docker("exec", self.container, "id", "-u").stdout.strip()
        self.assertEqual(uid, RUNTIME_UID)
        # ikd itself (PID 1) runs as that user.
        status = docker("exec", self.container, "cat",
                        "/proc/1/status").stdout
        self.assertRegex(status, rf"\nUid:\s+{RUNTIME_UID}\s")
        write = docker("exec", self.container, "touch", "/usr/local/x",
                       check=False)
        self.assertNotEqual(write.returncode, 0)

    def test_solve_matches_a_local_ikd(self):
        with ecoutil.Ikd() as local:
            for target in TARGETS:
                in_image = ik_solve(self.grpc, target)
                here = ik_solve(local.grpc_address, target)
                self.assertEqual(in_image.returncode, 0, in_image.stderr)
                self.assertEqual(in_image.stdout, here.stdout, target)

    def test_metrics_and_healthz_answer(self):
        status, body = ecoutil.http_get(self.metrics, "/metrics")
        self.assertEqual(status, 200)
        samples = ecoutil.parse_metrics(body)
        self.assertIn("ik_rpc_requests_total", {n for n, _, _ in samples})
        self.assertEqual(ecoutil.http_get(self.http, "/healthz"),
                         (200, '{"status":"SERVING"}\n'))

    def test_loads_only_libraries_it_has(self):
        # ldd of every binary inside the image, and the package that owns
        # each library (resolving /lib vs /usr/lib and alternatives), so the
        # runtime stage is shown to hold every library and no package that
        # supplies none.
        out = docker("run", "--rm", "--entrypoint", "bash", IMAGE, "-c",
                     LIBRARY_OWNERS_SCRIPT).stdout
        owners = dict(reversed(line.split(" ", 1)) for line in
                      out.splitlines())
        self.assertTrue(owners)
        self.assertNotIn("NOT_FOUND", owners.values(), out)
        self.assertNotIn("UNOWNED", owners.values(), out)
        used = set(owners.values())
        dockerfile = open(ecoutil.source("docker", "Dockerfile"),
                          encoding="utf-8").read()
        runtime = dockerfile.split("AS runtime", 1)[1]
        install = re.search(r"apt-get install -y --no-install-recommends"
                            r"((?:\s*\\\n\s*[a-z0-9.+-]+)+)", runtime)
        self.assertTrue(install, "runtime stage apt-get install list")
        listed = re.findall(r"[a-z0-9][a-z0-9.+-]+", install.group(1))
        self.assertIn("libgrpc++1.51", listed)
        for package in listed:
            self.assertIn(package, used,
                          f"{package} is installed in the runtime stage but "
                          f"supplies no library the binaries load")
        docker_engine.log("runtime libraries come from: " +
                          " ".join(sorted(used)))

    def test_version_label_is_the_project_version(self):
        version = ecoutil.project_version()
        self.assertEqual(
            self.inspect('{{index .Config.Labels '
                         '"org.opencontainers.image.version"}}', IMAGE),
            version)

    def test_stop_drains_under_load(self):
        container = run_container()
        self.containers.append(container)
        docker_engine.wait_healthy(container, HEALTHY_TIMEOUT_SECONDS)
        grpc = docker_engine.host_port(container, 50051)
        with ecoutil.Ikd() as local:
            expected = {t: ik_solve(local.grpc_address, t).stdout
                        for t in TARGETS}
        load = ecoutil.subprocess.Popen(
            [ecoutil.IK, "load", "--server", grpc, *LIMB, "--rpc", "solve",
             "--concurrency", str(LOAD_CONCURRENCY), "--duration", "8s",
             "--timeout-seconds", "2"],
            stdout=ecoutil.subprocess.PIPE, stderr=ecoutil.subprocess.PIPE,
            text=True)
        # Checked calls beside the load: each one the local ikd's answer,
        # or UNAVAILABLE once the container drains and stops.
        results = []
        stop_checking = threading.Event()

        def check():
            i = 0
            while not stop_checking.is_set():
                target = TARGETS[i % len(TARGETS)]
                done = ik_solve(grpc, target)
                if done.returncode == 0:
                    results.append(("ok", done.stdout == expected[target]))
                else:
                    results.append(("error", done.stderr.strip()))
                i += 1

        checker = threading.Thread(target=check)
        checker.start()
        time.sleep(2)
        start = time.monotonic()
        docker("stop", "-t", str(STOP_TIMEOUT_SECONDS), container,
               timeout=STOP_TIMEOUT_SECONDS + 30)
        stop_seconds = time.monotonic() - start
        stop_checking.set()
        checker.join(30)
        out, err = load.communicate(timeout=30)
        docker_engine.log(f"docker stop took {stop_seconds:.1f} s; load: "
                          f"{out.strip()}")
        self.assertEqual(self.inspect("{{.State.ExitCode}}", container), "0")
        self.assertLess(stop_seconds, STOP_TIMEOUT_SECONDS)
        calls = re.search(r"^calls:\s+(\d+)", out, re.M)
        self.assertTrue(calls and int(calls.group(1)) > 0, out + err)
        errors = re.search(r"^errors:\s+(\d+)(.*)$", out, re.M)
        self.assertTrue(errors, out)
        codes = dict(re.findall(r"([A-Z_]+)=(\d+)", errors.group(2)))
        allowed = {"UNAVAILABLE"}
        if stop_seconds >= GRACE_SECONDS * 0.95:
            # ik load ignores UNAVAILABLE and keeps calling, which holds the
            # drain to the grace deadline; only then may gRPC cancel the
            # calls in flight at that instant (docs/operations.md, "Graceful
            # shutdown"): at most one per load worker.
            allowed.add("CANCELLED")
            self.assertLessEqual(int(codes.get("CANCELLED", 0)),
                                 LOAD_CONCURRENCY, out)
        self.assertLessEqual(set(codes), allowed, out)
        answered = [ok for kind, ok in results if kind == "ok"]
        self.assertTrue(answered, results)
        self.assertTrue(all(answered), "a wrong answer during the drain")
        for kind, message in results:
            if kind == "error":
                self.assertIn("UNAVAILABLE", message)


if __name__ == "__main__":
    docker_engine.main()
