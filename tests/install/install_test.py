"""`cmake --install` of the build into a temporary prefix, used as an
embedder would: examples/embed configured and built against that prefix only
(find_package(ikd) -> ikd::solver) and run, and a one-file program compiled
with pkg-config's flags for ikd-solver.

The tutorial triangle (upper 104, lower 185, target 225 away) has interior
angles 54.441177 deg at the root and 98.343901 deg at the elbow (the
tutorial rounds them to 54.4424 and 98.3425).
"""

import os
import re
import sys
import unittest

import installutil
from installutil import ecoutil

ROOT_INTERIOR_DEG = 54.441177266
ELBOW_INTERIOR_DEG = 98.343900715
PRINTED_DEG = 1e-3  # the example prints 4 decimals
PUBLIC_HEADERS = {"types.h", "forward_kinematics.h", "joint_limits.h",
                  "reach_shaping.h", "two_bone_solver.h", "two_bone_3d.h",
                  "two_bone_joints.h"}
# Symbols of the service layer's libraries; the solver library must need none.
SERVICE_SYMBOLS = re.compile(r"grpc|google::protobuf|prometheus|civetweb")

PKG_CONFIG_PROGRAM = r"""
#include <cstdio>
#include <numbers>
#include "ik/two_bone_3d.h"
int main() {
  const ik::Limb3 arm{.root = {0, 0, 0}, .upper_length = 104,
                      .lower_length = 185};
  const ik::Solution3 s = ik::SolveTwoBone3(arm, {0, 0, 225}, {0, 100, 0}, {});
  std::printf("%d %.4f\n", ik::IsReached(s.outcome),
              s.elbow_angle_rad * 180 / std::numbers::pi);
}
"""


class InstallTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.steps = installutil.Steps()
        cls.tmp = ecoutil.temp_dir("ikd-install-")
        cls.prefix = os.path.join(cls.tmp.name, "prefix")
        with cls.steps.step("cmake --install into a temporary prefix"):
            installutil.install_prefix(cls.prefix)

    @classmethod
    def tearDownClass(cls):
        cls.steps.summary()
        cls.tmp.cleanup()

    def path(self, *parts):
        return os.path.join(self.prefix, *parts)

    def libdir(self):
        found = [d for d in ("lib", "lib64") if os.path.exists(
            self.path(d, "libikd_solver.a"))]
        self.assertTrue(found, "no libikd_solver.a under lib/ or lib64/")
        return self.path(found[0])

    def test_installs_binaries_library_headers_and_packages(self):
        for program in ("ikd", "ik", "ik-verify"):
            self.assertTrue(os.access(self.path("bin", program), os.X_OK),
                            program)
        self.assertEqual(set(os.listdir(self.path("include", "ik"))),
                         PUBLIC_HEADERS)
        libdir = self.libdir()
        for name in ("ikdConfig.cmake", "ikdConfigVersion.cmake",
                     "ikdTargets.cmake"):
            self.assertTrue(os.path.exists(
                os.path.join(libdir, "cmake", "ikd", name)), name)
        self.assertTrue(os.path.exists(
            os.path.join(libdir, "pkgconfig", "ikd-solver.pc")))
        # The service's files (/etc/default, the systemd unit) belong to the
        # Debian package only.
        self.assertEqual(sorted(os.listdir(self.prefix)),
                         sorted(["bin", "include", os.path.basename(libdir)]))

    def test_public_headers_include_only_each_other_and_the_standard_library(
            self):
        for name in PUBLIC_HEADERS:
            with open(self.path("include", "ik", name), encoding="utf-8") as f:
                for line in f:
                    match = re.match(r'\s*#\s*include\s+"([^"]+)"', line)
                    if match:
                        self.assertIn(match.group(1),
                                      {f"ik/{h}" for h in PUBLIC_HEADERS},
                                      f"{name} includes {match.group(1)}")

    def test_solver_library_needs_no_service_library(self):
        done = ecoutil.run(["nm", "--undefined-only", "--demangle",
                            os.path.join(self.libdir(), "libikd_solver.a")],
                           check=True)
        self.assertEqual(
            [line for line in done.stdout.splitlines()
             if SERVICE_SYMBOLS.search(line)], [])

    def test_embed_example_builds_against_the_prefix_and_solves(self):
        build = os.path.join(self.tmp.name, "embed-build")
        with self.steps.step("configure and build examples/embed"):
            installutil.run_or_fail(
                [installutil.CMAKE, "-S", ecoutil.source("examples", "embed"),
                 "-B", build, f"-DCMAKE_PREFIX_PATH={self.prefix}",
                 "-DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF",
                 "-DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF"],
                "configuring examples/embed", timeout=120)
            installutil.run_or_fail([installutil.CMAKE, "--build", build],
                                    "building examples/embed", timeout=300)
        with open(os.path.join(build, "CMakeCache.txt"),
                  encoding="utf-8") as f:
            ikd_dir = re.search(r"^ikd_DIR:PATH=(.*)$", f.read(), re.M)
        self.assertTrue(ikd_dir and ikd_dir.group(1).startswith(self.prefix),
                        f"find_package(ikd) found {ikd_dir and ikd_dir.group(1)}"
                        f", not the package under {self.prefix}")
        done = installutil.run_or_fail([os.path.join(build, "triangle")],
                                       "examples/embed's triangle", timeout=30)
        print(done.stdout, end="")
        values = dict(line.split(" ", 1) for line in done.stdout.splitlines())
        self.assertEqual(values["ikd"], installutil.PROJECT_VERSION)
        self.assertAlmostEqual(float(values["root_interior_deg"]),
                               ROOT_INTERIOR_DEG, delta=PRINTED_DEG)
        self.assertAlmostEqual(float(values["elbow_interior_deg"]),
                               ELBOW_INTERIOR_DEG, delta=PRINTED_DEG)
        self.assertAlmostEqual(float(values["shoulder_angle_deg"]),
                               -ROOT_INTERIOR_DEG, delta=PRINTED_DEG)
        self.assertAlmostEqual(float(values["elbow_angle_deg"]),
                               180 - ELBOW_INTERIOR_DEG, delta=PRINTED_DEG)

    def test_pkg_config_compiles_and_links_a_program(self):
        # Only the prefix's .pc files: nothing of the build or the system.
        env = dict(os.environ,
                   PKG_CONFIG_LIBDIR=os.path.join(self.libdir(), "pkgconfig"),
                   PKG_CONFIG_PATH="")
        version = installutil.run_or_fail(
            ["pkg-config", "--modversion", "ikd-solver"], "pkg-config",
            timeout=30, env=env).stdout.strip()
        self.assertEqual(version, installutil.PROJECT_VERSION)
        flags = installutil.run_or_fail(
            ["pkg-config", "--cflags", "--libs", "ikd-solver"], "pkg-config",
            timeout=30, env=env).stdout.split()
        program = os.path.join(self.tmp.name, "solve3.cc")
        binary = os.path.join(self.tmp.name, "solve3")
        with open(program, "w", encoding="utf-8") as f:
            f.write(PKG_CONFIG_PROGRAM)
        with self.steps.step("compile a program with pkg-config's flags"):
            installutil.run_or_fail(
                ["c++", "-std=c++20", program, "-o", binary, *flags],
                "compiling with pkg-config --cflags --libs ikd-solver",
                timeout=120)
        reached, elbow_deg = installutil.run_or_fail(
            [binary], "the pkg-config program", timeout=30).stdout.split()
        self.assertEqual(reached, "1")
        self.assertAlmostEqual(float(elbow_deg), 180 - ELBOW_INTERIOR_DEG,
                               delta=PRINTED_DEG)


if __name__ == "__main__":
    installutil.require_tools({"c++": "g++", "pkg-config": "pkg-config",
                               "nm": "binutils"})
    sys.exit(ecoutil.main())
