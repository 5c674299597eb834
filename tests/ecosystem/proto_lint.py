#!/usr/bin/python3
"""A small proto linter in the spirit of `buf lint` (buf is not packaged).

Works on the FileDescriptorSet protoc writes with --include_source_info, so
the rules see real names, types and comments, not regexes over text:

  python3 tests/ecosystem/proto_lint.py [-I proto] ik/v1/ik.proto

Style rules (buf's names; a subset of its DEFAULT category):
  PACKAGE_DEFINED, PACKAGE_LOWER_SNAKE_CASE, PACKAGE_VERSION_SUFFIX (last
  component v1, v2beta1...), PACKAGE_DIRECTORY_MATCH (ik.v1 lives in ik/v1/),
  FILE_LOWER_SNAKE_CASE, SYNTAX_PROTO3, MESSAGE_PASCAL_CASE,
  FIELD_LOWER_SNAKE_CASE, ENUM_PASCAL_CASE, ENUM_VALUE_UPPER_SNAKE_CASE,
  ENUM_FIRST_VALUE_ZERO, ENUM_ZERO_VALUE_SUFFIX (BEND_UNSPECIFIED),
  ENUM_VALUE_PREFIX (BEND_...), SERVICE_PASCAL_CASE, SERVICE_SUFFIX (...Service),
  RPC_PASCAL_CASE, RPC_REQUEST_STANDARD_NAME (Foo takes FooRequest),
  RPC_RESPONSE_STANDARD_NAME (FooResponse), RPC_REQUEST_RESPONSE_UNIQUE.
Documentation rules (buf's COMMENT_* plus units):
  COMMENT_MESSAGE, COMMENT_FIELD, COMMENT_ENUM, COMMENT_ENUM_VALUE,
  COMMENT_SERVICE, COMMENT_RPC: a leading or trailing comment;
  COMMENT_UNITS: a double field's comment names its unit or frame (radians,
  limb units, ...); a Vec2/Pose2/Limb2 field's names its frame, unit or
  direction.

IGNORE_ONLY lists the deliberate exceptions of ik.v1, as buf.yaml's
ignore_only would, each with its reason.
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

from google.protobuf import descriptor_pb2

FDP = descriptor_pb2.FieldDescriptorProto

# rule -> {fully qualified element: reason}
IGNORE_ONLY = {
    "ENUM_VALUE_PREFIX": {
        "ik.v1.Outcome": "REACHED, TOO_FAR... are the published names (the "
                         "JSON mapping and every client use them); renaming "
                         "would break the API",
    },
    "RPC_REQUEST_STANDARD_NAME": {
        "ik.v1.IkService.SolveStream": "streams Solve's own messages by "
                                       "design (one SolveResponse per "
                                       "SolveRequest)",
        "ik.v1.IkService.Solve3Stream": "streams Solve3's own messages, as "
                                        "SolveStream does Solve's",
        "ik.v1.IkService.SolveJointsStream": "streams SolveJoints' own "
                                             "messages, as SolveStream does "
                                             "Solve's",
    },
    "RPC_RESPONSE_STANDARD_NAME": {
        "ik.v1.IkService.SolveStream": "as RPC_REQUEST_STANDARD_NAME",
        "ik.v1.IkService.Solve3Stream": "as RPC_REQUEST_STANDARD_NAME",
        "ik.v1.IkService.SolveJointsStream": "as RPC_REQUEST_STANDARD_NAME",
    },
    "RPC_REQUEST_RESPONSE_UNIQUE": {
        "ik.v1.IkService.SolveStream": "as RPC_REQUEST_STANDARD_NAME",
        "ik.v1.IkService.Solve3Stream": "as RPC_REQUEST_STANDARD_NAME",
        "ik.v1.IkService.SolveJointsStream": "as RPC_REQUEST_STANDARD_NAME",
    },
}

LOWER_SNAKE = re.compile(r"^[a-z][a-z0-9]*(_[a-z0-9]+)*$")
UPPER_SNAKE = re.compile(r"^[A-Z][A-Z0-9]*(_[A-Z0-9]+)*$")
PASCAL = re.compile(r"^[A-Z][a-zA-Z0-9]*$")
VERSION = re.compile(r"^v\d+((alpha|beta)\d*)?$")
UNIT_WORDS = re.compile(
    r"radian|limb unit|\bunits?\b|\bframe\b|dimensionless|seconds", re.I)
GEOMETRY_WORDS = re.compile(r"frame|unit|radian|direction", re.I)
GEOMETRY_TYPES = ("Vec2", "Pose2", "Limb2")


def upper_snake(pascal):
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", pascal).upper()


def descriptor_set(proto_files, include_dirs):
    """Runs protoc; returns the FileDescriptorSet (with source info)."""
    with tempfile.TemporaryDirectory(prefix="ik-lint-") as tmp:
        out = os.path.join(tmp, "set.pb")
        argv = ["protoc", "--include_source_info", "--descriptor_set_out=" + out]
        argv += ["-I" + d for d in include_dirs] + list(proto_files)
        done = subprocess.run(argv, capture_output=True, text=True, timeout=60)
        if done.returncode != 0:
            raise RuntimeError("protoc failed: " + done.stderr)
        fds = descriptor_pb2.FileDescriptorSet()
        with open(out, "rb") as f:
            fds.ParseFromString(f.read())
        return fds


class _Comments:
    def __init__(self, file):
        self.by_path = {}
        for loc in file.source_code_info.location:
            text = (loc.leading_comments + loc.trailing_comments).strip()
            self.by_path[tuple(loc.path)] = text

    def get(self, path):
        return self.by_path.get(tuple(path), "")


def lint(fds, ignore=None):
    """Returns [(rule, element, message)] for every file of `fds`."""
    ignore = IGNORE_ONLY if ignore is None else ignore
    problems = []

    def report(rule, element, message):
        if element not in ignore.get(rule, {}):
            problems.append((rule, element, message))

    for file in fds.file:
        comments = _Comments(file)
        package = file.package
        name = file.name
        if not package:
            report("PACKAGE_DEFINED", name, "no package")
        else:
            parts = package.split(".")
            if not all(LOWER_SNAKE.match(p) for p in parts):
                report("PACKAGE_LOWER_SNAKE_CASE", package,
                       f"package {package} is not lower_snake.case")
            if not VERSION.match(parts[-1]):
                report("PACKAGE_VERSION_SUFFIX", package,
                       f"package {package} does not end in a version (v1)")
            directory = os.path.dirname(name)
            if directory != package.replace(".", "/"):
                report("PACKAGE_DIRECTORY_MATCH", package,
                       f"package {package} is in {directory or '.'}/, "
                       f"expected {package.replace('.', '/')}/")
        if not LOWER_SNAKE.match(os.path.splitext(os.path.basename(name))[0]):
            report("FILE_LOWER_SNAKE_CASE", name, f"file {name}")
        if file.syntax != "proto3":
            report("SYNTAX_PROTO3", name, f"syntax {file.syntax or 'proto2'}")

        def check_enum(enum, path, prefix):
            full = f"{prefix}.{enum.name}"
            if not PASCAL.match(enum.name):
                report("ENUM_PASCAL_CASE", full, f"enum {full}")
            if not comments.get(path):
                report("COMMENT_ENUM", full, f"enum {full} has no comment")
            if enum.value and enum.value[0].number != 0:
                report("ENUM_FIRST_VALUE_ZERO", full,
                       f"{full}'s first value is not 0")
            zero = upper_snake(enum.name) + "_UNSPECIFIED"
            for i, value in enumerate(enum.value):
                vfull = f"{full}.{value.name}"
                if not UPPER_SNAKE.match(value.name):
                    report("ENUM_VALUE_UPPER_SNAKE_CASE", vfull, vfull)
                if value.number == 0 and value.name != zero:
                    report("ENUM_ZERO_VALUE_SUFFIX", vfull,
                           f"{vfull}: the zero value must be {zero}")
                if not value.name.startswith(upper_snake(enum.name) + "_"):
                    report("ENUM_VALUE_PREFIX", full,
                           f"{vfull} lacks the prefix "
                           f"{upper_snake(enum.name)}_")
                if not comments.get(path + [2, i]):
                    report("COMMENT_ENUM_VALUE", vfull,
                           f"enum value {vfull} has no comment")

        def check_message(message, path, prefix):
            full = f"{prefix}.{message.name}"
            if not PASCAL.match(message.name):
                report("MESSAGE_PASCAL_CASE", full, f"message {full}")
            if not comments.get(path):
                report("COMMENT_MESSAGE", full, f"message {full} has no comment")
            for i, field in enumerate(message.field):
                ffull = f"{full}.{field.name}"
                comment = comments.get(path + [2, i])
                if not LOWER_SNAKE.match(field.name):
                    report("FIELD_LOWER_SNAKE_CASE", ffull,
                           f"field {ffull} is not lower_snake_case")
                if not comment:
                    report("COMMENT_FIELD", ffull, f"field {ffull} has no "
                           "comment")
                elif field.type in (FDP.TYPE_DOUBLE, FDP.TYPE_FLOAT):
                    if not UNIT_WORDS.search(comment):
                        report("COMMENT_UNITS", ffull,
                               f"field {ffull}: comment names no unit or "
                               f"frame: {comment!r}")
                elif (field.type == FDP.TYPE_MESSAGE and
                      field.type_name.split(".")[-1] in GEOMETRY_TYPES):
                    if not GEOMETRY_WORDS.search(comment):
                        report("COMMENT_UNITS", ffull,
                               f"field {ffull}: comment names no frame, unit "
                               f"or direction: {comment!r}")
            for i, nested in enumerate(message.nested_type):
                check_message(nested, path + [3, i], full)
            for i, enum in enumerate(message.enum_type):
                check_enum(enum, path + [4, i], full)

        for i, message in enumerate(file.message_type):
            check_message(message, [4, i], package)
        for i, enum in enumerate(file.enum_type):
            check_enum(enum, [5, i], package)

        uses = {}  # message -> [rpc]
        for i, service in enumerate(file.service):
            full = f"{package}.{service.name}"
            if not PASCAL.match(service.name):
                report("SERVICE_PASCAL_CASE", full, f"service {full}")
            if not service.name.endswith("Service"):
                report("SERVICE_SUFFIX", full,
                       f"service {full} does not end in Service")
            if not comments.get([6, i]):
                report("COMMENT_SERVICE", full, f"service {full} has no "
                       "comment")
            for j, method in enumerate(service.method):
                mfull = f"{full}.{method.name}"
                if not PASCAL.match(method.name):
                    report("RPC_PASCAL_CASE", mfull, f"rpc {mfull}")
                if not comments.get([6, i, 2, j]):
                    report("COMMENT_RPC", mfull, f"rpc {mfull} has no comment")
                request = method.input_type.split(".")[-1]
                response = method.output_type.split(".")[-1]
                if request != method.name + "Request":
                    report("RPC_REQUEST_STANDARD_NAME", mfull,
                           f"rpc {mfull} takes {request}, expected "
                           f"{method.name}Request")
                if response != method.name + "Response":
                    report("RPC_RESPONSE_STANDARD_NAME", mfull,
                           f"rpc {mfull} returns {response}, expected "
                           f"{method.name}Response")
                uses.setdefault(method.input_type, []).append(mfull)
                uses.setdefault(method.output_type, []).append(mfull)
        for message, rpcs in uses.items():
            distinct = sorted(set(rpcs), key=rpcs.index)
            short = message.split(".")[-1]
            # The rpc the message is named after owns it; others reuse it.
            owner = next((r for r in distinct if short in (
                r.split(".")[-1] + "Request", r.split(".")[-1] + "Response")),
                distinct[0])
            for rpc in distinct:
                if rpc != owner:
                    report("RPC_REQUEST_RESPONSE_UNIQUE", rpc,
                           f"{message} is used by {', '.join(distinct)}")
            if len(rpcs) > len(distinct):  # request and response of one rpc
                for rpc in distinct:
                    if rpcs.count(rpc) > 1:
                        report("RPC_REQUEST_RESPONSE_UNIQUE", rpc,
                               f"{rpc} takes and returns {message}")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("-I", dest="include", action="append")
    parser.add_argument("protos", nargs="+")
    args = parser.parse_args()
    problems = lint(descriptor_set(args.protos, args.include or ["proto"]))
    for rule, _, message in problems:
        print(f"{rule}: {message}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
