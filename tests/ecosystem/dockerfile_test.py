#!/usr/bin/python3
"""docker/Dockerfile without a Docker engine: its structure (multi-stage,
non-root, ports, entrypoint, HEALTHCHECK through the gRPC health service),
its entrypoint and healthcheck run as commands against a real ikd, and its
runtime-stage package list is sufficient:

  ldd on the built binaries (ikd, ik and ik-verify) -> the libraries they
  load -> `dpkg -S` -> the Debian
  packages those come from. Each must be in the runtime stage's apt-get
  install list or its dependency closure (Depends/Pre-Depends, first
  alternative, as apt picks), or in debian:bookworm-slim itself: the closure
  of the Essential and Priority: required packages (what debootstrap's
  minbase, and so the slim image, holds). Package data come from dpkg's
  status file, and `apt-cache show` for packages not installed here.
"""

import json
import os
import re
import shlex
import signal
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ecoutil  # noqa: E402

DOCKERFILE = ecoutil.source("docker", "Dockerfile")
DPKG_STATUS = "/var/lib/dpkg/status"
# Libraries of sanitizer builds (scripts/test.sh's ASan phase runs these
# tests too); the image is a Release build without them.
SANITIZER_PACKAGES = {"libasan8", "libubsan1", "libtsan2", "liblsan0"}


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


# --- Debian package data ----------------------------------------------------
def parse_stanzas(text):
    packages = {}
    for stanza in text.split("\n\n"):
        fields, key = {}, None
        for line in stanza.splitlines():
            if line.startswith((" ", "\t")) and key:
                fields[key] += " " + line.strip()
            elif ":" in line:
                key, _, value = line.partition(":")
                fields[key] = value.strip()
        if "Package" in fields:
            if "Status" in fields and not fields["Status"].endswith(
                    " installed"):
                continue
            packages.setdefault(fields["Package"], fields)
    return packages


def relation_groups(field):
    """'a (>= 1) | b, c:any' -> [["a", "b"], ["c"]]."""
    groups = []
    for group in field.split(","):
        names = [re.sub(r"[\s(\[].*", "", a.strip()).split(":")[0]
                 for a in group.split("|")]
        names = [n for n in names if n]
        if names:
            groups.append(names)
    return groups


class PackageDb:
    def __init__(self):
        with open(DPKG_STATUS, encoding="utf-8", errors="replace") as f:
            self.packages = parse_stanzas(f.read())
        self.providers = {}
        for name, fields in self.packages.items():
            for (provided, *_), in (
                    [g] for g in relation_groups(fields.get("Provides", ""))):
                self.providers.setdefault(provided, []).append(name)

    def get(self, name, fetch=True):
        """The package's fields: installed ones from dpkg's status file,
        others from `apt-cache show` (slow: only when `fetch`)."""
        if name not in self.packages and fetch:
            done = subprocess.run(["apt-cache", "show", "--no-all-versions",
                                   name], capture_output=True, text=True,
                                  timeout=60)
            found = parse_stanzas(done.stdout) if done.returncode == 0 else {}
            self.packages[name] = found.get(name)
        return self.packages.get(name)

    def choose(self, group, chosen, fetch):
        """The package apt would install for an a|b|c group: one already
        chosen, else the first real one (installed here first), else a
        provider of a virtual one."""
        for name in group:
            if name in chosen:
                return name
        for name in group:
            if self.get(name, fetch=False):
                return name
        for name in group:
            for provider in self.providers.get(name, []):
                return provider
        if fetch:
            for name in group:
                if self.get(name):
                    return name
        return None

    def closure(self, roots, fetch=True):
        """roots plus everything they Depend/Pre-Depend on; also the
        alternatives ({package: the choice made instead}) not picked."""
        chosen, others, todo = set(), {}, list(roots)
        while todo:
            name = todo.pop()
            if name in chosen:
                continue
            chosen.add(name)
            fields = self.get(name, fetch) or {}
            for key in ("Pre-Depends", "Depends"):
                for group in relation_groups(fields.get(key, "")):
                    pick = self.choose(group, chosen, fetch)
                    if pick is None:
                        continue
                    everything = set(group)
                    for alternative in group:
                        everything |= set(self.providers.get(alternative, []))
                    for alternative in everything - {pick}:
                        others.setdefault(alternative, pick)
                    todo.append(pick)
        return chosen, others

    def base_image(self):
        roots = [n for n, f in self.packages.items() if f and (
            f.get("Essential") == "yes" or f.get("Priority") == "required")]
        # Every Essential or required package is installed on any Debian
        # system, so dpkg's status file alone answers this.
        return self.closure(roots, fetch=False)[0]


def loaded_libraries(elf):
    """Resolved paths of the shared libraries `elf` loads (ldd)."""
    done = ecoutil.run(["ldd", elf], timeout=30, check=True)
    paths = []
    for line in done.stdout.splitlines():
        if "not found" in line:
            raise AssertionError(f"{elf}: {line.strip()}")
        match = re.search(r"=>\s+(/\S+)", line) or re.match(r"\s*(/\S+)", line)
        if match:
            paths.append(match.group(1))
    return paths


