# SPDX-License-Identifier: MIT
# Tests of canyon::report (the HTML page of `canyon compare`); the browser part needs Debian's
# `chromium` (scripts/install-deps.sh) and is skipped without it.
canyon_add_test(report_test report_test.cpp)
