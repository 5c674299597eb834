"""Shared helpers of the install and package tests (tests/install/*_test.py).

They run under /usr/bin/python3 from CTest (tests/CMakeLists.txt, "install
and package tests"), which passes ecoutil's variables and these:
  IK_BINARY_DIR       the build tree that `cmake --install` and cpack read
  IK_PROJECT_VERSION  project(VERSION) as CMake configured the build
  IK_CMAKE, IK_CPACK  the cmake and cpack of that build
With CI=true a missing tool fails the test instead of skipping it.
"""

import contextlib
import glob
import json
import math
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "ecosystem"))
import ecoutil  # noqa: E402

BINARY_DIR = os.environ.get("IK_BINARY_DIR", ecoutil.source("build"))
PROJECT_VERSION = os.environ.get("IK_PROJECT_VERSION", "")
CMAKE = os.environ.get("IK_CMAKE", "cmake")
CPACK = os.environ.get("IK_CPACK", "cpack")
IN_CI = ecoutil.in_ci()


def require_tools(tools):
    """tools: {program: Debian package}. Exits 77 (1 in CI) if any is missing."""
    missing = {tool: package for tool, package in tools.items()
               if shutil.which(tool) is None}
    if not missing:
        return
    names = ", ".join(f"{tool} (Debian package {package})"
                      for tool, package in sorted(missing.items()))
    if IN_CI:
        print(f"FAIL: CI=true and these tools are missing: {names}; "
              "scripts/setup.sh installs them")
        sys.exit(1)
    print(f"SKIP: missing {names}; scripts/setup.sh installs them")
    sys.exit(ecoutil.SKIP)


class Steps:
    """Times named steps and prints each as it ends ("[ 12.3 s] name")."""

    def __init__(self):
        self.start = time.monotonic()
        self.times = []

    @contextlib.contextmanager
    def step(self, name):
        began = time.monotonic()
        print(f"... {name}", flush=True)
        try:
            yield
        finally:
            seconds = time.monotonic() - began
            self.times.append((name, seconds))
            print(f"[{seconds:6.1f} s] {name}", flush=True)

    def summary(self):
        total = time.monotonic() - self.start
        print(f"total {total:.1f} s: " + ", ".join(
            f"{name} {seconds:.1f} s" for name, seconds in self.times))


def version_of(argv):
    """The version `argv --version` prints ("NAME X.Y.Z" -> "X.Y.Z")."""
    done = ecoutil.run([*argv, "--version"], timeout=30, check=True)
    words = done.stdout.split()
    if len(words) != 2:
        raise AssertionError(f"{argv} --version printed {done.stdout!r}, "
                             "expected 'NAME VERSION'")
    return words[1]


def make_debs(out_dir):
    """cpack's Debian packages of the build into out_dir: {name: path}."""
    ecoutil.run([CPACK, "-G", "DEB", "--config",
                 os.path.join(BINARY_DIR, "CPackConfig.cmake"),
                 "-B", out_dir], timeout=600, check=True)
    debs = {}
    for path in glob.glob(os.path.join(out_dir, "*.deb")):
        debs[os.path.basename(path).split("_", 1)[0]] = path
    return debs


def deb_field(deb, field):
    return ecoutil.run(["dpkg-deb", "-f", deb, field], timeout=30,
                       check=True).stdout.strip()


def install_prefix(prefix):
    """`cmake --install` of the build into prefix (what a user runs)."""
    ecoutil.run([CMAKE, "--install", BINARY_DIR, "--prefix", prefix],
                timeout=300, check=True)


def run_or_fail(argv, what, timeout, **kwargs):
    """Runs argv (bounded); on failure raises with `what` and the output."""
    try:
        done = subprocess.run(argv, capture_output=True, text=True,
                              timeout=timeout, **kwargs)
    except subprocess.TimeoutExpired:
        raise AssertionError(f"{what}: no answer within {timeout} s "
                             f"({' '.join(argv)})") from None
    if done.returncode != 0:
        raise AssertionError(
            f"{what} failed (exit {done.returncode}): {' '.join(argv)}\n"
            f"stdout:\n{done.stdout[-4000:]}\nstderr:\n{done.stderr[-4000:]}")
    return done


def expect(condition, message):
    if not condition:
        raise AssertionError(message)


# The tutorial triangle: upper 104, lower 185, target 225 away; its interior
# angles by the law of cosines.
ROOT_INTERIOR_RAD = math.acos((104**2 + 225**2 - 185**2) / (2 * 104 * 225))
ELBOW_INTERIOR_RAD = math.acos((104**2 + 185**2 - 225**2) / (2 * 104 * 185))
ANGLE_TOLERANCE_RAD = 1e-9


def check_ik_answers(run, ik, address):
    """`ik health` answers SERVING and `ik solve` poses the tutorial triangle
    (the law of cosines' angles) through the ikd at `address`. run(argv,
    what) runs a command where ik is (e.g. Chroot.run); ik is its path."""
    health = run([ik, "health", "--server", address], "ik health")
    expect(health.stdout.strip() == "SERVING", f"ik health: {health.stdout}")
    solve = run([ik, "solve", "--server", address, "--upper", "104",
                 "--lower", "185", "--target", "225,0", "--json"], "ik solve")
    answer = json.loads(solve.stdout)
    pose = answer["pose"]
    print(f"ik solve: {answer['outcome']}, shoulder "
          f"{pose['shoulderAngle']} rad, elbow {pose['elbowAngle']} rad")
    expect(answer["outcome"] == "REACHED", f"ik solve: {solve.stdout}")
    expect(abs(pose["shoulderAngle"] + ROOT_INTERIOR_RAD) <
           ANGLE_TOLERANCE_RAD and
           abs(pose["elbowAngle"] - (math.pi - ELBOW_INTERIOR_RAD)) <
           ANGLE_TOLERANCE_RAD, f"ik solve angles: {pose}")
