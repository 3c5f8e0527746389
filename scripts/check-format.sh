#!/usr/bin/env bash
# Fails, naming each file and line, when a C++ source is not as .clang-format (Debian 12's
# clang-format 14) would write it. In make test (ctest Format.SourcesAreClangFormatted);
# mend with: clang-format -i FILE.
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(find src include apps tests bench fuzz firmware -name '*.cpp' -o -name '*.hpp' | sort)
clang-format --dry-run --Werror "${files[@]}"
echo "check-format: ${#files[@]} files as .clang-format writes them"
