"""The ikd Debian package, installed and run as a user would: cpack builds
ikd_<version>_amd64.deb from the build tree; a fresh Debian bookworm made by
mmdebstrap installs it with apt (which resolves its Depends from the Debian
mirror: nothing of the build machine leaks in); ikd runs there as the unit's
user with the unit's flags (read from the installed ikd.service and
/etc/default/ikd, with the ports changed to free ones); `ik health` and
`ik solve` answer; dpkg removes and purges it cleanly.

Runs as root in its own mount namespace (unshare), so the chroot's bind
mounts vanish with the test even if it is killed; the chroot is deleted at
the end. Every step is bounded and timed.
"""

import configparser
import glob
import json
import math
import os
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile

import installutil
from installutil import ecoutil

NAMESPACE_MARK = "IK_PACKAGE_TEST_IN_NAMESPACE"
WORK_PARENT = "/var/tmp"
WORK_PREFIX = "ikd-package-test-"
OWNER_FILE = "owner.pid"
SUITE = "bookworm"
BOOTSTRAP_SECONDS = 600
APT_SECONDS = 600
COMMAND_SECONDS = 60
# The tutorial triangle: upper 104, lower 185, target 225 away; its interior
# angles by the law of cosines.
ROOT_INTERIOR_RAD = math.acos((104**2 + 225**2 - 185**2) / (2 * 104 * 225))
ELBOW_INTERIOR_RAD = math.acos((104**2 + 185**2 - 225**2) / (2 * 104 * 185))
ANGLE_TOLERANCE_RAD = 1e-9
# What the unit must say (the package's contract).
UNIT_SETTINGS = {"ProtectSystem": "strict", "NoNewPrivileges": "yes",
                 "Restart": "on-failure", "LimitNOFILE": "65536"}
PACKAGE_FILES = ["/usr/bin/ikd", "/usr/bin/ik", "/usr/bin/ik-verify",
                 "/lib/systemd/system/ikd.service", "/etc/default/ikd"]


class Chroot:
    """A directory with /proc, /sys and /dev mounted; commands via chroot."""

    def __init__(self, root):
        self.root = root
        self.mounts = []

    def path(self, absolute):
        return os.path.join(self.root, absolute.lstrip("/"))

    def mount_system_dirs(self):
        for where, argv in (("/proc", ["-t", "proc", "proc"]),
                            ("/sys", ["-t", "sysfs", "sysfs"]),
                            ("/dev", ["--bind", "/dev"])):
            target = self.path(where)
            os.makedirs(target, exist_ok=True)
            installutil.run_or_fail(["mount", *argv, target],
                                    f"mounting {where}", COMMAND_SECONDS)
            self.mounts.append(target)

    def unmount_all(self):
        failed = []
        for target in reversed(self.mounts):
            if subprocess.run(["umount", target]).returncode != 0 and \
                    subprocess.run(["umount", "--lazy", target]).returncode:
                failed.append(target)
        self.mounts = []
        return failed

    def mounted_below(self):
        with open("/proc/self/mountinfo", encoding="utf-8") as f:
            return [line.split()[4] for line in f
                    if line.split()[4].startswith(self.root + "/")]

    def run(self, argv, what, timeout=COMMAND_SECONDS, env=None):
        return installutil.run_or_fail(
            ["chroot", self.root, *argv], what, timeout,
            env=dict(os.environ if env is None else env, LC_ALL="C.UTF-8",
                     DEBIAN_FRONTEND="noninteractive"))

    def exists(self, absolute):
        return os.path.lexists(self.path(absolute))


def reexec_in_mount_namespace():
    """Re-runs this script in a private mount namespace (same PID)."""
    if os.environ.get(NAMESPACE_MARK) == "1":
        return
    os.environ[NAMESPACE_MARK] = "1"
    os.execvp("unshare", ["unshare", "--mount", "--propagation", "private",
                          "--", sys.executable, *sys.argv])


def make_work_dir():
    """A new work directory that names its owner (OWNER_FILE: our PID)."""
    work = tempfile.mkdtemp(prefix=WORK_PREFIX, dir=WORK_PARENT)
    with open(os.path.join(work, OWNER_FILE), "w", encoding="utf-8") as f:
        f.write(str(os.getpid()))
    return work


