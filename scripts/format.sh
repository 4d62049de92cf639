#!/usr/bin/env bash
# Formats every *.hpp / *.cpp under include tests bench examples with clang-format (.clang-format).
#   bash scripts/format.sh           # rewrite the files in place
#   bash scripts/format.sh --check   # change nothing; fail listing the files that would change
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

check=0
for arg in "$@"; do
  case "$arg" in
    --check) check=1 ;;
    *)
      echo "format.sh: unknown argument '$arg'" >&2
      exit 2
      ;;
  esac
done

clang_format="${CLANG_FORMAT:-clang-format}"
if ! command -v "$clang_format" >/dev/null 2>&1; then
  echo "format.sh: $clang_format not found (apt-get install clang-format)" >&2
  exit 1
fi

dirs=()
for d in include tests bench examples; do
  [[ -d "$d" ]] && dirs+=("$d")
done
files=()
if [[ ${#dirs[@]} -gt 0 ]]; then
  mapfile -t files < <(find "${dirs[@]}" -type f \( -name '*.hpp' -o -name '*.cpp' \) | sort)
fi
if [[ ${#files[@]} -eq 0 ]]; then
  echo "format.sh: no files"
  exit 0
fi

if [[ $check -eq 0 ]]; then
  "$clang_format" -i "${files[@]}"
  echo "format.sh: formatted ${#files[@]} files"
  exit 0
fi

bad=()
for f in "${files[@]}"; do
  if ! "$clang_format" --dry-run --Werror "$f" >/dev/null 2>&1; then
    bad+=("$f")
  fi
done
if [[ ${#bad[@]} -gt 0 ]]; then
  echo "format.sh: these files are not clang-formatted (run bash scripts/format.sh):" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "format.sh: ${#files[@]} files clean"
