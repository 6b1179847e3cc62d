#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Replaces the generated blocks of a markdown file by freshly written fragments:
#   scripts/fill-doc.sh DOC.md FRAGMENT_DIR
# A block is the text between the lines `<!-- generated: NAME -->` and `<!-- end: NAME -->`; its new
# content is FRAGMENT_DIR/NAME.md. A block whose fragment is missing is left as it is and listed on
# stderr, so a partial run (scripts/results.sh --only ...) updates only what it measured.
set -euo pipefail
doc=$1 dir=$2
tmp=$(mktemp)
awk -v dir="$dir" '
  function fragment(name,   f, line, ok) {
    f = dir "/" name ".md"
    ok = (getline line < f) > 0
    if (!ok) return 0
    print line
    while ((getline line < f) > 0) print line
    close(f)
    return 1
  }
  /^<!-- generated: [A-Za-z0-9_.-]+ -->$/ {
    print
    name = $3
    keep = !fragment(name)
    if (keep) print "fill-doc: no fragment for " name ", block kept" > "/dev/stderr"
    inside = 1
    next
  }
  inside && /^<!-- end: [A-Za-z0-9_.-]+ -->$/ { inside = 0; print; next }
  inside { if (keep) print; next }
  { print }
  END { if (inside) { print "fill-doc: unterminated block " name > "/dev/stderr"; exit 1 } }
' "$doc" > "$tmp"
mv "$tmp" "$doc"