def remove_stale_work_dirs():
    """Deletes what killed earlier runs left: work directories whose owner
    is gone (another run's stays), never through a mount."""
    for stale in glob.glob(os.path.join(WORK_PARENT, WORK_PREFIX + "*")):
        try:
            with open(os.path.join(stale, OWNER_FILE), encoding="utf-8") as f:
                os.kill(int(f.read()), 0)
            continue  # its owner still runs
        except (OSError, ValueError):
            pass
        if not Chroot(stale).mounted_below():
            print(f"removing a stale work directory {stale}")
            subprocess.run(["rm", "-rf", "--one-file-system", stale])


def parse_unit(text):
    """The [Service] section of a systemd unit as {key: value}."""
    parser = configparser.ConfigParser(interpolation=None, strict=False,
                                       empty_lines_in_values=False)
    parser.optionxform = str
    parser.read_string(text)
    return dict(parser["Service"])


def parse_environment_file(text):
    """KEY=VALUE lines (systemd EnvironmentFile= quoting) as a dict."""
    values = {}
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith(("#", ";")):
            continue
        words = shlex.split(line, posix=True)
        key, _, value = words[0].partition("=")
        values[key] = value
    return values


def expand_exec_start(exec_start, environment):
    """ExecStart= with $VAR (split on whitespace) and ${VAR} (one word)."""
    argv = []
    for word in shlex.split(exec_start.lstrip("-@:+!")):
        whole = re.fullmatch(r"\$(\w+)", word)
        if whole:
            argv += environment.get(whole.group(1), "").split()
            continue
        argv.append(re.sub(r"\$\{(\w+)\}",
                           lambda m: environment.get(m.group(1), ""), word))
    return argv


def free_loopback_ports(text):
    """/etc/default/ikd with each 127.0.0.1:PORT given a free port."""
    count = 0

    def replace(match):
        nonlocal count
        count += 1
        return f"127.0.0.1:{ecoutil.free_port()}"

    edited = re.sub(r"127\.0\.0\.1:\d+", replace, text)
    return edited, count


def check_deb(deb):
    version = installutil.PROJECT_VERSION
    fields = {field: installutil.deb_field(deb, field)
              for field in ("Package", "Version", "Architecture", "Depends")}
    print(f"{os.path.basename(deb)}: {os.path.getsize(deb) / 1e6:.1f} MB")
    print(f"Depends: {fields['Depends']}")
    expect(fields["Package"] == "ikd" and fields["Version"] == version and
           fields["Architecture"] == "amd64", f"control fields {fields}")
    # dpkg-shlibdeps' libraries (Ceres is linked statically) and adduser.
    for needed in ("libc6", "libgrpc++", "libprotobuf", "libprometheus-cpp",
                   "adduser"):
        expect(needed in fields["Depends"], f"Depends lacks {needed}")
    contents = installutil.run_or_fail(["dpkg-deb", "--contents", deb],
                                       "dpkg-deb --contents", COMMAND_SECONDS)
    listed = {line.split()[-1].lstrip(".") for line in
              contents.stdout.splitlines()}
    for path in PACKAGE_FILES:
        expect(path in listed, f"the package lacks {path}")
    expect(not any("/include/" in p for p in listed),
           "headers belong to ikd-dev, not ikd")
    conffiles = installutil.run_or_fail(
        ["dpkg-deb", "--info", deb, "conffiles"], "dpkg-deb --info",
        COMMAND_SECONDS).stdout.split()
    expect(conffiles == ["/etc/default/ikd"], f"conffiles {conffiles}")
    with tempfile.TemporaryDirectory(prefix="ikd-deb-") as extracted:
        installutil.run_or_fail(["dpkg-deb", "-x", deb, extracted],
                                "dpkg-deb -x", COMMAND_SECONDS)
        for program in ("ikd", "ik", "ik-verify"):
            sections = installutil.run_or_fail(
                ["readelf", "--section-headers", "--wide",
                 os.path.join(extracted, "usr", "bin", program)],
                "readelf", COMMAND_SECONDS).stdout
            expect(".debug_info" not in sections and ".symtab" not in sections,
                   f"{program} in the package is not stripped")


