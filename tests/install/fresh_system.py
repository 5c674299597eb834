"""A fresh Debian system for the install tests: a directory made by
mmdebstrap, with /proc, /sys and /dev (and any bind mounts a test adds)
mounted inside a private mount namespace, commands run in it by chroot.

Work directories live under /var/tmp and name their owner's PID, so a run
that was killed is cleaned up by the next one, never through a mount.
"""

import glob
import os
import signal
import subprocess
import sys
import tempfile

import installutil

WORK_PARENT = "/var/tmp"
OWNER_FILE = "owner.pid"
SUITE = "bookworm"
BOOTSTRAP_SECONDS = 600
COMMAND_SECONDS = 60
_NAMESPACE_MARK = "IK_INSTALL_TEST_IN_NAMESPACE"


class Chroot:
    """A directory with /proc, /sys and /dev mounted; commands via chroot."""

    def __init__(self, root):
        self.root = root
        self.mounts = []

    def path(self, absolute):
        return os.path.join(self.root, absolute.lstrip("/"))

    def bootstrap(self, variant, include=(), extra=()):
        """mmdebstrap --variant=VARIANT [--include=...] EXTRA bookworm ROOT."""
        argv = ["mmdebstrap", f"--variant={variant}", *extra]
        if include:
            argv.append("--include=" + ",".join(include))
        installutil.run_or_fail([*argv, SUITE, self.root], "mmdebstrap",
                                BOOTSTRAP_SECONDS)

    def mount_system_dirs(self):
        for where, argv in (("/proc", ["-t", "proc", "proc"]),
                            ("/sys", ["-t", "sysfs", "sysfs"]),
                            ("/dev", ["--bind", "/dev"])):
            self._mount(argv, where)

    def bind(self, source, where):
        """Makes the host's directory `source` appear at `where` inside."""
        self._mount(["--bind", source], where)

    def _mount(self, argv, where):
        target = self.path(where)
        os.makedirs(target, exist_ok=True)
        installutil.run_or_fail(["mount", *argv, target], f"mounting {where}",
                                COMMAND_SECONDS)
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

    def command(self, argv):
        """argv as run inside (for Popen)."""
        return ["chroot", self.root, *argv]

    def environment(self, env=None):
        return dict(os.environ if env is None else env, LC_ALL="C.UTF-8",
                    DEBIAN_FRONTEND="noninteractive")

    def run(self, argv, what, timeout=COMMAND_SECONDS, env=None):
        return installutil.run_or_fail(self.command(argv), what, timeout,
                                       env=self.environment(env))

    def exists(self, absolute):
        return os.path.lexists(self.path(absolute))


def reexec_in_mount_namespace():
    """Re-runs this script in a private mount namespace (same PID), so its
    mounts vanish with it even if it is killed."""
    if os.environ.get(_NAMESPACE_MARK) == "1":
        return
    os.environ[_NAMESPACE_MARK] = "1"
    os.execvp("unshare", ["unshare", "--mount", "--propagation", "private",
                          "--", sys.executable, *sys.argv])


def make_work_dir(prefix):
    """A new work directory under WORK_PARENT that names its owner (our PID),
    after deleting what killed earlier runs with this prefix left."""
    for stale in glob.glob(os.path.join(WORK_PARENT, prefix + "*")):
        try:
            with open(os.path.join(stale, OWNER_FILE), encoding="utf-8") as f:
                os.kill(int(f.read()), 0)
            continue  # its owner still runs
        except (OSError, ValueError):
            pass
        if not Chroot(stale).mounted_below():
            print(f"removing a stale work directory {stale}")
            subprocess.run(["rm", "-rf", "--one-file-system", stale])
    work = tempfile.mkdtemp(prefix=prefix, dir=WORK_PARENT)
    with open(os.path.join(work, OWNER_FILE), "w", encoding="utf-8") as f:
        f.write(str(os.getpid()))
    return work


def remove_work_dir(work, chroot):
    """Unmounts everything of `chroot`, then deletes `work`; leaves it (and
    says so) when a mount would not go, so nothing is deleted through one."""
    failed = chroot.unmount_all()
    if failed or chroot.mounted_below():
        print(f"ERROR: could not unmount {failed or chroot.mounted_below()}; "
              f"{work} is left in place")
        return False
    subprocess.run(["rm", "-rf", "--one-file-system", work])
    return True


def enter(what, tools):
    """What every fresh-system test does first: None once it runs as root
    with `tools` ({program: Debian package}) present, in its own mount
    namespace (re-executed there), with SIGTERM (ctest, a user) running its
    clean-up; else the exit code (1 in CI, 77 = skip elsewhere)."""
    if os.geteuid() != 0:
        message = f"{what} needs root (mmdebstrap, mount, chroot)"
        if installutil.IN_CI:
            print(f"FAIL: CI=true and {message}")
            return 1
        print(f"SKIP: {message}")
        return installutil.ecoutil.SKIP
    installutil.require_tools(tools)
    reexec_in_mount_namespace()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(1))
    return None
