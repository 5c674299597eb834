"""The README's quick start and install section on a plain Debian bookworm,
as a new user would run them.

A fresh system made by mmdebstrap with only what a new C++ machine has
(NEW_MACHINE_PACKAGES); a clone of this checkout's HEAD in it; then, in it,
the README's first command, `scripts/run.sh`, which installs the build
packages, builds and runs ikd. The test waits until `ik health` answers
SERVING, checks the tour's `ik solve`, `GET /` of the playground (and of the
rig playground with its three.js) and a clean
exit on SIGINT (Ctrl-C); then the install section's `cpack`, `apt-get
install` of the package it made, and `cmake --install`. Each command is
checked to appear in the README exactly as run, so the README cannot drift
from what is tested. (`docker build` needs an engine, which a chroot has
not: ecosystem.container_image builds the same Dockerfile.)

The host's compiler cache is bind-mounted into the system, so a build after
the normal test phase (same preset flags, see CMakePresets.json `run`)
compiles nothing. Runs as root in its own mount namespace; every step is
bounded and timed; the system is deleted at the end.
"""

import os
import re
import signal
import subprocess
import sys

import fresh_system
import installutil
from installutil import ecoutil, expect

WORK_PREFIX = "ikd-quick-start-test-"
# A new machine of this kind for C++ (the packages a plain bookworm lacks).
NEW_MACHINE_PACKAGES = ["g++", "cmake", "make", "git", "ca-certificates",
                        "python3", "curl", "procps"]
CLONE = "/src/ikd"
CCACHE_INSIDE = "/var/cache/ikd-ccache"
# apt-get of the build group, then the build: minutes when the compiler
# cache is cold, about one when it is warm.
RUN_SH_SECONDS = 1800
INSTALL_SECONDS = 600
STOP_SECONDS = 30
# The tour's commands assume ikd's default addresses; the test's ikd has
# ephemeral ports.
DEFAULT_GRPC = "127.0.0.1:50051"
DEFAULT_METRICS = "127.0.0.1:9464"
# Numbers in the tour's printed output (split keeps them at odd indexes).
NUMBER = re.compile(r"(-?\d+(?:\.\d+)?(?:e[-+]?\d+)?)")
NUMBER_RELATIVE_TOLERANCE = 1e-12
# The longest tour command is a 10 s `ik load`.
TOUR_SECONDS = 120
BINARIES = ["build/server/ikd", "build/client/ik",
            "build/verify_suite/ik-verify"]


def readme():
    with open(ecoutil.source("README.md"), encoding="utf-8") as f:
        return f.read()


def expect_in_readme(command):
    expect(command in readme(), f"the README no longer shows {command!r}: "
           "update this test with it")


def host_ccache_dir():
    """The host's ccache directory (created if missing), or None."""
    done = subprocess.run(["ccache", "--get-config", "cache_dir"],
                          capture_output=True, text=True, timeout=30)
    if done.returncode != 0 or not done.stdout.strip():
        return None
    path = done.stdout.strip()
    os.makedirs(path, exist_ok=True)
    return path


