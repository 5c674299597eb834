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
import os
import re
import resource
import shlex
import shutil
import subprocess
import sys
import tempfile

import fresh_system
import installutil
from installutil import ecoutil, expect

WORK_PREFIX = "ikd-package-test-"
APT_SECONDS = 600
COMMAND_SECONDS = fresh_system.COMMAND_SECONDS
# What the unit must say (the package's contract).
UNIT_SETTINGS = {"ProtectSystem": "strict", "NoNewPrivileges": "yes",
                 "Restart": "on-failure", "LimitNOFILE": "65536"}
PACKAGE_FILES = ["/usr/bin/ikd", "/usr/bin/ik", "/usr/bin/ik-verify",
                 "/lib/systemd/system/ikd.service", "/etc/default/ikd"]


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
    installutil.check_ik_answers(chroot.run, "ik", ikd.grpc_address)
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
    refused = fresh_system.enter(
        "the package test", {"mmdebstrap": "mmdebstrap",
                             "dpkg-shlibdeps": "dpkg-dev",
                             "readelf": "binutils", "unshare": "util-linux"})
    if refused is not None:
        return refused
    steps = installutil.Steps()
    work = fresh_system.make_work_dir(WORK_PREFIX)
    chroot = fresh_system.Chroot(os.path.join(work, "root"))
    ikd = None
    try:
        with steps.step("cpack: build the Debian packages"):
            debs = installutil.make_debs(os.path.join(work, "debs"))
            expect("ikd" in debs, f"cpack made no ikd package: {debs}")
            check_deb(debs["ikd"])
        with steps.step(f"mmdebstrap --variant=apt {fresh_system.SUITE}"):
            chroot.bootstrap("apt", extra=["--skip=cleanup/apt/lists"])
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
        fresh_system.remove_work_dir(work, chroot)
        steps.summary()


if __name__ == "__main__":
    sys.exit(main())
