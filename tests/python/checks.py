"""The bookkeeping the fit tests share: check() records a failed condition, done() ends the test
(exit 1 naming how many failed, else 0)."""
import sys

failures = []


def check(ok, what):
    if not ok:
        print("FAIL", what)
        failures.append(what)


def done(name):
    if failures:
        sys.exit(f"{name}: {len(failures)} check(s) failed")
    print(f"{name}: all checks passed")
    sys.exit(0)