def owning_packages(paths):
    """{path: Debian package} for each path dpkg knows (one `dpkg -S` run;
    a merged-/usr path is tried as /usr/lib... and as its real path too)."""
    candidates = {}
    for path in paths:
        real = os.path.realpath(path)
        for candidate in (path, real, "/usr" + path, "/usr" + real):
            candidates.setdefault(candidate, path)
    done = subprocess.run(["dpkg", "-S", *candidates], capture_output=True,
                          text=True, timeout=120)
    owners = {}
    for line in done.stdout.splitlines():
        package, _, candidate = line.rpartition(": ")
        if candidate in candidates and "diversion" not in package:
            owners.setdefault(candidates[candidate],
                              package.split(",")[0].split(":")[0].strip())
    return owners


def binaries_to_check():
    """[(what, ELF path)]: the image's binaries as built here."""
    elves = [("ikd", ecoutil.IKD), ("ik", ecoutil.IK)]
    if ecoutil.IK_VERIFY and os.path.exists(ecoutil.IK_VERIFY):
        elves.append(("ik-verify", ecoutil.IK_VERIFY))
    else:
        print("NOTE: ik-verify is not built in this tree; checking ikd and "
              "ik only")
    return elves


def package_files(package):
    """Basenames of the files an installed package ships (dpkg -L)."""
    done = subprocess.run(["dpkg", "-L", package], capture_output=True,
                          text=True, timeout=30)
    return {os.path.basename(line) for line in done.stdout.splitlines()}


def missing_packages(db, needed, runtime_list, base):
    """{package: why} of the needed libraries ({(package, library): why})
    that neither the runtime list's closure nor the base image provides.
    A library also counts as provided when the closure took another
    alternative of its package (liblapack3 | liblapack.so.3 ...) and that
    package ships a file of the same name (checked with dpkg -L)."""
    closure, alternatives = db.closure(runtime_list)
    have = closure | base
    missing = {}
    for (package, library), why in needed.items():
        if package in have or package in SANITIZER_PACKAGES:
            continue
        instead = alternatives.get(package)
        if instead in have and library in package_files(instead):
            print(f"NOTE: {library} (for {why}) comes from {instead} in the "
                  f"image, an alternative of {package}")
            continue
        missing.setdefault(package, why)
    return missing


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
        self.assertIn("scripts/setup.sh", runs)
        self.assertRegex(runs, r"--target ikd ik ik-verify")
        self.assertIn("-DCMAKE_BUILD_TYPE=Release", runs)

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
                       "/build/verify/ik-verify"):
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


class RuntimePackagesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        for tool in ("/usr/bin/ldd", "/usr/bin/dpkg", "/usr/bin/apt-cache"):
            if not os.access(tool, os.X_OK):
                raise unittest.SkipTest(f"{tool} missing: not a Debian host")
        cls.runtime_list = apt_install_list(parse_dockerfile(DOCKERFILE)[-1])
        cls.db = PackageDb()
        cls.base = cls.db.base_image()
        cls.needed = {}  # (package, library name) -> what loads it
        cls.unowned = []
        loaded = []  # (what, library path)
        for what, elf in binaries_to_check():
            loaded += [(what, library) for library in loaded_libraries(elf)]
        owners = owning_packages({library for _, library in loaded})
        for what, library in loaded:
            if library not in owners:
                cls.unowned.append(f"{what}: {library}")
            else:
                name = os.path.basename(library)
                cls.needed.setdefault((owners[library], name),
                                      f"{what}: {name}")
        cls.needed_packages = {package for package, _ in cls.needed}
        print("packages the binaries' libraries come from:",
              " ".join(sorted(cls.needed_packages)))

    def test_base_image_model_is_sane(self):
        for package in ("libc6", "libgcc-s1", "dpkg", "bash", "zlib1g"):
            self.assertIn(package, self.base)
        for package in ("libgrpc29", "libprotobuf32", "libceres3",
                        "libprometheus-cpp-core1.0", "python3"):
            self.assertNotIn(package, self.base)

    def test_every_library_comes_from_a_package(self):
        self.assertEqual(self.unowned, [])
        self.assertIn("libgrpc++1.51", self.needed_packages)
        self.assertIn("libprotobuf32", self.needed_packages)

    def test_runtime_list_is_sufficient(self):
        missing = missing_packages(self.db, self.needed, self.runtime_list,
                                   self.base)
        self.assertEqual(missing, {}, "add these to the runtime stage's "
                         "apt-get install list: " + ", ".join(
                             f"{p} ({why})" for p, why in missing.items()))

    def test_every_listed_package_is_used_and_exists(self):
        for package in self.runtime_list:
            self.assertIsNotNone(self.db.get(package),
                                 f"{package} is not a bookworm package")
            self.assertIn(package, self.needed_packages,
                          f"{package} supplies no library the binaries load")

    def test_the_check_can_fail(self):
        for dropped in ("libgrpc++1.51", "libgoogle-glog0v6",
                        "libatlas3-base"):
            if dropped not in self.runtime_list:
                continue
            smaller = [p for p in self.runtime_list if p != dropped]
            missing = missing_packages(self.db, self.needed, smaller,
                                       self.base)
            self.assertIn(dropped, missing)


if __name__ == "__main__":
    ecoutil.main()