def systemd_analyze_verify(chroot, work):
    """systemd-analyze verify of the installed unit, on this machine.

    In the chroot it cannot run (no systemd there; --root wants the whole
    systemd tree), so the host's checks the installed unit with one change:
    ExecStart's program is the chroot's /usr/bin/ikd (verify checks that it
    exists and is executable).
    """
    if shutil.which("systemd-analyze") is None:
        print("systemd-analyze verify: skipped (no systemd-analyze on this "
              "machine; Debian package systemd)")
        return
    with open(chroot.path("/lib/systemd/system/ikd.service"),
              encoding="utf-8") as f:
        text = f.read()
    checked = os.path.join(work, "unit", "ikd.service")
    os.makedirs(os.path.dirname(checked))
    with open(checked, "w", encoding="utf-8") as f:
        f.write(text.replace("ExecStart=/usr/bin/ikd",
                             f"ExecStart={chroot.path('/usr/bin/ikd')}"))
    done = subprocess.run(["systemd-analyze", "verify", "--man=no", checked],
                          capture_output=True, text=True,
                          timeout=COMMAND_SECONDS)
    print(f"systemd-analyze verify: exit {done.returncode}, "
          f"{done.stderr.strip() or 'no findings'}")
    expect(done.returncode == 0 and "ikd.service" not in done.stderr,
           "systemd-analyze verify found problems in ikd.service")


def expect(condition, message):
    if not condition:
        raise AssertionError(message)


def start_ikd_as_the_unit_would(chroot):
    """Edits /etc/default/ikd's ports, then runs the unit's ExecStart."""
    defaults_path = chroot.path("/etc/default/ikd")
    with open(defaults_path, encoding="utf-8") as f:
        edited, count = free_loopback_ports(f.read())
    expect(count == 3, "/etc/default/ikd should give 3 loopback addresses "
           f"(gRPC, metrics, HTTP), found {count}")
    with open(defaults_path, "w", encoding="utf-8") as f:
        f.write(edited)
    with open(chroot.path("/lib/systemd/system/ikd.service"),
              encoding="utf-8") as f:
        unit = parse_unit(f.read())
    for key, value in UNIT_SETTINGS.items():
        expect(unit.get(key) == value, f"ikd.service: {key}={unit.get(key)}"
               f", expected {value}")
    environment_file = unit["EnvironmentFile"].lstrip("-")
    expect(environment_file == "/etc/default/ikd",
           f"EnvironmentFile={environment_file}")
    with open(chroot.path(environment_file), encoding="utf-8") as f:
        environment = parse_environment_file(f.read())
    argv = expand_exec_start(unit["ExecStart"], environment)
    print(f"ExecStart as User={unit['User']}: {' '.join(argv)}")
    # systemd raises the limit as root; here only up to this process's hard
    # limit (raising it needs CAP_SYS_RESOURCE, which containers often drop).
    nofile = int(unit["LimitNOFILE"])
    hard = resource.getrlimit(resource.RLIMIT_NOFILE)[1]
    if hard != resource.RLIM_INFINITY and hard < nofile:
        print(f"NOTE: LimitNOFILE={nofile}, but this machine's hard limit is "
              f"{hard}: ikd runs with {hard}")
        nofile = hard
    command = ["chroot", chroot.root,
               "prlimit", f"--nofile={nofile}", "--",
               "setpriv", f"--reuid={unit['User']}",
               f"--regid={unit['Group']}", "--init-groups", "--no-new-privs",
               "--pdeathsig=KILL", "--", argv[0]]
    ikd = ecoutil.Ikd(argv[1:], command=command)
    uid = chroot.run(["id", "-u", unit["User"]], "id -u").stdout.strip()
    with open(f"/proc/{ikd.process.pid}/status", encoding="utf-8") as f:
        uids = re.search(r"^Uid:\s+(\d+)", f.read(), re.M).group(1)
    expect(uids == uid, f"ikd runs as uid {uids}, not {unit['User']} ({uid})")
    return ikd


def check_ikd_answers(chroot, ikd):
    health = chroot.run(["ik", "health", "--server", ikd.grpc_address],
                        "ik health")
    expect(health.stdout.strip() == "SERVING", f"ik health: {health.stdout}")
    solve = chroot.run(["ik", "solve", "--server", ikd.grpc_address,
                        "--upper", "104", "--lower", "185", "--target",
                        "225,0", "--json"], "ik solve")
    answer = json.loads(solve.stdout)
    pose = answer["pose"]
    print(f"ik solve: {answer['outcome']}, shoulder "
          f"{pose['shoulderAngle']} rad, elbow {pose['elbowAngle']} rad")
    expect(answer["outcome"] == "REACHED", f"ik solve: {solve.stdout}")
    expect(abs(pose["shoulderAngle"] + ROOT_INTERIOR_RAD) <
           ANGLE_TOLERANCE_RAD and
           abs(pose["elbowAngle"] - (math.pi - ELBOW_INTERIOR_RAD)) <
           ANGLE_TOLERANCE_RAD, f"ik solve angles: {pose}")
    info = [labels for name, labels, value in ikd.scrape()
            if name == "ik_build_info" and value == 1]
    expect(info == [{"version": installutil.PROJECT_VERSION}],
           f"ik_build_info: {info}")


