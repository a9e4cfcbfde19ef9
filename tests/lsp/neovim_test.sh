#!/bin/sh
# End to end: neovim's LSP client drives `terminus lsp` on the figure-2 network with a mistake
# in it, and reads the diagnostic's range and a signal's shape from the server.
# Usage: neovim_test.sh TERMINUS_CLI SOURCE_DIR
set -eu
cli=$1
source=$2
command -v nvim >/dev/null || { echo "neovim is not installed (make deps installs it)"; exit 1; }
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# gain = kappa misspelt: line 13, columns 58-61 (0-based 12:57-12:61)
sed 's/gain = kappa/gain = kapa/' "$source/diagrams/inverse_terminal.tdl" > "$dir/draft.tdl"
grep -q 'gain = kapa,' "$dir/draft.tdl"
TERMINUS_PATH="$source/diagrams" TERMINUS_CLI="$cli" TERMINUS_DIAGRAM="$dir/draft.tdl" TERMINUS_RESULT="$dir/result" \
  TERMINUS_HOVER=13:0 timeout 120 nvim --headless -u NONE -i NONE -n -c "luafile $source/tests/lsp/neovim_client.lua" \
  >"$dir/nvim.out" 2>&1 || { echo "neovim failed:"; cat "$dir/nvim.out" "$dir/result" 2>/dev/null; exit 1; }
cat "$dir/result"
expect() {
  grep -qF -- "$1" "$dir/result" || { echo "expected a line with: $1"; exit 1; }
}
expect "diagnostic 12:57-12:61 severity=1 unknown name 'kapa'; did you mean 'kappa'?"
expect "hover **X_true**: signal |  | shape: 2x2"
expect "stopped true"
[ "$(grep -c '^diagnostic' "$dir/result")" = 1 ] || { echo "expected one diagnostic"; exit 1; }
echo "neovim saw the diagnostic and the shape"
