#!/bin/sh
# End to end: neovim's LSP client and Emacs's eglot, each set up by the settings docs/EDITORS.md
# gives (extracted from it here), drive `terminus lsp` on the figure-2 network with a mistake in
# it, and read the diagnostic's range and a signal's shape from the server.
# Usage: editor_clients_test.sh TERMINUS_CLI SOURCE_DIR neovim|emacs
set -eu
cli=$1
source=$2
client=$3
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir "$dir/bin"
ln -s "$cli" "$dir/bin/terminus"  # the settings start `terminus lsp` from PATH
# gain = kappa misspelt: line 13, columns 58-61 (0-based 12:57-12:61)
sed 's/gain = kappa/gain = kapa/' "$source/diagrams/inverse_terminal.tdl" > "$dir/draft.tdl"
grep -q 'gain = kapa,' "$dir/draft.tdl"
# The n-th fenced block of a language in the docs.
block() {
  awk -v lang="$1" -v want="$2" '$0 == "```" lang { n++; inside = (n == want); next } /^```/ { inside = 0 } inside' "$source/docs/EDITORS.md"
}
expect() {
  grep -qF -- "$1" "$dir/result" || { echo "expected a line with: $1"; exit 1; }
}
export PATH="$dir/bin:$PATH" TERMINUS_PATH="$source/diagrams" TERMINUS_DIAGRAM="$dir/draft.tdl"
case $client in
  neovim)
    command -v nvim >/dev/null || { echo "neovim is not installed (make deps installs it)"; exit 1; }
    block lua 2 > "$dir/config.lua"  # the settings for neovim 0.7, Debian 12's
    grep -q start_client "$dir/config.lua"
    TERMINUS_CONFIG="$dir/config.lua" TERMINUS_RESULT="$dir/result" TERMINUS_HOVER=13:0 \
      timeout 120 nvim --headless -u NONE -i NONE -n -c "luafile $source/tests/lsp/neovim_client.lua" \
      >"$dir/client.out" 2>&1 || { echo "neovim failed:"; cat "$dir/client.out" "$dir/result" 2>/dev/null; exit 1; }
    cat "$dir/result"
    expect "filetype tdl"
    expect "diagnostic 12:57-12:61 severity=1 unknown name 'kapa'; did you mean 'kappa'?"
    expect "hover **X_true**: signal |  | shape: 2x2"
    expect "stopped true"
    [ "$(grep -c '^diagnostic' "$dir/result")" = 1 ] || { echo "expected one diagnostic"; exit 1; }
    ;;
  emacs)
    command -v emacs >/dev/null || { echo "Emacs is not installed (make deps installs emacs-nox and elpa-eglot)"; exit 1; }
    block elisp 1 > "$dir/config.el"
    grep -q eglot-server-programs "$dir/config.el"
    HOME="$dir" TERMINUS_CONFIG="$dir/config.el" TERMINUS_HOVER_LINE=14 \
      timeout 120 emacs --batch -l "$source/tests/lsp/emacs_client.el" >"$dir/result" 2>"$dir/client.err" \
      || { echo "emacs failed:"; cat "$dir/result" "$dir/client.err"; exit 1; }
    cat "$dir/result"
    expect "mode tdl-mode"
    # Emacs counts lines from 1 and columns from 0: the LSP range 12:57-12:61
    expect "diagnostic line 13 column 57 length 4 terminus: unknown name 'kapa'; did you mean 'kappa'?"
    expect "hover **X_true**: signal |  | shape: 2x2"
    expect "stopped"
    [ "$(grep -c '^diagnostic' "$dir/result")" = 1 ] || { echo "expected one diagnostic"; exit 1; }
    ;;
  *) echo "usage: $0 TERMINUS_CLI SOURCE_DIR neovim|emacs"; exit 2 ;;
esac
echo "$client saw the diagnostic and the shape"
