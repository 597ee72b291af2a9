#!/bin/sh
# expect_exit.sh STATUS PATTERN COMMAND...: runs COMMAND and passes only when it exits with
# STATUS and its output (stdout and stderr) matches the extended regular expression PATTERN.
# CTest's PASS_REGULAR_EXPRESSION ignores the exit status and WILL_FAIL takes any non-zero
# one, so the apps' tests of bad input go through this.
want=$1 pattern=$2
shift 2
out=$("$@" 2>&1)
got=$?
if [ "$got" -ne "$want" ]; then
    printf 'expected exit status %s, got %s; output:\n%s\n' "$want" "$got" "$out"
    exit 1
fi
if ! printf '%s\n' "$out" | grep -Eq -- "$pattern"; then
    printf 'exit status %s as expected, but the output does not match /%s/:\n%s\n' "$got" "$pattern" "$out"
    exit 1
fi
printf 'exit status %s and /%s/ as expected\n' "$got" "$pattern"
