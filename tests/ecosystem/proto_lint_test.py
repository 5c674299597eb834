#!/usr/bin/python3
"""proto/ik/v1/ik.proto is documented and follows buf-style lint rules.

The rules (tests/ecosystem/proto_lint.py) run over the FileDescriptorSet
protoc writes with --include_source_info, so they see the real comments.
A deliberately bad proto checks that every rule can fire.
"""

import os
import shutil
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ecoutil  # noqa: E402

ecoutil.require_module("google.protobuf", "python3-protobuf")
import proto_lint  # noqa: E402

BAD_PROTO = """\
syntax = "proto3";
package Api.things;
// Documented.
message thing_message {
  double Value = 1;  // A number, no measure given.
  string ok_name = 2;
}
enum color {
  RED = 0;
  COLOR_BLUE = 1;
}
message Undocumented { int32 count = 1; }
message Point { double x = 1; }  // A point.
message Holder {
  // Just a thing.
  Point where = 1;
}
service Things {
  rpc getThing(Undocumented) returns (Undocumented);
  // Documented.
  rpc Other(Undocumented) returns (Point);
}
"""


class ProtoLintTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if shutil.which("protoc") is None:
            raise unittest.SkipTest("protoc missing (Debian protobuf-compiler)")
        cls.fds = proto_lint.descriptor_set(["ik/v1/ik.proto"],
                                            [ecoutil.source("proto")])

    def test_descriptor_has_comments(self):
        (file,) = self.fds.file
        self.assertEqual(file.name, "ik/v1/ik.proto")
        self.assertEqual(file.package, "ik.v1")
        comments = [l.leading_comments for l in file.source_code_info.location
                    if l.leading_comments]
        self.assertGreater(len(comments), 20)

    def test_ik_proto_is_clean(self):
        problems = proto_lint.lint(self.fds)
        self.assertEqual(problems, [], "\n".join(
            f"{rule}: {message}" for rule, _, message in problems))

    def test_every_exception_is_still_needed(self):
        # Without IGNORE_ONLY exactly the listed elements are reported: no
        # stale exception hides a future problem.
        reported = {(rule, element)
                    for rule, element, _ in proto_lint.lint(self.fds, {})}
        listed = {(rule, element)
                  for rule, elements in proto_lint.IGNORE_ONLY.items()
                  for element in elements}
        self.assertEqual(reported, listed)

    def test_every_rule_fires_on_a_bad_proto(self):
        with ecoutil.temp_dir("ik-lint-bad-") as tmp:
            os.makedirs(os.path.join(tmp, "wrong", "dir"))
            with open(os.path.join(tmp, "wrong", "dir", "BadFile.proto"),
                      "w") as f:
                f.write(BAD_PROTO)
            fds = proto_lint.descriptor_set(["wrong/dir/BadFile.proto"], [tmp])
        rules = {rule for rule, _, _ in proto_lint.lint(fds, {})}
        expected = {
            "PACKAGE_LOWER_SNAKE_CASE", "PACKAGE_VERSION_SUFFIX",
            "PACKAGE_DIRECTORY_MATCH", "FILE_LOWER_SNAKE_CASE",
            "MESSAGE_PASCAL_CASE", "FIELD_LOWER_SNAKE_CASE",
            "ENUM_PASCAL_CASE", "ENUM_ZERO_VALUE_SUFFIX", "ENUM_VALUE_PREFIX",
            "SERVICE_SUFFIX", "RPC_PASCAL_CASE", "RPC_REQUEST_STANDARD_NAME",
            "RPC_RESPONSE_STANDARD_NAME", "RPC_REQUEST_RESPONSE_UNIQUE",
            "COMMENT_MESSAGE", "COMMENT_FIELD", "COMMENT_ENUM",
            "COMMENT_ENUM_VALUE", "COMMENT_SERVICE", "COMMENT_RPC",
            "COMMENT_UNITS",
        }
        self.assertEqual(expected - rules, set())

    def test_units_rule_reads_the_field_comment(self):
        problems = proto_lint.lint(self.fds)
        self.assertEqual([p for p in problems if p[0] == "COMMENT_UNITS"], [])
        # Every double field of ik.v1 names a unit word in its own comment.
        (file,) = self.fds.file
        comments = proto_lint._Comments(file)
        for i, message in enumerate(file.message_type):
            for j, field in enumerate(message.field):
                if field.type == proto_lint.FDP.TYPE_DOUBLE:
                    self.assertRegex(comments.get([4, i, 2, j]),
                                     proto_lint.UNIT_WORDS,
                                     f"{message.name}.{field.name}")


if __name__ == "__main__":
    ecoutil.main()