def check_removal(chroot):
    chroot.run(["dpkg", "--remove", "ikd"], "dpkg --remove ikd")
    for path in PACKAGE_FILES[:-1]:
        expect(not chroot.exists(path), f"{path} is left after dpkg -r")
    expect(chroot.exists("/etc/default/ikd"),
           "dpkg -r keeps the conffile /etc/default/ikd (purge removes it)")
    chroot.run(["dpkg", "--purge", "ikd"], "dpkg --purge ikd")
    status = subprocess.run(["chroot", chroot.root, "dpkg-query", "-W", "ikd"],
                            capture_output=True, text=True,
                            timeout=COMMAND_SECONDS)
    expect(status.returncode != 0, f"dpkg still knows ikd: {status.stdout}")
    left = []
    for top in ("etc", "lib", "usr", "var"):
        for directory, _, files in os.walk(chroot.path("/" + top)):
            left += [os.path.join(directory, name) for name in files
                     if re.search(r"\bikd\b", name)]
    expect(not left, f"files left after dpkg --purge: {left}")


def main():
    if os.geteuid() != 0:
        message = "the package test needs root (mmdebstrap, mount, chroot)"
        if installutil.IN_CI:
            print(f"FAIL: CI=true and {message}")
            return 1
        print(f"SKIP: {message}")
        return ecoutil.SKIP
    installutil.require_tools({"mmdebstrap": "mmdebstrap",
                               "dpkg-shlibdeps": "dpkg-dev",
                               "readelf": "binutils", "unshare": "util-linux"})
    reexec_in_mount_namespace()
    # A SIGTERM (ctest, a user) still runs the clean-up below.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))
    remove_stale_work_dirs()
    steps = installutil.Steps()
    work = make_work_dir()
    chroot = Chroot(os.path.join(work, "root"))
    ikd = None
    try:
        with steps.step("cpack: build the Debian packages"):
            debs = installutil.make_debs(os.path.join(work, "debs"))
            expect("ikd" in debs, f"cpack made no ikd package: {debs}")
            check_deb(debs["ikd"])
        with steps.step(f"mmdebstrap --variant=apt {SUITE}"):
            installutil.run_or_fail(
                ["mmdebstrap", "--variant=apt", "--skip=cleanup/apt/lists",
                 SUITE, chroot.root], "mmdebstrap", BOOTSTRAP_SECONDS)
        chroot.mount_system_dirs()
        with steps.step("apt-get install ./ikd.deb in the chroot"):
            shutil.copy(debs["ikd"], chroot.path("/tmp/ikd.deb"))
            chroot.run(["apt-get", "install", "-y", "/tmp/ikd.deb"],
                       "apt-get install /tmp/ikd.deb", APT_SECONDS)
            version = chroot.run(["ikd", "--version"], "ikd --version")
            expect(version.stdout.split() ==
                   ["ikd", installutil.PROJECT_VERSION],
                   f"ikd --version in the chroot: {version.stdout}")
        with steps.step("systemd-analyze verify ikd.service"):
            systemd_analyze_verify(chroot, work)
        with steps.step("start ikd with the unit's user and flags"):
            ikd = start_ikd_as_the_unit_would(chroot)
        with steps.step("ik health and ik solve against it"):
            check_ikd_answers(chroot, ikd)
        with steps.step("stop ikd (SIGTERM)"):
            code = ikd.stop()
            ikd = None
            expect(code == 0, f"ikd exited {code} on SIGTERM")
        with steps.step("dpkg --remove, then --purge"):
            check_removal(chroot)
        print("PASS")
        return 0
    except (AssertionError, subprocess.TimeoutExpired) as error:
        print(f"FAIL: {error}")
        return 1
    finally:
        if ikd is not None:
            ikd.stop(timeout=5)
        failed = chroot.unmount_all()
        if failed or chroot.mounted_below():
            print(f"ERROR: could not unmount {failed or chroot.mounted_below()}"
                  f"; {work} is left in place")
        else:
            subprocess.run(["rm", "-rf", "--one-file-system", work])
        steps.summary()


if __name__ == "__main__":
    sys.exit(main())
