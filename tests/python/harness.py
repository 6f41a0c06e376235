"""The little harness every tests/python/test_*.py shares (plain Python 3, standard library only).

ctest runs each test as `/usr/bin/python3 tests/python/test_X.py ROADBRDF_BINARY SOURCE_DIR`. A test file puts
this folder on its path and imports the module:

    sys.path.insert(0, os.path.dirname(__file__))
    import harness  # noqa: E402
    from harness import check  # noqa: E402

and gets from it:

- arguments(): (ROADBRDF_BINARY, SOURCE_DIR) from the command line;
- check(condition, what): counts one check, passed or failed; a failed one prints "FAIL: what" (a file whose
  failures have always read "FAILED: what" sets harness.FAIL_PREFIX = "FAILED:");
- skip(what): counts a part that cannot run here and prints "skipped: what";
- run(args, **kwargs): subprocess.run(args, capture_output=True, text=True, **kwargs), the CompletedProcess
  (args is the whole command line, the binary included; kwargs such as timeout, check, cwd, preexec_fn pass on);
- load_layout(source_dir): SOURCE_DIR/schemas/output-layout.json as a dict, for check_layout.check_layout;
- summary(): prints "N passed, M failed" (then ", K skipped" when something was skipped, or always with
  summary(skippable=True)) and returns the exit status: 1 if any check failed, else 0. A test ends with
  `sys.exit(harness.summary())`, or its main() returns it.
"""
import json
import os
import subprocess
import sys

FAIL_PREFIX = "FAIL:"

passed = 0
failed = 0
skipped = 0


def arguments():
    """(ROADBRDF_BINARY, SOURCE_DIR), the two arguments ctest gives every test."""
    return sys.argv[1], sys.argv[2]


def check(condition, what):
    """Counts a check; prints FAIL_PREFIX and `what` when `condition` is false."""
    global passed, failed
    if condition:
        passed += 1
    else:
        failed += 1
        print(FAIL_PREFIX, what)


def skip(what):
    """Counts a part of the test that cannot run on this machine, and says which."""
    global skipped
    skipped += 1
    print("skipped:", what)


def run(args, **kwargs):
    """Runs a command and captures its stdout and stderr as text."""
    return subprocess.run(args, capture_output=True, text=True, **kwargs)


def load_layout(source_dir):
    """The documented output layout, schemas/output-layout.json of the source tree."""
    with open(os.path.join(source_dir, "schemas", "output-layout.json")) as stream:
        return json.load(stream)


def summary(skippable=False):
    """Prints the counts and returns the exit status: 1 if any check failed, else 0. A test with parts that may
    be skipped passes skippable=True to report the skipped count also when it is 0."""
    line = "%d passed, %d failed" % (passed, failed)
    if skipped or skippable:
        line += ", %d skipped" % skipped
    print(line)
    return 1 if failed else 0
