#!/usr/bin/python3
"""docker/Dockerfile without a Docker engine, in seconds: its structure
(multi-stage, build packages only in the build stage, non-root, ports,
entrypoint, HEALTHCHECK through the gRPC health service, the version label)
and its entrypoint and healthcheck run as commands against a real ikd.

Whether the runtime stage's packages are the libraries the binaries load is
checked in the built image itself (container_image_test.py, label
container): the image's binaries are built in its own build stage, so only
the image can say what they load.
"""

import json
import os
import re
import shlex
import signal
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ecoutil  # noqa: E402

DOCKERFILE = ecoutil.source("docker", "Dockerfile")


# --- Dockerfile ---------------------------------------------------------------
def parse_dockerfile(path):
    """[{"from": ..., "name": ..., "instructions": [(KEYWORD, text)]}]."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    logical, current = [], ""
    for line in lines:
        stripped = line.strip()
        if not current and (not stripped or stripped.startswith("#")):
            continue
        if current and stripped.startswith("#"):
            continue  # a comment inside a continued instruction
        if stripped.endswith("\\"):
            current += stripped[:-1] + " "
            continue
        logical.append(current + stripped)
        current = ""
    stages = []
    for instruction in logical:
        keyword, _, text = instruction.partition(" ")
        keyword = keyword.upper()
        text = text.strip()
        if keyword == "FROM":
            parts = text.split()
            name = parts[2] if len(parts) == 3 and parts[1].upper() == "AS" \
                else ""
            stages.append({"from": parts[0], "name": name, "instructions": []})
        else:
            stages[-1]["instructions"].append((keyword, text))
    return stages


def instructions(stage, keyword):
    return [t for k, t in stage["instructions"] if k == keyword]


def apt_install_list(stage):
    """Packages the stage's RUN ... apt-get install ... names."""
    packages = []
    for run in instructions(stage, "RUN"):
        for command in re.split(r"&&|;|\|\|", run):
            words = shlex.split(command)
            if "apt-get" in words and "install" in words:
                rest = words[words.index("install") + 1:]
                packages += [w for w in rest if not w.startswith("-")]
    return packages


def exec_form(text):
    return json.loads(text)


class DockerfileStructureTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stages = parse_dockerfile(DOCKERFILE)
        cls.build, cls.runtime = cls.stages[0], cls.stages[-1]

    def test_multi_stage_on_bookworm(self):
        self.assertEqual(len(self.stages), 2)
        self.assertEqual((self.build["from"], self.build["name"]),
                         ("debian:bookworm", "build"))
        self.assertEqual(self.runtime["from"], "debian:bookworm-slim")
        runs = " ".join(instructions(self.build, "RUN"))
        # Build packages only: no test tools, fuzzer or browser.
        self.assertRegex(runs, r"scripts/setup\.sh build(\s|&&|$)")
        self.assertRegex(runs, r"--target ikd ik ik-verify")
        self.assertIn("-DCMAKE_BUILD_TYPE=Release", runs)

    def test_version_label_is_the_project_version(self):
        version = ecoutil.project_version()
        args = dict(a.split("=", 1) for a in instructions(self.runtime, "ARG"))
        self.assertEqual(args.get("IKD_VERSION"), version,
                         "ARG IKD_VERSION must default to project(VERSION)")
        labels = " ".join(instructions(self.runtime, "LABEL"))
        self.assertIn('org.opencontainers.image.version="${IKD_VERSION}"',
                      labels)

    def test_context_keeps_build_trees_out(self):
        with open(ecoutil.source(".dockerignore"), encoding="utf-8") as f:
            rules = [l.strip() for l in f if l.strip() and
                     not l.startswith("#")]
        self.assertEqual(rules[0], "*", "an allow-list context")
        for needed in ("CMakeLists.txt", "scripts/setup.sh",
                       "scripts/packages.txt"):
            self.assertIn("!" + needed, rules)
        # Every folder the top-level CMakeLists.txt adds unconditionally.
        with open(ecoutil.source("CMakeLists.txt"), encoding="utf-8") as f:
            top = f.read()
        always = re.sub(r"if\(IK_BUILD_(TESTS|BENCHMARKS)\).*?endif\(\)", "",
                        top, flags=re.S)
        for folder in re.findall(r"^add_subdirectory\((\w+)\)", always,
                                 re.M):
            self.assertIn(f"!{folder}/", rules, "the image build needs it")
        self.assertIn("**/build*/", rules)
        self.assertIn("**/node_modules/", rules)

    def test_runtime_stage_has_no_build_tools(self):
        packages = apt_install_list(self.runtime)
        self.assertTrue(packages)
        for package in packages:
            self.assertFalse(package.endswith("-dev"), package)
            self.assertNotIn(package, {"g++", "cmake", "make", "gcc"})
        runs = " ".join(instructions(self.runtime, "RUN"))
        self.assertIn("--no-install-recommends", runs)
        self.assertIn("rm -rf /var/lib/apt/lists/*", runs)

    def test_copies_the_three_binaries(self):
        copies = " ".join(instructions(self.runtime, "COPY"))
        self.assertIn("--from=build", copies)
        for binary in ("/build/server/ikd", "/build/client/ik",
                       "/build/verify_suite/ik-verify"):
            self.assertIn(binary, copies)
        # The build tree layout the paths assume.
        self.assertTrue(ecoutil.IKD.endswith("/server/ikd"), ecoutil.IKD)
        self.assertTrue(ecoutil.IK.endswith("/client/ik"), ecoutil.IK)

    def test_non_root_user(self):
        (user,) = instructions(self.runtime, "USER")
        uid = user.split(":")[0]
        self.assertNotIn(uid, {"root", "0"})
        runs = " ".join(instructions(self.runtime, "RUN"))
        self.assertRegex(runs, rf"useradd [^&]*--uid {uid}\b")

    def test_ports_entrypoint_and_healthcheck(self):
        entrypoint = exec_form(instructions(self.runtime, "ENTRYPOINT")[0])
        self.assertEqual(entrypoint[0], "ikd")
        args = dict(zip(entrypoint[1::2], entrypoint[2::2]))
        self.assertEqual(args["--listen"], "0.0.0.0:50051")
        self.assertEqual(args["--metrics-listen"], "0.0.0.0:9464")
        self.assertEqual(args["--http-listen"], "0.0.0.0:8080")
        exposed = set(" ".join(instructions(self.runtime, "EXPOSE")).split())
        self.assertEqual(exposed, {"50051", "9464", "8080"})
        (health,) = instructions(self.runtime, "HEALTHCHECK")
        options, _, command = health.partition("CMD")
        self.assertRegex(options, r"--interval=\d+s")
        self.assertRegex(options, r"--timeout=\d+s")
        command = exec_form(command.strip())
        self.assertEqual(command[:2], ["ik", "health"])
        self.assertIn("127.0.0.1:50051", command)
        self.assertEqual(
            ecoutil.check_flags([a for a in entrypoint if a.startswith("--")],
                                ecoutil.ikd_flags(), "Dockerfile ENTRYPOINT"),
            [])
        self.assertEqual(
            ecoutil.check_flags([a for a in command if a.startswith("--")],
                                ecoutil.ik_flags("health"), "HEALTHCHECK"), [])

    def test_entrypoint_and_healthcheck_work(self):
        # The image's commands, run here: ENTRYPOINT on loopback ephemeral
        # ports (this host binds only 127.0.0.1), then the HEALTHCHECK CMD.
        entrypoint = exec_form(instructions(self.runtime, "ENTRYPOINT")[0])
        args = [a.replace("0.0.0.0:50051", "127.0.0.1:0")
                 .replace("0.0.0.0:9464", "127.0.0.1:0")
                 .replace("0.0.0.0:8080", "127.0.0.1:0")
                for a in entrypoint[1:]]
        (health,) = instructions(self.runtime, "HEALTHCHECK")
        command = exec_form(health.partition("CMD")[2].strip())
        with ecoutil.Ikd(args) as ikd:
            argv = [ecoutil.IK if c == "ik" else
                    c.replace("127.0.0.1:50051", ikd.grpc_address)
                    for c in command]
            done = ecoutil.run(argv, timeout=30)
            self.assertEqual((done.returncode, done.stdout.strip()),
                             (0, "SERVING"), done.stderr)
            status, body = ecoutil.http_get(ikd.metrics_address, "/metrics")
            self.assertEqual(status, 200)
            self.assertIn("ik_rpc_requests_total", body)
            # The HTTP gateway of --http-listen answers too.
            self.assertTrue(ikd.http_address, ikd.stderr())
            self.assertEqual(ecoutil.http_get(ikd.http_address, "/healthz"),
                             (200, '{"status":"SERVING"}\n'))
            # Draining (docker stop sends SIGTERM): the health check fails.
            ikd.process.send_signal(signal.SIGTERM)
            self.assertEqual(ikd.process.wait(20), 0)
        done = ecoutil.run(argv, timeout=30)
        self.assertNotEqual(done.returncode, 0)


if __name__ == "__main__":
    ecoutil.main()
