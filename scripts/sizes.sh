#!/usr/bin/env bash
# Lists the headers in include/ longer than MAX_HEADER lines (default 500) and the functions longer
# than MAX_FUNCTION lines (default 100), the limits docs/architecture.md sets, and exits 1 when one
# is not in scripts/size-exceptions.txt (path and name, with the reason it stays as it is).
# A function is found by its definition line: at class or namespace depth (indent <= 4, or a
# signature continued from such a line) ending in "{" after a ")", no control statement; its
# length runs to the matching brace (strings, characters and // comments stripped).
set -euo pipefail
cd "$(dirname "$0")/.."
MAX_HEADER=${MAX_HEADER:-500}
MAX_FUNCTION=${MAX_FUNCTION:-100}
EXCEPTIONS=scripts/size-exceptions.txt
report=$(mktemp)
trap 'rm -f "$report"' EXIT
find include -name '*.hpp' | sort | while read -r f; do
  n=$(wc -l < "$f")
  [ "$n" -gt "$MAX_HEADER" ] && echo "header $f $n"
  awk -v max="$MAX_FUNCTION" -v file="$f" '
    function strip(s) { gsub(/"([^"\\]|\\.)*"/, "\"\"", s); gsub(/'\''([^'\''\\]|\\.)'\''/, "0", s); sub(/\/\/.*/, "", s); return s }
    function indent(s) { match(s, /^ */); return RLENGTH }
    {
      line[NR] = $0
    }
    END {
      i = 1
      while (i <= NR) {
        s = line[i]; k = i
        while (k > 1 && line[k - 1] ~ /[,(][ \t]*$/) k--
        t = s; sub(/^[ \t]+/, "", t)
        if (indent(line[k]) <= 4 && s ~ /\)[^;]*\{[ \t]*$/ && t !~ /^(if|for|while|switch|catch|else|do|namespace|struct|class|enum|union)\>/ && t !~ /^(\/\/|#|\})/) {
          depth = 0; j = i
          while (j <= NR) {
            u = strip(line[j]); depth += gsub(/\{/, "{", u) - gsub(/\}/, "}", u)
            if (depth <= 0) break
            j++
          }
          len = j - i + 1
          if (len > max) {
            name = line[k]; sub(/^[ \t]+/, "", name); sub(/\(.*/, "", name); n = split(name, w, /[ \t*&]+/)
            printf "function %s %s %d\n", file, w[n], len
          }
          i = (len > 1) ? j + 1 : i + 1
          continue
        }
        i++
      }
    }' "$f"
done > "$report"
status=0
while read -r kind path what len; do
  if [ "$kind" = header ]; then key="$path"; shown="$path: $what lines"; else key="$path $what"; shown="$path: $what(), $len lines"; fi
  if grep -q "^$key[[:space:]]*[-#]" "$EXCEPTIONS" 2>/dev/null || grep -qx "$key" "$EXCEPTIONS" 2>/dev/null; then
    echo "listed:  $shown"
  else
    echo "TOO LONG: $shown"
    status=1
  fi
done < "$report"
[ -s "$report" ] || echo "sizes: no header over $MAX_HEADER lines, no function over $MAX_FUNCTION lines"
exit $status
