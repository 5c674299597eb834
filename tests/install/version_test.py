"""One version everywhere: project(ikd VERSION ...) in CMakeLists.txt, as
cmake/print_version.cmake reads it and as CMake configured the build, equals
`ikd --version`, `ik --version`, `ik-verify --version`, the version label of
ik_build_info on a live ikd's /metrics, the Version of both Debian packages
cpack makes, and the version of the installed CMake package
(ikdConfigVersion.cmake, as find_package sees it).
"""

import os
import re
import sys
import unittest

import installutil
from installutil import ecoutil

# A project that asks CMake itself which version the installed package has.
FIND_PACKAGE_PROJECT = """
cmake_minimum_required(VERSION 3.25)
project(find_ikd LANGUAGES NONE)
find_package(ikd {major_minor} CONFIG REQUIRED PATHS "{prefix}"
             NO_DEFAULT_PATH)
message(STATUS "found ikd_VERSION=${{ikd_VERSION}}")
"""


class VersionTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.expected = ecoutil.project_version()
        print(f"project(VERSION) = {cls.expected}")

    def test_source_reader_agrees_with_cmake(self):
        self.assertRegex(self.expected, r"^\d+\.\d+\.\d+$")
        self.assertEqual(installutil.PROJECT_VERSION, self.expected)

    def test_binaries_print_it(self):
        for binary in (ecoutil.IKD, ecoutil.IK, ecoutil.IK_VERIFY):
            self.assertTrue(binary, "ik-verify is not built")
            self.assertEqual(installutil.version_of([binary]), self.expected,
                             binary)

    def test_build_info_gauge_carries_it(self):
        with ecoutil.Ikd() as ikd:
            samples = ikd.scrape()
        info = [(labels, value) for name, labels, value in samples
                if name == "ik_build_info"]
        self.assertEqual(info, [({"version": self.expected}, 1.0)])

    def test_debian_packages_and_cmake_package_carry_it(self):
        with ecoutil.temp_dir("ikd-version-") as tmp:
            debs = installutil.make_debs(os.path.join(tmp, "debs"))
            self.assertEqual(sorted(debs), ["ikd", "ikd-dev"])
            for name, deb in debs.items():
                self.assertEqual(installutil.deb_field(deb, "Version"),
                                 self.expected, name)
                self.assertEqual(os.path.basename(deb),
                                 f"{name}_{self.expected}_amd64.deb")
            prefix = os.path.join(tmp, "prefix")
            installutil.install_prefix(prefix)
            project = os.path.join(tmp, "find_ikd")
            os.mkdir(project)
            with open(os.path.join(project, "CMakeLists.txt"), "w",
                      encoding="utf-8") as f:
                f.write(FIND_PACKAGE_PROJECT.format(
                    prefix=prefix,
                    major_minor=".".join(self.expected.split(".")[:2])))
            done = installutil.run_or_fail(
                [installutil.CMAKE, "-S", project, "-B",
                 os.path.join(project, "build")],
                "find_package(ikd) against the installed prefix", timeout=60)
            found = re.search(r"found ikd_VERSION=(\S*)", done.stdout)
            self.assertEqual(found and found.group(1), self.expected,
                             done.stdout)


if __name__ == "__main__":
    installutil.require_tools({"dpkg-deb": "dpkg"})
    sys.exit(ecoutil.main())