def clone_checkout(chroot):
    """git clone of HEAD into the system (what a user's clone would hold)."""
    dirty = subprocess.run(["git", "-C", ecoutil.SOURCE_DIR, "status",
                            "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True, timeout=60)
    if dirty.stdout.strip():
        print("NOTE: the checkout has uncommitted changes; the clone (and so "
              "this test) has HEAD only")
    installutil.run_or_fail(
        ["git", "clone", "--quiet", "--no-hardlinks", ecoutil.SOURCE_DIR,
         chroot.path(CLONE)], "git clone", fresh_system.COMMAND_SECONDS * 5)


def start_run_sh(chroot, env):
    """scripts/run.sh in the clone, as a user runs it (its output, and the
    build's, go to the test's log through ikd's stderr reader)."""
    expect_in_readme("scripts/run.sh ")
    command = chroot.command(
        ["/bin/sh", "-c", f'cd {CLONE} && exec scripts/run.sh "$@" 1>&2',
         "run.sh"])
    return ecoutil.Ikd([], startup_timeout=RUN_SH_SECONDS, command=command,
                       env=chroot.environment(env))


def tour_commands(text):
    """The README tour's console commands with the output printed under
    each: [(command, [output line, ...])], in order."""
    tour = text[text.index("## A five-minute tour"):]
    tour = tour[:tour.index("\n## ", 1)]
    commands = []
    for block in re.findall(r"```console\n(.*?)```", tour, re.S):
        for line in block.splitlines():
            if line.startswith("$ "):
                commands.append((line[2:], []))
            elif commands:
                commands[-1][1].append(line)
    return commands


def same_text(printed, shown):
    """Whether the lines are equal, numbers to NUMBER_RELATIVE_TOLERANCE (the
    last digits of a double may differ between builds' optimisations)."""
    if len(printed) != len(shown):
        return False
    for printed_line, shown_line in zip(printed, shown):
        printed_parts = NUMBER.split(printed_line)
        shown_parts = NUMBER.split(shown_line)
        if len(printed_parts) != len(shown_parts):
            return False
        for index, (a, b) in enumerate(zip(printed_parts, shown_parts)):
            if index % 2 == 0:
                if a != b:
                    return False
            elif abs(float(a) - float(b)) > NUMBER_RELATIVE_TOLERANCE * max(
                    1.0, abs(float(b))):
                return False
    return True


def aimed_at(command, ikd):
    """The tour's command aimed at this ikd: the default addresses replaced
    by its ports, and --server added to each `ik` call that has none."""
    command = command.replace(DEFAULT_GRPC, ikd.grpc_address).replace(
        DEFAULT_METRICS, ikd.metrics_address)
    if "--server" not in command:
        command = re.sub(r"(build/client/ik \w+)",
                         rf"\1 --server {ikd.grpc_address}", command)
    return command


def check_the_tour(chroot, ikd, env):
    """ik health and the tour's solve as the package test checks them, GET /
    of the playground, then every command of the README's tour: each exits
    0 and prints what the README shows under it (where it shows anything)."""
    printed = ikd.stderr()
    for binary in BINARIES:
        expect(binary in printed, f"run.sh did not print where {binary} is")
    installutil.check_ik_answers(
        lambda argv, what: chroot.run(argv, what, env=env),
        f"{CLONE}/build/client/ik", ikd.grpc_address)
    status, body = ecoutil.http_get(ikd.http_address, "/")
    expect(status == 200 and "<title>ikd playground" in body,
           f"GET / of the playground: {status} {body[:200]!r}")
    # The rig playground and the three.js it draws with, embedded from the
    # fresh system's libjs-three by the build.
    status, body = ecoutil.http_get(ikd.http_address, "/rig.html")
    expect(status == 200 and "<title>ikd rig playground" in body,
           f"GET /rig.html: {status} {body[:200]!r}")
    status, body = ecoutil.http_get(ikd.http_address, "/three/three.min.js")
    expect(status == 200 and "REVISION" in body,
           f"GET /three/three.min.js: {status} {body[:200]!r}")
    commands = tour_commands(readme())
    expect(len(commands) >= 5, f"the README's tour has {len(commands)} "
           "commands; the test reads ```console blocks of '## A five-minute "
           "tour'")
    for command, shown in commands:
        argv = aimed_at(command, ikd)
        done = chroot.run(["/bin/sh", "-c", f"cd {CLONE} && {argv}"],
                          f"the tour's {command!r}", TOUR_SECONDS, env=env)
        print(f"$ {argv}\n{done.stdout.rstrip()}")
        if shown:
            expect(same_text(done.stdout.rstrip("\n").splitlines(), shown),
                   f"the README shows under {command!r}:\n"
                   + "\n".join(shown) + f"\nbut it printed:\n{done.stdout}")
        else:
            expect(done.stdout.strip(), f"{command!r} printed nothing")


def stop_with_ctrl_c(ikd):
    """SIGINT, as Ctrl-C sends it (run.sh execs ikd, so ikd gets it)."""
    code = ikd.stop(sig=signal.SIGINT, timeout=STOP_SECONDS)
    expect(code == 0, f"ikd exited {code} on SIGINT:\n{ikd.stderr()[-2000:]}")


def run_install_section(chroot, env):
    """The README's cpack, apt-get install and cmake --install, as printed
    (apt-get with -y: there is no one to answer its question)."""
    version = installutil.PROJECT_VERSION
    deb = f"./build/packages/ikd_{version}_amd64.deb"
    commands = ["cpack --config build/CPackConfig.cmake -B build/packages",
                f"apt-get install {deb}",
                "cmake --install build --prefix /opt/ikd"]
    for command in commands:
        expect_in_readme(command)
        argv = command.replace("apt-get install", "apt-get install -y")
        chroot.run(["/bin/sh", "-c", f"cd {CLONE} && {argv}"], command,
                   INSTALL_SECONDS, env=env)
    installed = chroot.run(["ikd", "--version"], "the installed ikd --version")
    expect(installed.stdout.split() == ["ikd", version],
           f"ikd --version after apt-get install: {installed.stdout}")
    config = "/opt/ikd/lib/cmake/ikd/ikdConfig.cmake"
    expect(chroot.exists(config) and
           chroot.exists("/opt/ikd/include/ik/two_bone_solver.h"),
           f"cmake --install left no {config} or solver header")


def main():
    refused = fresh_system.enter(
        "the quick start test", {"mmdebstrap": "mmdebstrap", "git": "git",
                                 "unshare": "util-linux", "ccache": "ccache"})
    if refused is not None:
        return refused
    steps = installutil.Steps()
    work = fresh_system.make_work_dir(WORK_PREFIX)
    chroot = fresh_system.Chroot(os.path.join(work, "root"))
    ikd = None
    try:
        with steps.step("mmdebstrap: a plain bookworm with "
                        + ",".join(NEW_MACHINE_PACKAGES)):
            chroot.bootstrap("required", include=NEW_MACHINE_PACKAGES)
        chroot.mount_system_dirs()
        env = dict(os.environ)
        cache = host_ccache_dir()
        if cache:
            chroot.bind(cache, CCACHE_INSIDE)
            env["CCACHE_DIR"] = CCACHE_INSIDE
        with steps.step("git clone of the checkout"):
            clone_checkout(chroot)
        with steps.step("scripts/run.sh until ikd listens"):
            ikd = start_run_sh(chroot, env)
        with steps.step("ik health, the tour's ik solve, the playground"):
            check_the_tour(chroot, ikd, env)
        with steps.step("Ctrl-C (SIGINT)"):
            stop_with_ctrl_c(ikd)
            ikd = None
        with steps.step("the install section: cpack, apt-get install, "
                        "cmake --install"):
            run_install_section(chroot, env)
        print("PASS")
        return 0
    except (AssertionError, subprocess.TimeoutExpired) as error:
        print(f"FAIL: {error}")
        if ikd is not None:
            print(ikd.stderr()[-6000:])
        return 1
    finally:
        if ikd is not None:
            ikd.stop(timeout=5)
        fresh_system.remove_work_dir(work, chroot)
        steps.summary()


if __name__ == "__main__":
    sys.exit(main())
